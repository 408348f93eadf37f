#pragma once
// The top of the head and the bottom of the feet of the person blob, for calibrating a camera
// from a walk (calibration/walk_calibration.h).
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "hdtrack/segmentation/blob.h"

namespace hdtrack::seg {

struct HeadFootOptions {
  int border_margin_px = 2;      // a blob this close to the image edge is cut off there
  double min_height_px = 24;     // smaller blobs locate nothing to a pixel
  double min_aspect = 1.3;       // height over width: a person upright (not a blob merged with a shadow)
  double max_aspect = 8;
  int max_components = 4;        // more fragments: too broken to trust its extremes
};

// Where the blob's main axis (through its centroid) crosses its top and bottom edges.
struct HeadFoot {
  Eigen::Vector2d head_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d foot_px = Eigen::Vector2d::Zero();
};

// Why a blob gives no points, for the user's report.
enum class HeadFootReject { None, Border, Small, Shape, Fragments };
const char* HeadFootRejectName(HeadFootReject reason);

// The points from the cleaned foreground (CV_8U 0/255) and the person blob in it; empty (and
// `reason` set) when the blob touches the image border, is small, oddly shaped or broken.
std::optional<HeadFoot> FindHeadFoot(const cv::Mat& foreground, const Blob& blob, const HeadFootOptions& options = {},
                                     HeadFootReject* reason = nullptr);

}  // namespace hdtrack::seg
