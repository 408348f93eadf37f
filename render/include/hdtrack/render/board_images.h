#pragma once
// Checkerboard images rendered with a known camera (beyond the paper): the sample
// image set behind `hdtrack synth --board`, so that `hdtrack calibrate --images` can be
// tried, and checked, without a printed board.
//
// The board lies in the world plane z = 0 with its inner corner (0, 0) at the origin,
// corner (i, j) at (i s, j s, 0); its (columns + 1) x (rows + 1) squares are framed by
// a white margin of one square (OpenCV's detector needs a light border), on a mid-grey
// table. Each pixel is the mean of supersample^2 rays through it, each ray distorted
// back through the camera's lens (Camera::Undistort) and met with the plane, so the
// image holds the camera's distortion exactly.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "hdtrack/core/body/camera.h"

namespace hdtrack::render {

struct BoardPattern {
  int columns = 9, rows = 6;  // inner corners
  double square_mm = 25;
};

// An 8-bit grey image of the board seen by `camera` (its size). Throws hdtrack::Error
// when the camera has no size or the pattern has fewer than 2 x 2 inner corners.
cv::Mat RenderBoardImage(const Camera& camera, const BoardPattern& board, int supersample = 3);

// `count` placements of a camera with `intrinsics` (size, focal lengths, centre and lens
// kept; extrinsics replaced) around the board: looking from above at a point up to a third
// of the board's size from its centre, tilted 10-45 degrees off the board's normal at varied
// azimuths and rolls, at distances where the board fills about half the image's width,
// drawn from `seed`, so that over the views the board reaches out to the image's corners. Every view sees every
// corner inside the image with a margin of 5 % (re-drawn until it does).
std::vector<Camera> BoardViews(const Camera& intrinsics, const BoardPattern& board, int count, std::uint64_t seed);

}  // namespace hdtrack::render
