#pragma once
// World/image point pairs, the input of every calibration method, and the
// reader of Willson's `*_cd.dat` files (one pair a line: x y z Xf Yf).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace hdtrack::calib {

struct PointPair {
  Eigen::Vector3d world;  // mm
  Eigen::Vector2d image;  // pixels, x along columns, y along rows
};

// One image (or one data file): the pairs seen together, under one camera pose.
struct View {
  std::string name;
  std::vector<PointPair> points;
};

// Reads `x y z Xf Yf` lines (blank lines and lines starting with '#' are skipped).
// Errors name the file and line and say what was expected.
std::vector<PointPair> LoadPointPairs(const std::string& path);

// True when every world point lies in the plane z = 0 (Tsai's coplanar case).
bool IsCoplanarZ0(const std::vector<PointPair>& points);

}  // namespace hdtrack::calib
