#pragma once
// Pixel-wise agreement of foreground masks with ground truth (precision, recall, F-measure),
// summed over frames.
#include <opencv2/core.hpp>

namespace hdtrack::seg {

struct MaskScore {
  long long true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;

  // estimate and truth: CV_8U of one size, non-zero = foreground.
  void Add(const cv::Mat& estimate, const cv::Mat& truth);
  double Precision() const;  // TP / (TP + FP); 1 when nothing was detected
  double Recall() const;     // TP / (TP + FN); 1 when the truth is empty
  double F() const;          // harmonic mean of precision and recall
};

}  // namespace hdtrack::seg
