#include "hdtrack/segmentation/evaluation.h"

#include "hdtrack/core/util/error.h"

namespace hdtrack::seg {

void MaskScore::Add(const cv::Mat& estimate, const cv::Mat& truth) {
  if (estimate.size() != truth.size() || estimate.type() != CV_8U || truth.type() != CV_8U)
    throw Error("mask score: estimate and truth must be 8-bit single-channel images of one size");
  for (int y = 0; y < truth.rows; ++y) {
    const auto* e = estimate.ptr<std::uint8_t>(y);
    const auto* t = truth.ptr<std::uint8_t>(y);
    long long tp = 0, fp = 0, fn = 0;
    for (int x = 0; x < truth.cols; ++x) {
      const bool is_e = e[x] != 0, is_t = t[x] != 0;
      tp += is_e & is_t;
      fp += is_e & !is_t;
      fn += !is_e & is_t;
    }
    true_positive += tp;
    false_positive += fp;
    false_negative += fn;
    true_negative += truth.cols - tp - fp - fn;
  }
}

double MaskScore::Precision() const {
  const long long detected = true_positive + false_positive;
  return detected == 0 ? 1.0 : static_cast<double>(true_positive) / static_cast<double>(detected);
}

double MaskScore::Recall() const {
  const long long actual = true_positive + false_negative;
  return actual == 0 ? 1.0 : static_cast<double>(true_positive) / static_cast<double>(actual);
}

double MaskScore::F() const {
  const double p = Precision(), r = Recall();
  return p + r == 0 ? 0.0 : 2 * p * r / (p + r);
}

}  // namespace hdtrack::seg
