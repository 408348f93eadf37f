#include "hdtrack/render/view_camera.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"

namespace hdtrack::render {
namespace {

constexpr double kMargin = 0.03;            // of the image size, on every side
constexpr double kBodyRadius = 0.06;        // of stature: a limb's reach beyond its joint
constexpr double kMinClearanceMm = 1500;    // camera to the nearest pelvis position along the axis

Camera LevelCamera(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, int width, int height, double f) {
  const Eigen::Vector3d z = axis.normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                                      // image down
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  return Camera::Pinhole(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0, r, -r * centre);
}

// Every frame's figure inside the image with the margin, allowing for limb radii.
bool FramesFit(const Camera& camera, std::span<const Pose> poses, double stature) {
  const double margin_x = kMargin * camera.width, margin_y = kMargin * camera.height;
  auto inside = [&](const Eigen::Vector3d& world) {
    const Eigen::Vector3d c = camera.ToCamera(world);
    if (c.z() < 500) return false;
    const double reach = camera.fx * kBodyRadius * stature / c.z();
    const Eigen::Vector2d p = camera.Project(world);
    return p.x() >= margin_x + reach && p.x() <= camera.width - 1 - margin_x - reach && p.y() >= margin_y &&
           p.y() <= camera.height - 1 - margin_y;
  };
  for (const Pose& pose : poses) {
    for (int j = 0; j < kNumJoints; ++j)
      if (!inside(pose.col(j))) return false;
    const Eigen::Vector3d head_top = pose.col(J(Joint::Head)) + Eigen::Vector3d(0, 0, kBodyRadius * stature);
    if (!inside(head_top)) return false;
    for (int j : {J(Joint::LToe), J(Joint::RToe), J(Joint::LAnkle), J(Joint::RAnkle)})
      if (!inside(Eigen::Vector3d(pose(0, j), pose(1, j), 0))) return false;
  }
  return true;
}

}  // namespace

double ParseViewAngle(std::string_view view) {
  if (view == "side") return 0;
  if (view == "front") return 90;
  if (view.starts_with("oblique:")) {
    const std::string_view number = view.substr(8);
    double angle = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), angle);
    if (ec == std::errc() && end == number.data() + number.size() && angle >= 0 && angle <= 90) return angle;
  }
  throw Error("ParseViewAngle(view) '" + std::string(view) + "': expected side, front or oblique:DEG with DEG in 0..90");
}

ViewPlacement PlaceViewCamera(double angle_deg, std::span<const Pose> poses, int width, int height, double stature,
                              double fraction) {
  if (poses.empty()) throw Error("PlaceViewCamera: no poses to frame");
  if (width <= 0 || height <= 0) throw Error("PlaceViewCamera: the image size must be positive");
  ViewPlacement placement;
  // Walking direction and the centre of the pelvis track.
  const Eigen::Vector2d start = poses.front().col(J(Joint::Pelvis)).head<2>();
  const double heading = WalkingHeading(poses, 0.3 * stature);
  placement.walk_direction = Eigen::Vector2d(std::cos(heading), std::sin(heading));
  Eigen::Vector2d low = start, high = start;
  for (const Pose& pose : poses) {
    low = low.cwiseMin(pose.col(J(Joint::Pelvis)).head<2>());
    high = high.cwiseMax(pose.col(J(Joint::Pelvis)).head<2>());
  }
  const Eigen::Vector2d centre = 0.5 * (low + high);
  placement.target = Eigen::Vector3d(centre.x(), centre.y(), 0.5 * stature);

  const Eigen::Vector2d d = placement.walk_direction;
  const Eigen::Vector2d side(-d.y(), d.x());
  const double angle = angle_deg * std::numbers::pi / 180;
  const Eigen::Vector2d axis2 = std::cos(angle) * side - std::sin(angle) * d;
  const Eigen::Vector3d axis(axis2.x(), axis2.y(), 0);
  // The camera must stand clear of the walk along its axis.
  double depth_reach = 0;
  for (const Pose& pose : poses)
    depth_reach = std::max(depth_reach, -(pose.col(J(Joint::Pelvis)).head<2>() - centre).dot(axis2));
  const double min_distance = depth_reach + kMinClearanceMm;

  const double natural_f = 0.5 * width / std::tan(30.0 * std::numbers::pi / 180);
  for (double share = fraction; share >= 0.05; share *= 0.95) {
    double distance = std::max(natural_f * stature / (share * height), min_distance);
    for (int step = 0; step < 30; ++step, distance *= 1.08) {
      const double f = share * height * distance / stature;
      const Camera camera = LevelCamera(placement.target - distance * axis, axis, width, height, f);
      if (!FramesFit(camera, poses, stature)) continue;
      placement.camera = camera;
      placement.figure_fraction = share;
      placement.distance_mm = distance;
      return placement;
    }
  }
  throw Error("PlaceViewCamera: cannot place a camera that keeps the whole walk in a " + std::to_string(width) + "x" +
              std::to_string(height) + " image (frame fewer poses, or place the camera yourself)");
}

}  // namespace hdtrack::render
