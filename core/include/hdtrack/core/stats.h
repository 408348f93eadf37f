#pragma once
// Order statistics shared by the modules.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hdtrack {

// The q-quantile (0 <= q <= 1) of `values` by nearest rank: the element at index
// floor(q * (n - 1) + 0.5) of the sorted values, so no value is interpolated. NaN when
// `values` is empty.
inline double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double clamped = std::clamp(q, 0.0, 1.0);
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(std::floor(clamped * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), at, values.end());
  return *at;
}

// The median: for an even count the upper of the two middle values (Quantile(values, 0.5)).
inline double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

}  // namespace hdtrack
