#include "hdtrack/render/outline.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace hdtrack::render {
namespace {

constexpr double kFullTurn = 2 * std::numbers::pi;
constexpr int kMinSamplesPerCircle = 8;
constexpr int kMaxSamplesPerCircle = 256;

}  // namespace

OutlineProjector::OutlineProjector(const Camera& camera, int target_width, int target_height, double tolerance_px)
    : camera_(camera), width_(target_width), height_(target_height), tolerance_px_(tolerance_px),
      distorted_(camera.HasDistortion()) {
  scale_x_ = static_cast<double>(target_width) / camera.width;
  scale_y_ = static_cast<double>(target_height) / camera.height;
  ax_ = camera.fx * scale_x_;
  bx_ = (camera.cx + 0.5) * scale_x_;
  ay_ = camera.fy * scale_y_;
  by_ = (camera.cy + 0.5) * scale_y_;
  focal_target_px_ = std::max(ax_, ay_);
}

Eigen::Vector2f OutlineProjector::ToTarget(const Eigen::Vector3d& p) const {
  const double inv_z = 1.0 / p.z();
  if (!distorted_) return {static_cast<float>(ax_ * p.x() * inv_z + bx_), static_cast<float>(ay_ * p.y() * inv_z + by_)};
  const Eigen::Vector2d pixel = camera_.Distort({p.x() * inv_z, p.y() * inv_z});
  return {static_cast<float>((pixel.x() + 0.5) * scale_x_), static_cast<float>((pixel.y() + 0.5) * scale_y_)};
}

// Chord of a circle of image radius r over angle d deviates r (1 - cos(d/2)) from it;
// n = pi / acos(1 - tol / r) samples per full circle keep that within tol.
int OutlineProjector::SamplesPerCircle(double radius_mm, double depth_mm) const {
  const double radius_px = focal_target_px_ * radius_mm / std::max(depth_mm - radius_mm, kNearMm);
  if (radius_px <= tolerance_px_) return kMinSamplesPerCircle;
  const double n = std::ceil(std::numbers::pi / std::acos(1 - tolerance_px_ / radius_px));
  return std::clamp(static_cast<int>(n), kMinSamplesPerCircle, kMaxSamplesPerCircle);
}

void OutlineProjector::AddArc(const Eigen::Vector3d& centre, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                              double radius, double t0, double extent, int segments, Outlines& out) const {
  // Rotate (cos t, sin t) by a fixed step: two multiplications per point instead of trig.
  const double step = extent / segments;
  const double cs = std::cos(step), sn = std::sin(step);
  double c = std::cos(t0), s = std::sin(t0);
  const Eigen::Vector3d ru = radius * u, rv = radius * v;
  for (int i = 0; i <= segments; ++i) {
    out.points.push_back(ToTarget(centre + c * ru + s * rv));
    const double c_next = c * cs - s * sn;
    s = s * cs + c * sn;
    c = c_next;
  }
}

void OutlineProjector::AddLineInterior(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Outlines& out) const {
  if (!distorted_) return;  // a straight 3D line images to a straight line under a pinhole
  // The image of the line is nearly a parabola: splitting it into m pieces divides the
  // midpoint's deviation from the chord by m^2.
  const Eigen::Vector2f pa = ToTarget(a), pb = ToTarget(b), pm = ToTarget(0.5 * (a + b));
  const Eigen::Vector2f chord = pb - pa;
  const float length = chord.norm();
  if (length < 1e-6f) return;
  const double deviation = std::abs(chord.x() * (pm.y() - pa.y()) - chord.y() * (pm.x() - pa.x())) / length;
  const int pieces = std::min(64, static_cast<int>(std::ceil(std::sqrt(deviation / tolerance_px_))));
  for (int i = 1; i < pieces; ++i) out.points.push_back(ToTarget(a + (b - a) * (static_cast<double>(i) / pieces)));
}

void OutlineProjector::AddCone(const Cone& cone, Outlines& out) const {
  const Eigen::Vector3d c0 = camera_.ToCamera(cone.p0), c1 = camera_.ToCamera(cone.p1);
  const double r0 = cone.r0, r1 = cone.r1;
  // (written so that non-finite coordinates are skipped too)
  if (!(c0.z() - r0 >= kNearMm) || !(c1.z() - r1 >= kNearMm)) return;
  const Eigen::Vector3d axis = c1 - c0;
  const double length = axis.norm();
  if (length < 1e-9) return;
  const Eigen::Vector3d a = axis / length;
  const Eigen::Vector3d u = a.unitOrthogonal(), v = a.cross(u);
  // Lateral surface P(t, l) = c0 + l (c1 - c0) + (r0 + l (r1 - r0)) e(t), e(t) = cos t u + sin t v,
  // outward normal n(t) ~ e(t) + slope a with slope = (r0 - r1) / length. With the eye at the
  // origin, the generator at t faces the eye iff f(t) = n(t) . P(t) < 0, where
  // f(t) = A cos t + B sin t - C = R cos(t - phi) - C.
  const double slope = (r0 - r1) / length;
  const double A = u.dot(c0), B = v.dot(c0), C = -(r0 + slope * a.dot(c0));
  const double R = std::hypot(A, B);
  // Cap 0 (normal -a) faces the eye iff a.c0 > 0; cap 1 (normal +a) iff a.c1 < 0.
  const bool cap0_front = a.dot(c0) > 0, cap1_front = a.dot(c1) < 0;
  const int n0 = SamplesPerCircle(r0, c0.z()), n1 = SamplesPerCircle(r1, c1.z());

  out.starts.push_back(static_cast<int>(out.points.size()));
  if (R <= std::abs(C)) {
    // No silhouette generator: the view is inside the cone's axis cone; one rim bounds the image.
    // A rim is on the outline where its cap and the lateral surface face opposite ways.
    const bool lateral_front = C > 0;
    const bool rim0 = lateral_front != cap0_front, rim1 = lateral_front != cap1_front;
    const bool use0 = rim0 != rim1 ? rim0 : r0 / c0.z() >= r1 / c1.z();
    if (use0) AddArc(c0, u, v, r0, 0, kFullTurn, n0, out);
    else AddArc(c1, u, v, r1, 0, kFullTurn, n1, out);
    out.points.pop_back();  // the closing point repeats the first
    return;
  }
  // Generators at phi -+ alpha: f > 0 on (phi - alpha, phi + alpha), f < 0 on the rest.
  const double phi = std::atan2(B, A), alpha = std::acos(C / R);
  const double start0 = cap0_front ? phi - alpha : phi + alpha;
  const double extent0 = cap0_front ? 2 * alpha : kFullTurn - 2 * alpha;
  const double end0 = start0 + extent0;
  // Rim 1 continues from the generator at end0: over the complementary arc when exactly
  // one cap faces the eye, back over the same arc when both face away.
  const double extent1 = cap0_front != cap1_front ? kFullTurn - extent0 : -extent0;
  auto segments = [](double extent, int per_circle) {
    return std::max(1, static_cast<int>(std::ceil(std::abs(extent) / kFullTurn * per_circle)));
  };
  const Eigen::Vector3d e_end(std::cos(end0) * u + std::sin(end0) * v);
  const Eigen::Vector3d e_start(std::cos(start0) * u + std::sin(start0) * v);
  AddArc(c0, u, v, r0, start0, extent0, segments(extent0, n0), out);
  AddLineInterior(c0 + r0 * e_end, c1 + r1 * e_end, out);
  AddArc(c1, u, v, r1, end0, extent1, segments(extent1, n1), out);
  AddLineInterior(c1 + r1 * e_start, c0 + r0 * e_start, out);
}

void OutlineProjector::AddSphere(const Sphere& sphere, Outlines& out) const {
  const Eigen::Vector3d c = camera_.ToCamera(sphere.centre);
  const double r = sphere.radius, d = c.norm();
  if (!(c.z() - r >= kNearMm) || !(d > r)) return;
  // Rays from the eye graze the sphere along the circle of centre c (1 - r^2/d^2),
  // radius r sqrt(1 - r^2/d^2), in the plane perpendicular to c.
  const double shrink = 1 - r * r / (d * d);
  const Eigen::Vector3d centre = c * shrink;
  const double radius = r * std::sqrt(shrink);
  const Eigen::Vector3d w = c / d;
  const Eigen::Vector3d u = w.unitOrthogonal(), v = w.cross(u);
  out.starts.push_back(static_cast<int>(out.points.size()));
  AddArc(centre, u, v, radius, 0, kFullTurn, SamplesPerCircle(radius, centre.z()), out);
  out.points.pop_back();
}

void OutlineProjector::Project(const BodyGeometry& body, Outlines& out) const {
  auto label = [&](Part part, const Eigen::Vector3d& centre, int before) {
    if (out.Count() == before) return;  // not drawn
    out.parts.push_back(static_cast<uint8_t>(part));
    out.depths.push_back(static_cast<float>(camera_.ToCamera(centre).z()));
  };
  for (int i = 0; i < kNumCones; ++i) {
    const Cone& cone = body.cones[i];
    const int before = out.Count();
    AddCone(cone, out);
    label(BodyPiecePart(static_cast<BodyPiece>(i)), 0.5 * (cone.p0 + cone.p1), before);
  }
  const int before = out.Count();
  AddSphere(body.head, out);
  label(Part::TorsoHead, body.head.centre, before);
}

}  // namespace hdtrack::render
