#include "hdtrack/segmentation/origin_cue.h"

#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace hdtrack::seg {
namespace {

// World point on the ray through `pixel` at camera-frame depth z.
Eigen::Vector3d BackProjectAtDepth(const Camera& camera, const Eigen::Vector2d& pixel, double z) {
  const Eigen::Vector2d n = camera.Undistort(pixel);
  return camera.rotation.transpose() * (Eigen::Vector3d(n.x() * z, n.y() * z, z) - camera.translation);
}

// Height above `feet` at which the ray through `pixel` passes closest to the vertical line
// through the feet: least squares in (t, h) of  C + t d = feet + h z.
double HeightOfRayAbove(const Camera& camera, const Eigen::Vector2d& pixel, const Eigen::Vector3d& feet) {
  const Eigen::Vector3d d = camera.RayDirection(pixel);
  const Eigen::Vector3d up(0, 0, 1);
  Eigen::Matrix<double, 3, 2> a;
  a << d, -up;
  const Eigen::Vector2d th = a.colPivHouseholderQr().solve(feet - camera.Centre());
  return th.y() - feet.z();
}

}  // namespace

std::optional<OriginCue> EstimateOrigin(const Blob& blob, const Camera& camera, double stature_mm,
                                        const OriginCueOptions& options) {
  if (!(stature_mm > 0) || blob.box.height < options.min_box_height_px) return std::nullopt;
  OriginCue cue;
  // Pixel centres at integer coordinates: the box spans from top - 0.5 to bottom + 0.5.
  const double top = blob.box.y - 0.5;
  const double bottom = blob.box.y + blob.box.height - 0.5;
  cue.box_height_px = blob.box.height;
  cue.head_in_view = blob.box.y >= options.border_margin_px;
  cue.feet_in_view = blob.Bottom() <= camera.height - options.border_margin_px;

  // Paper section 5.
  auto paper_origin = [&](double box_height_px) {
    return BackProjectAtDepth(camera, cue.paper_origin_px, camera.fy * stature_mm / box_height_px);
  };
  cue.paper_origin_px = {blob.centroid.x(), top + options.vertical_ratio * cue.box_height_px};
  cue.paper_depth_mm = camera.fy * stature_mm / cue.box_height_px;
  cue.paper_origin_mm = paper_origin(cue.box_height_px);
  // How far the origin moves for one pixel of box height (its error scale).
  cue.paper_mm_per_px = (paper_origin(cue.box_height_px - 0.5) - paper_origin(cue.box_height_px + 0.5)).norm();

  // Ground plane.
  const Eigen::Vector3d above_feet(0, 0, options.origin_height_ratio * stature_mm);
  cue.feet_px = {blob.centroid.x(), bottom};
  const std::optional<Eigen::Vector3d> feet = camera.BackProjectToPlane(cue.feet_px, 0.0);
  cue.ground_valid = feet.has_value();
  if (cue.ground_valid) {
    cue.feet_mm = *feet;
    cue.ground_origin_mm = *feet + above_feet;
    cue.apparent_stature_mm = HeightOfRayAbove(camera, {blob.centroid.x(), top}, *feet);
    const auto higher = camera.BackProjectToPlane(cue.feet_px - Eigen::Vector2d(0, 0.5), 0.0);
    const auto lower = camera.BackProjectToPlane(cue.feet_px + Eigen::Vector2d(0, 0.5), 0.0);
    cue.ground_mm_per_px = higher && lower ? (*higher - *lower).norm() : std::numeric_limits<double>::infinity();
  } else {
    cue.ground_origin_mm = cue.paper_origin_mm;
    cue.apparent_stature_mm = std::numeric_limits<double>::quiet_NaN();
    cue.ground_mm_per_px = std::numeric_limits<double>::infinity();
  }

  // Fused: inverse-variance weights, each cue's variance taken as its squared
  // millimetres-per-pixel (both rest on one measured row: the box height, the box bottom).
  const bool use_ground = cue.ground_valid && cue.feet_in_view && std::isfinite(cue.ground_mm_per_px);
  const bool use_paper = cue.head_in_view || !use_ground;
  if (use_ground && use_paper) {
    const double wp = 1 / std::max(cue.paper_mm_per_px * cue.paper_mm_per_px, 1e-12);
    const double wg = 1 / std::max(cue.ground_mm_per_px * cue.ground_mm_per_px, 1e-12);
    cue.origin_mm = (wp * cue.paper_origin_mm + wg * cue.ground_origin_mm) / (wp + wg);
  } else {
    cue.origin_mm = use_ground ? cue.ground_origin_mm : cue.paper_origin_mm;
  }
  return cue;
}

}  // namespace hdtrack::seg
