#include "hdtrack/core/body/stature.h"

#include <cmath>
#include <vector>

#include "hdtrack/core/util/stats.h"

namespace hdtrack {

std::string_view StatureSourceName(StatureSource source) {
  switch (source) {
    case StatureSource::Given: return "given";
    case StatureSource::Estimated: return "estimated";
    case StatureSource::Fallback: break;
  }
  return "fallback";
}

StatureEstimate EstimateStature(std::span<const double> apparent_mm, double height_per_stature, double fallback_mm,
                                int min_frames) {
  StatureEstimate estimate;
  std::vector<double> plausible;
  plausible.reserve(apparent_mm.size());
  for (double apparent : apparent_mm) {
    const double reading = apparent / height_per_stature;
    if (std::isfinite(reading) && reading >= kMinTrackedStatureMm && reading <= kMaxTrackedStatureMm)
      plausible.push_back(reading);
  }
  std::vector<double> kept;
  if (!plausible.empty()) {
    const double median = Median(plausible);
    std::vector<double> deviations;
    deviations.reserve(plausible.size());
    for (double r : plausible) deviations.push_back(std::abs(r - median));
    const double tolerance = std::max(3 * 1.4826 * Median(deviations), 0.03 * median);
    for (double r : plausible)
      if (std::abs(r - median) <= tolerance) kept.push_back(r);
  }
  estimate.frames_used = static_cast<int>(kept.size());
  estimate.frames_rejected = static_cast<int>(apparent_mm.size() - kept.size());
  if (estimate.frames_used < min_frames) {
    estimate.stature_mm = fallback_mm;
    estimate.source = StatureSource::Fallback;
    estimate.why_fallback = std::to_string(apparent_mm.size()) + " frames showed the whole person on the ground, " +
                            std::to_string(estimate.frames_used) + " of them with a plausible stature (" +
                            std::to_string(static_cast<int>(kMinTrackedStatureMm)) + "-" +
                            std::to_string(static_cast<int>(kMaxTrackedStatureMm)) + " mm); at least " +
                            std::to_string(min_frames) + " needed";
    return estimate;
  }
  estimate.stature_mm = Median(kept);
  estimate.source = StatureSource::Estimated;
  return estimate;
}

}  // namespace hdtrack
