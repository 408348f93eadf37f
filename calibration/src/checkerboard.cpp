#include "hdtrack/calibration/checkerboard.h"

#include <cstdio>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"

namespace hdtrack::calib {

BoardSize ParseBoardSize(const std::string& text) {
  BoardSize b;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &b.columns, &x, &b.rows, &extra) != 3 || (x != 'x' && x != 'X') ||
      b.columns < 2 || b.rows < 2)
    throw Error("ParseBoardSize(text) '" + text + "': expected inner corners as WxH, e.g. 9x6 (each at least 2)");
  return b;
}

BoardDetection DetectCheckerboard(const std::string& path, BoardSize board) {
  BoardDetection d;
  d.path = path;
  const cv::Mat gray = std::filesystem::exists(path) ? cv::imread(path, cv::IMREAD_GRAYSCALE) : cv::Mat();
  if (gray.empty()) {
    d.reason = std::filesystem::exists(path) ? "cannot read the image" : "file not found";
    return d;
  }
  d.width = gray.cols;
  d.height = gray.rows;
  const cv::Size pattern(board.columns, board.rows);
  std::vector<cv::Point2f> corners;
  if (cv::findChessboardCorners(gray, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    cv::cornerSubPix(gray, corners, cv::Size(11, 11), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.001));
    d.detector = "findChessboardCorners";
  } else if (cv::findChessboardCornersSB(gray, pattern, corners)) {
    d.detector = "findChessboardCornersSB";  // already sub-pixel
  } else {
    d.reason = "no " + std::to_string(board.columns) + "x" + std::to_string(board.rows) +
               " inner-corner checkerboard found";
    return d;
  }
  d.found = true;
  for (const cv::Point2f& c : corners) d.corners.emplace_back(c.x, c.y);
  return d;
}

View BoardView(const BoardDetection& d, BoardSize board, double square_mm) {
  if (!d.found || static_cast<int>(d.corners.size()) != board.Corners())
    throw Error(d.path + ": no detected board to build a view from");
  // Image y runs down, so a board whose x cross y points into the scene shows
  // (x along columns) cross (y along rows) > 0 in pixel coordinates.
  const Eigen::Vector2d origin = d.corners[0];
  const Eigen::Vector2d along_x = d.corners[board.columns - 1] - origin;
  const Eigen::Vector2d along_y = d.corners[static_cast<std::size_t>(board.columns) * (board.rows - 1)] - origin;
  const bool z_away = along_x.x() * along_y.y() - along_x.y() * along_y.x() > 0;
  View v;
  v.name = std::filesystem::path(d.path).filename().string();
  for (int row = 0; row < board.rows; ++row)
    for (int col = 0; col < board.columns; ++col) {
      const int world_row = z_away ? board.rows - 1 - row : row;
      v.points.push_back({Eigen::Vector3d(col * square_mm, world_row * square_mm, 0),
                          d.corners[static_cast<std::size_t>(row) * board.columns + col]});
    }
  return v;
}

}  // namespace hdtrack::calib
