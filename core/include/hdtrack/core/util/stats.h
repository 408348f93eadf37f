#pragma once
// Order statistics shared by the modules: the one median and quantile of the code base.
//   Quantile(v, q)     nearest rank: the sorted value at index floor(q (n - 1) + 0.5), never
//                      interpolated; q clamped to [0, 1].
//   Median(v)          Quantile(v, 0.5): for an even count the upper of the two middle values.
//   MidpointMedian(v)  for an even count the mean of the two middle values (the textbook
//                      median: reported statistics, Tsai's shared intrinsics).
//   MedianInPlace(s)   Median without a copy: reorders `s` (for buffers in hot paths).
// All are NaN for empty input; NaN entries are the caller's to remove.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace hdtrack {

inline double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double clamped = std::clamp(q, 0.0, 1.0);
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(std::floor(clamped * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

inline double MedianInPlace(std::span<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

inline double Median(std::vector<double> values) { return MedianInPlace(values); }

inline double MidpointMedian(std::vector<double> values) {
  const double upper = MedianInPlace(values);
  if (values.empty() || values.size() % 2 != 0) return upper;
  // After nth_element the lower middle is the largest value before the upper one.
  const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2));
  return 0.5 * (upper + lower);
}

}  // namespace hdtrack
