#include "hdtrack/core/body/projection.h"

namespace hdtrack {

std::optional<ParallelView> ParallelViewFromName(std::string_view name) {
  if (name == "side") return ParallelView::Side;
  if (name == "front") return ParallelView::Front;
  return std::nullopt;
}

std::string_view ParallelViewName(ParallelView view) { return view == ParallelView::Side ? "side" : "front"; }

ImageProjection ImageProjection::Perspective(const Camera& camera) {
  ImageProjection projection;
  projection.camera_ = camera;
  return projection;
}

ImageProjection ImageProjection::Parallel(ParallelView view, double px_per_mm, const Eigen::Vector2d& origin_px) {
  ImageProjection projection;
  projection.view_ = view;
  projection.px_per_mm_ = px_per_mm;
  projection.origin_px_ = origin_px;
  return projection;
}

Eigen::Vector2d ImageProjection::Project(const Eigen::Vector3d& world) const {
  if (camera_) return camera_->Project(world);
  const double horizontal = view_ == ParallelView::Side ? world.x() : world.y();
  return {origin_px_.x() + px_per_mm_ * horizontal, origin_px_.y() - px_per_mm_ * world.z()};
}

void ImageProjection::ProjectPose(const Pose& pose, Landmarks2d& out) const {
  for (int j = 0; j < kNumJoints; ++j) out.col(j) = Project(pose.col(j));
}

}  // namespace hdtrack
