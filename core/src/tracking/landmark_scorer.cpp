#include "hdtrack/core/tracking/landmark_scorer.h"

#include <cmath>
#include <stdexcept>

#include "hdtrack/core/util/error.h"

namespace hdtrack {

void LandmarkScorer::SetLandmarks(const Landmarks2d& landmarks) {
  landmarks_ = landmarks;
  count_ = 0;
  double top = INFINITY, bottom = -INFINITY;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!std::isfinite(landmarks(0, j)) || !std::isfinite(landmarks(1, j))) continue;
    present_[count_++] = j;
    top = std::min(top, landmarks(1, j));
    bottom = std::max(bottom, landmarks(1, j));
  }
  figure_height_px_ = count_ >= 2 ? bottom - top : 0.0;
}

void LandmarkScorer::Score(std::span<const Pose> candidates, std::span<double> costs) {
  if (candidates.size() != costs.size())
    throw std::invalid_argument("LandmarkScorer::Score: candidates and costs differ in size");
  for (size_t i = 0; i < candidates.size(); ++i) {
    double sum = 0;
    for (int k = 0; k < count_; ++k) {
      const int j = present_[k];
      sum += (projection_.Project(candidates[i].col(j)) - landmarks_.col(j)).norm();
    }
    // A joint behind a perspective camera projects to NaN: the worst possible candidate.
    costs[i] = std::isfinite(sum) ? sum : INFINITY;
  }
}

std::optional<Eigen::Vector3d> OriginFromLandmarks(const Landmarks2d& landmarks, const ImageProjection& projection,
                                                   double stature_mm) {
  auto present = [&](int j) { return std::isfinite(landmarks(0, j)) && std::isfinite(landmarks(1, j)); };
  Eigen::Vector2d centre_px;
  const int pelvis = J(Joint::Pelvis), l_hip = J(Joint::LHip), r_hip = J(Joint::RHip);
  if (present(pelvis))
    centre_px = landmarks.col(pelvis);
  else if (present(l_hip) && present(r_hip))
    centre_px = 0.5 * (landmarks.col(l_hip) + landmarks.col(r_hip));
  else if (present(l_hip) || present(r_hip))
    centre_px = landmarks.col(present(l_hip) ? l_hip : r_hip);
  else
    return std::nullopt;

  if (projection.IsParallel()) {
    const double s = projection.PxPerMm();
    const double horizontal = (centre_px.x() - projection.OriginPx().x()) / s;
    const double up = (projection.OriginPx().y() - centre_px.y()) / s;
    return projection.View() == ParallelView::Side ? Eigen::Vector3d(horizontal, 0, up)
                                                   : Eigen::Vector3d(0, horizontal, up);
  }
  // Perspective: the stance foot stands on the ground. Take the ankle lowest in
  // the image as the stance ankle and back-project it onto the plane at ankle
  // height (0.039 stature); else the lowest landmark onto the ground.
  const Camera& camera = *projection.PerspectiveCamera();
  constexpr double kAnkleHeightRatio = 0.039;
  const int l_ankle = J(Joint::LAnkle), r_ankle = J(Joint::RAnkle);
  std::optional<Eigen::Vector3d> feet;
  if (present(l_ankle) || present(r_ankle)) {
    const int stance = !present(r_ankle) || (present(l_ankle) && landmarks(1, l_ankle) > landmarks(1, r_ankle))
                           ? l_ankle : r_ankle;
    feet = camera.BackProjectToPlane(landmarks.col(stance), kAnkleHeightRatio * stature_mm);
  }
  if (!feet) {
    int lowest = -1;
    for (int j = 0; j < kNumJoints; ++j)
      if (present(j) && (lowest < 0 || landmarks(1, j) > landmarks(1, lowest))) lowest = j;
    feet = camera.BackProjectToPlane(Eigen::Vector2d(centre_px.x(), landmarks(1, lowest)), 0.0);
  }
  if (!feet) return std::nullopt;
  return Eigen::Vector3d(feet->x(), feet->y(), kPelvisHeightPerStature * stature_mm);
}

FrameObservation LandmarkObservation(const LandmarkScorer& scorer, const Landmarks2d& landmarks, double stature_mm) {
  FrameObservation observation;
  observation.person = scorer.LandmarkCount() >= 3 && scorer.FigureHeightPx() > 0;
  if (!observation.person) return observation;
  observation.origin_mm = OriginFromLandmarks(landmarks, scorer.Projection(), stature_mm);
  observation.origin_has_depth = !scorer.Projection().IsParallel();
  observation.cost_scale = scorer.LandmarkCount() * 0.5 * scorer.FigureHeightPx();
  return observation;
}

}  // namespace hdtrack
