#pragma once
// What the tracker is told about a frame besides what its PoseScorer sees:
// whether a person is in view, the origin cue (paper section 5: the person's 3D
// origin from the blob, or from landmarks) and the scale of the weights.
#include <Eigen/Core>
#include <optional>

namespace hdtrack {

// What the tracker is told about a frame besides what the PoseScorer sees.
struct FrameObservation {
  bool person = true;                        // false: nobody in view (no_person row)
  std::optional<Eigen::Vector3d> origin_mm;  // origin cue, world mm
  // false when the cue's depth is unknown (a parallel view): its motion then
  // tells only which way along the image the person walks, not the heading.
  bool origin_has_depth = true;
  std::optional<double> stature_mm;          // a per-frame stature measurement, mm
  double cost_scale = 1;                     // weight of a candidate explaining nothing
};

}  // namespace hdtrack
