#pragma once
// Checkerboard inner corners with OpenCV: cv::findChessboardCorners (adaptive
// threshold, normalised image), refined by cv::cornerSubPix (11x11 window, 30
// iterations or 0.001 px); cv::findChessboardCornersSB when the classic detector fails.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hdtrack/calibration/point_pairs.h"

namespace hdtrack::calib {

struct BoardSize {
  int columns = 0, rows = 0;  // inner corners
  int Corners() const { return columns * rows; }
};

// "9x6" -> 9 columns, 6 rows of inner corners; errors say what was expected.
BoardSize ParseBoardSize(const std::string& text);

struct BoardDetection {
  std::string path;
  bool found = false;
  std::string reason;  // why the board was not found (empty when found)
  std::string detector;  // "findChessboardCorners" or "findChessboardCornersSB"
  int width = 0, height = 0;
  std::vector<Eigen::Vector2d> corners;  // OpenCV's order: row by row
};

BoardDetection DetectCheckerboard(const std::string& path, BoardSize board);

// World points of detected corners: corner (col, row) at (col, row) * square_mm, z = 0,
// numbered so that the board's z axis (x cross y) points towards the camera: the
// rows are counted from the other end when the image shows x cross y pointing away.
View BoardView(const BoardDetection& detection, BoardSize board, double square_mm);

}  // namespace hdtrack::calib
