#pragma once
// Intersection over union of two binary masks (1 when both are empty), for the render suites.
#include <opencv2/core.hpp>

namespace hdtrack::test {

inline double MaskIoU(const cv::Mat& a, const cv::Mat& b) {
  const double both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
  return either > 0 ? both / either : 1.0;
}

}  // namespace hdtrack::test
