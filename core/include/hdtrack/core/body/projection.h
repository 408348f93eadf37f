#pragma once
// World (mm, z up) -> image (pixels) projections shared by the 2D landmark
// scorer, the landmark writer and `eval`: the calibrated perspective camera, or
// the parallel (orthographic) side and front views of the paper's section 4.1.
//
// Parallel views, with s pixels per millimetre and the world origin at (u0, v0):
//   side  (camera on -y looking along +y, a person walking along +x moves right):
//         u = u0 + s x,  v = v0 - s z
//   front (camera on +x looking along -x, at a person facing +x; the person's
//         left, +y, is on the image right):      u = u0 + s y,  v = v0 - s z
#include <Eigen/Core>
#include <optional>
#include <string_view>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

enum class ParallelView { Side, Front };
std::optional<ParallelView> ParallelViewFromName(std::string_view name);  // "side" | "front"
std::string_view ParallelViewName(ParallelView view);

class ImageProjection {
 public:
  static ImageProjection Perspective(const Camera& camera);
  static ImageProjection Parallel(ParallelView view, double px_per_mm, const Eigen::Vector2d& origin_px);

  // Pixel of a world point (NaN behind a perspective camera).
  Eigen::Vector2d Project(const Eigen::Vector3d& world) const;
  // Every joint of a pose. Allocation-free.
  void ProjectPose(const Pose& pose, Landmarks2d& out) const;

  bool IsParallel() const { return !camera_.has_value(); }
  const Camera* PerspectiveCamera() const { return camera_ ? &*camera_ : nullptr; }
  ParallelView View() const { return view_; }
  double PxPerMm() const { return px_per_mm_; }
  const Eigen::Vector2d& OriginPx() const { return origin_px_; }

 private:
  std::optional<Camera> camera_;
  ParallelView view_ = ParallelView::Side;
  double px_per_mm_ = 1;
  Eigen::Vector2d origin_px_ = Eigen::Vector2d::Zero();
};

}  // namespace hdtrack
