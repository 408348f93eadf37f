#include "hdtrack/render/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace hdtrack::render {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

void AddVertex(BodyMesh& mesh, const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector3d& local,
               int piece) {
  mesh.vertices.push_back({p.cast<float>(), n.normalized().cast<float>(), local.cast<float>(), piece});
}

void AddQuad(BodyMesh& mesh, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
}

// The quads between consecutive latitudes of a (latitudes + 1) x (around + 1) vertex grid.
void AddLatitudeQuads(BodyMesh& mesh, uint32_t first, int latitudes, int around) {
  const uint32_t row = around + 1;
  for (int i = 0; i < latitudes; ++i)
    for (int k = 0; k < around; ++k) {
      const uint32_t p = first + i * row + k;
      AddQuad(mesh, p, p + row, p + row + 1, p + 1);
    }
}

double SignedPower(double value, double exponent) { return std::copysign(std::pow(std::abs(value), exponent), value); }

// Point in the superquadric's own frame at latitude eta in [-pi/2, pi/2] and longitude omega.
Eigen::Vector3d SuperquadricPoint(const Superquadric& q, double eta, double omega) {
  const double along = SignedPower(std::sin(eta), q.end_exponent);
  const double across = std::pow(std::max(0.0, std::cos(eta)), q.end_exponent);
  const Eigen::Vector2d section = 0.5 * (1 - along) * q.bottom + 0.5 * (1 + along) * q.top;
  return {section.x() * across * SignedPower(std::cos(omega), q.section_exponent),
          section.y() * across * SignedPower(std::sin(omega), q.section_exponent), q.half_length * along};
}

}  // namespace

void TessellateCone(const Cone& cone, int piece, int around, int rings, BodyMesh& mesh) {
  const Eigen::Vector3d axis = cone.p1 - cone.p0;
  const double length = axis.norm();
  if (length < 1e-9) return;
  const Eigen::Vector3d a = axis / length;
  const Eigen::Vector3d u = a.unitOrthogonal(), v = a.cross(u);
  const double slope = (cone.r0 - cone.r1) / length;  // outward normal ~ e(t) + slope a
  // Lateral grid: (rings + 1) x (around + 1) vertices (the seam is duplicated for the texture frame).
  const uint32_t lateral = static_cast<uint32_t>(mesh.vertices.size());
  for (int i = 0; i <= rings; ++i) {
    const double l = static_cast<double>(i) / rings;
    const Eigen::Vector3d centre = cone.p0 + l * axis;
    const double radius = cone.r0 + l * (cone.r1 - cone.r0);
    for (int k = 0; k <= around; ++k) {
      const double t = kTwoPi * k / around;
      const Eigen::Vector3d e = std::cos(t) * u + std::sin(t) * v;
      AddVertex(mesh, centre + radius * e, e + slope * a,
                {radius * std::cos(t), radius * std::sin(t), l * length}, piece);
    }
  }
  const uint32_t row = around + 1;
  for (int i = 0; i < rings; ++i)
    for (int k = 0; k < around; ++k) {
      const uint32_t p = lateral + i * row + k;
      AddQuad(mesh, p, p + 1, p + row + 1, p + row);
    }
  // Caps: a fan around each end centre.
  for (int end = 0; end < 2; ++end) {
    const Eigen::Vector3d centre = end == 0 ? cone.p0 : cone.p1;
    const double radius = end == 0 ? cone.r0 : cone.r1;
    const Eigen::Vector3d normal = end == 0 ? -a : a;
    const uint32_t hub = static_cast<uint32_t>(mesh.vertices.size());
    AddVertex(mesh, centre, normal, {0, 0, end * length}, piece);
    for (int k = 0; k <= around; ++k) {
      const double t = kTwoPi * k / around;
      AddVertex(mesh, centre + radius * (std::cos(t) * u + std::sin(t) * v), normal,
                {radius * std::cos(t), radius * std::sin(t), end * length}, piece);
    }
    for (int k = 0; k < around; ++k) mesh.indices.insert(mesh.indices.end(), {hub, hub + 1 + k, hub + 2 + k});
  }
}

void TessellateSphere(const Sphere& sphere, int piece, int around, BodyMesh& mesh) {
  const int latitudes = std::max(2, around / 2);
  const uint32_t first = static_cast<uint32_t>(mesh.vertices.size());
  for (int i = 0; i <= latitudes; ++i) {
    const double polar = std::numbers::pi * i / latitudes;  // 0 at the top
    for (int k = 0; k <= around; ++k) {
      const double t = kTwoPi * k / around;
      const Eigen::Vector3d n(std::sin(polar) * std::cos(t), std::sin(polar) * std::sin(t), std::cos(polar));
      AddVertex(mesh, sphere.centre + sphere.radius * n, n, sphere.radius * n, piece);
    }
  }
  AddLatitudeQuads(mesh, first, latitudes, around);
}

void TessellateSuperquadric(const Superquadric& q, int piece, int around, BodyMesh& mesh) {
  const int latitudes = std::max(2, around / 2);
  const uint32_t first = static_cast<uint32_t>(mesh.vertices.size());
  constexpr double kStep = 1e-4;  // radians, for the tangents
  for (int i = 0; i <= latitudes; ++i) {
    const double eta = std::numbers::pi * (static_cast<double>(i) / latitudes - 0.5);
    for (int k = 0; k <= around; ++k) {
      const double omega = kTwoPi * k / around;
      const Eigen::Vector3d local = SuperquadricPoint(q, eta, omega);
      Eigen::Vector3d normal = Eigen::Vector3d::UnitZ() * (i < latitudes / 2 ? -1.0 : 1.0);  // the poles
      if (i > 0 && i < latitudes) {
        const Eigen::Vector3d d_omega = SuperquadricPoint(q, eta, omega + kStep) - SuperquadricPoint(q, eta, omega - kStep);
        const Eigen::Vector3d d_eta = SuperquadricPoint(q, eta + kStep, omega) - SuperquadricPoint(q, eta - kStep, omega);
        const Eigen::Vector3d n = d_omega.cross(d_eta);  // outward for this parametrisation
        if (n.norm() > 1e-12) normal = n;
      }
      AddVertex(mesh, q.centre + q.axes * local, q.axes * normal, local, piece);
    }
  }
  AddLatitudeQuads(mesh, first, latitudes, around);
}

void TessellateBody(const BodyGeometry& body, int around, int rings, BodyMesh& mesh) {
  for (int c = 0; c < kNumCones; ++c) TessellateCone(body.cones[c], c, around, rings, mesh);
  TessellateSphere(body.head, kHeadPiece, around, mesh);
}

}  // namespace hdtrack::render
