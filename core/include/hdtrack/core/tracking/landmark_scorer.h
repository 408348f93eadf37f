#pragma once
// The 2D landmark observation of paper section 4: a candidate's weight is the
// sum, over the given landmarks, of the Euclidean distances (pixels) between the
// candidate's projected joints and the landmarks,
//   w = sum_j || P(x_j) - l_j ||,
// with P the calibrated perspective camera or a parallel side / front view.
// Landmarks marked missing (NaN) are left out of the sum.
#include <array>
#include <optional>

#include "hdtrack/core/tracking/observation.h"
#include "hdtrack/core/tracking/pose_scorer.h"
#include "hdtrack/core/body/projection.h"

namespace hdtrack {

class LandmarkScorer : public PoseScorer {
 public:
  explicit LandmarkScorer(ImageProjection projection) : projection_(std::move(projection)) {}

  // The current frame's landmarks (pixels; NaN columns are missing).
  void SetLandmarks(const Landmarks2d& landmarks);
  void Score(std::span<const Pose> candidates, std::span<double> costs) override;

  int LandmarkCount() const { return count_; }
  // Vertical extent of the given landmarks in pixels (0 with fewer than two).
  double FigureHeightPx() const { return figure_height_px_; }
  const ImageProjection& Projection() const { return projection_; }

 private:
  ImageProjection projection_;
  Landmarks2d landmarks_ = Landmarks2d::Zero();
  std::array<int, kNumJoints> present_{};  // joints with a landmark, first count_ entries
  int count_ = 0;
  double figure_height_px_ = 0;
};

// The origin cue (world mm) from a frame's landmarks, the landmark counterpart of
// the blob's origin (paper section 5): the pelvis landmark (else the mean of the
// hips) taken to the world.
//  - parallel view: exact in the two visible axes, the depth axis is 0;
//  - perspective: the ankle lowest in the image (the stance foot) back-projected
//    onto the plane at ankle height (0.039 stature) gives the horizontal
//    position (else the lowest landmark onto the ground); the height is 0.53
//    stature above it. It is off by up to half a stride: the particles' offsets
//    from the cue absorb that.
// Empty when the landmarks lack what is needed.
std::optional<Eigen::Vector3d> OriginFromLandmarks(const Landmarks2d& landmarks, const ImageProjection& projection,
                                                   double stature_mm);

// The tracker's view of a landmark frame (after SetLandmarks): a person when at
// least three landmarks are given; the origin cue from OriginFromLandmarks
// (without depth in a parallel view); cost scale = landmarks x half the figure
// height, so confidence = 1 - 2 x mean landmark error / figure height.
FrameObservation LandmarkObservation(const LandmarkScorer& scorer, const Landmarks2d& landmarks, double stature_mm);

}  // namespace hdtrack
