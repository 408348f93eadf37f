#pragma once
// The tracker weighs candidate poses through this interface, so core depends on
// no renderer: app fills it with render's OSMesa silhouette scorer (or a 2D
// landmark scorer). The observation for the current frame (foreground mask,
// landmarks) is given to the implementation before Score is called.
#include <span>

#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

class PoseScorer {
 public:
  virtual ~PoseScorer() = default;
  // costs[i] = the weight w_i of paper section 3 for candidate i (lower is better):
  // sum of absolute differences of silhouettes, or summed landmark distances.
  // Candidates are world poses in millimetres. Called on the hot path: no
  // allocation per call once warmed up.
  virtual void Score(std::span<const Pose> candidates, std::span<double> costs) = 0;
};

}  // namespace hdtrack
