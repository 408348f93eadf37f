#pragma once
// The tracker weighs candidate poses through this interface, so core depends on
// no renderer: app fills it with render's OSMesa silhouette scorer (or a 2D
// landmark scorer). The observation for the current frame (foreground mask,
// landmarks) is given to the implementation before Score is called.
#include <span>

#include "hdtrack/core/body/person_shape.h"
#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/core/util/error.h"

namespace hdtrack {

class PoseScorer {
 public:
  virtual ~PoseScorer() = default;
  // costs[i] = the weight w_i of paper section 3 for candidate i (lower is better):
  // sum of absolute differences of silhouettes, or summed landmark distances.
  // Candidates are world poses in millimetres. Called on the hot path: no
  // allocation per call once warmed up.
  virtual void Score(std::span<const Pose> candidates, std::span<double> costs) = 0;
  // The scorer the tracker weighs its root particles with (the whole-body samples
  // before any refinement): a cheaper one on the same observation when the
  // implementation has it (silhouettes at a coarser resolution), else this one.
  virtual PoseScorer& RootScorer() { return *this; }

  // Each person's own shape (beyond the paper, core/body/person_shape.h). A scorer that
  // renders a volume (silhouettes) has widths and can keep observations for the shape
  // estimate (core/tracking/shape_estimate.h); the others (landmarks) cannot.
  virtual bool ScoresShape() const { return false; }
  // The person's width scales, for every later Score (and the root scorer's).
  virtual void SetWidthScales(const WidthScales&) {}
  // Keeps the current observation in `slot` (0, 1, ...; a kept one is replaced).
  virtual void KeepObservation(int /*slot*/) { throw Error("this scorer keeps no observations"); }
  // costs[i] for candidates[i] drawn with widths[i], on the observation kept in `slot`
  // (silhouette mismatch only: no colour term); the current observation stays current.
  virtual void ScoreKept(int /*slot*/, std::span<const Pose> /*candidates*/, std::span<const WidthScales> /*widths*/,
                         std::span<double> /*costs*/) {
    throw Error("this scorer keeps no observations");
  }
};

}  // namespace hdtrack
