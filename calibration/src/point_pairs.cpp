#include "hdtrack/calibration/point_pairs.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hdtrack/core/util/error.h"

namespace hdtrack::calib {

std::vector<PointPair> LoadPointPairs(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": point file not found");
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open point file");
  std::vector<PointPair> points;
  std::string line;
  long line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double v[5];
    int count = 0;
    while (count < 5 && fields >> v[count]) ++count;
    std::string extra;
    const bool trailing = static_cast<bool>(fields >> extra);
    if (count != 5 || trailing)
      throw ErrorAt(path, line_number,
                    "expected 5 numbers 'x y z Xf Yf' (world mm, image pixels), found '" + line + "'");
    for (double x : v)
      if (!std::isfinite(x)) throw ErrorAt(path, line_number, "non-finite value in '" + line + "'");
    points.push_back({Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector2d(v[3], v[4])});
  }
  if (points.empty()) throw Error(path + ": no point pairs (expected lines 'x y z Xf Yf')");
  return points;
}

bool IsCoplanarZ0(const std::vector<PointPair>& points) {
  for (const PointPair& p : points)
    if (p.world.z() != 0) return false;
  return true;
}

}  // namespace hdtrack::calib
