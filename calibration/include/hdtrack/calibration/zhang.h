#pragma once
// Zhang's method through OpenCV, for comparison with Tsai's: cv::calibrateCamera
// with default flags (k1, k2, p1, p2, k3), poses of held-out views by cv::solvePnP.
#include <Eigen/Core>
#include <vector>

#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/calibration/tsai.h"
#include "hdtrack/core/body/camera.h"

namespace hdtrack::calib {

struct ZhangResult {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();
  std::vector<Pose> poses;
  double rms_px = 0;  // as cv::calibrateCamera returns it

  Camera CameraForView(std::size_t view, int width, int height) const;
};

// Every view must be planar (z = 0); throws hdtrack::Error otherwise.
ZhangResult CalibrateZhang(const std::vector<View>& views, int width, int height);
Pose EstimateZhangPose(const View& view, const ZhangResult& intrinsics);

}  // namespace hdtrack::calib
