#pragma once
// The person's stature from the video (beyond the paper). Each frame that shows the whole
// person standing on the ground (head and feet inside the image, the blob's bottom on the
// floor) gives one reading: the blob's apparent height in world millimetres over the walking
// figure's height per stature. Readings come from wherever such frames are in the clip;
// frames that lose the feet (dark trousers on a dark floor: the blob ends at the waist) or
// merge with a shadow give wild readings, so the estimate is robust, and a clip with too few
// good frames falls back instead of stopping the run.
#include <span>
#include <string>
#include <string_view>

namespace hdtrack {

// Statures a video reading may give (wider than mocap.h's capture range: children,
// very tall people).
inline constexpr double kMinTrackedStatureMm = 1000, kMaxTrackedStatureMm = 2300;
// Assumed when nothing better is known (the model's training stature, body_build.h).
inline constexpr double kDefaultStatureMm = 1700;

enum class StatureSource { Given, Estimated, Fallback };
std::string_view StatureSourceName(StatureSource source);  // "given", "estimated", "fallback"

struct StatureEstimate {
  double stature_mm = kDefaultStatureMm;
  StatureSource source = StatureSource::Fallback;
  int frames_used = 0;
  int frames_rejected = 0;  // implausible readings and outliers
  std::string why_fallback;  // empty unless source == Fallback
};

// Readings r_i = apparent_mm[i] / height_per_stature outside [kMinTrackedStatureMm,
// kMaxTrackedStatureMm] are rejected; of the rest, those further from their median m than
// max(3 x 1.4826 x MAD, 0.03 m) (MAD: the median absolute deviation; 1.4826 MAD estimates
// the standard deviation of normal readings) are outliers. The estimate is the median of the
// readings kept. With fewer than `min_frames` kept, the estimate is `fallback_mm`, with the
// reason.
StatureEstimate EstimateStature(std::span<const double> apparent_mm, double height_per_stature, double fallback_mm,
                                int min_frames = 3);

}  // namespace hdtrack
