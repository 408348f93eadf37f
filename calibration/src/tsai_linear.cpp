#include "tsai_linear.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "hdtrack/core/util/error.h"

namespace hdtrack::calib::detail {
namespace {

constexpr double kTiny = 1e-8;  // Willson's EPSILON for vanishing RAC terms

// Least squares M a = b that refuses rank-deficient systems.
Eigen::VectorXd SolveFullRank(const Eigen::MatrixXd& m, const Eigen::VectorXd& b, const std::string& view,
                              const std::string& what) {
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m);
  qr.setThreshold(1e-12);
  if (qr.rank() < m.cols()) throw Error(view + ": " + what);
  return qr.solve(b);
}

// The point imaged farthest from the image centre, where the signs of x, y are surest.
std::size_t FarthestFromCentre(const std::vector<Eigen::Vector2d>& sensor) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < sensor.size(); ++i)
    if (sensor[i].squaredNorm() > sensor[best].squaredNorm()) best = i;
  return best;
}

// Tsai divides the RAC unknowns by Ty: a world origin imaged near the centre row makes
// Ty ~ 0 and the system ill-conditioned. Working about the point imaged farthest from
// that row keeps |Ty| large; the translation is moved back afterwards.
std::size_t FarthestFromCentreRow(const std::vector<Eigen::Vector2d>& sensor) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < sensor.size(); ++i)
    if (std::abs(sensor[i].y()) > std::abs(sensor[best].y())) best = i;
  return best;
}

}  // namespace

Eigen::VectorXd RadialAlignmentUnknowns(const std::vector<Eigen::Vector3d>& world,
                                        const std::vector<Eigen::Vector2d>& sensor, bool coplanar,
                                        const std::string& view) {
  const Eigen::Index n = static_cast<Eigen::Index>(world.size());
  Eigen::MatrixXd m(n, coplanar ? 5 : 7);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& w = world[i];
    const double xd = sensor[i].x(), yd = sensor[i].y();
    if (coplanar) m.row(i) << yd * w.x(), yd * w.y(), yd, -xd * w.x(), -xd * w.y();
    else m.row(i) << yd * w.x(), yd * w.y(), yd * w.z(), yd, -xd * w.x(), -xd * w.y(), -xd * w.z();
    b[i] = xd;
  }
  return SolveFullRank(m, b, view,
                       coplanar ? "the planar points do not determine the pose (fewer than 5 in general position, or "
                                  "collinear)"
                                : "the 3D points do not determine the pose (fewer than 7, or the target is planar but "
                                  "not in z = 0)");
}

double TyFromUnknowns(const Eigen::VectorXd& u, const std::vector<Eigen::Vector3d>& world,
                      const std::vector<Eigen::Vector2d>& sensor, bool coplanar) {
  double ty2;
  if (coplanar) {
    // From the orthonormality of the top-left 2x2 block of R (Tsai 1987, eq. 15).
    const double r1p = u[0], r2p = u[1], r4p = u[3], r5p = u[4];
    if (std::abs(r1p) < kTiny && std::abs(r2p) < kTiny) ty2 = 1 / (r4p * r4p + r5p * r5p);
    else if (std::abs(r4p) < kTiny && std::abs(r5p) < kTiny) ty2 = 1 / (r1p * r1p + r2p * r2p);
    else if (std::abs(r1p) < kTiny && std::abs(r4p) < kTiny) ty2 = 1 / (r2p * r2p + r5p * r5p);
    else if (std::abs(r2p) < kTiny && std::abs(r5p) < kTiny) ty2 = 1 / (r1p * r1p + r4p * r4p);
    else {
      const double sr = r1p * r1p + r2p * r2p + r4p * r4p + r5p * r5p;
      const double det = r1p * r5p - r4p * r2p;
      ty2 = (sr - std::sqrt(std::max(0.0, sr * sr - 4 * det * det))) / (2 * det * det);
    }
  } else {
    ty2 = 1 / u.segment<3>(4).squaredNorm();  // row 2 of R is a unit vector
  }
  // Sign: the far point's camera x, y must have the signs of its Xd, Yd.
  const std::size_t far = FarthestFromCentre(sensor);
  const Eigen::Vector3d& w = world[far];
  const double ty = std::sqrt(ty2);
  const double x = coplanar ? (u[0] * w.x() + u[1] * w.y() + u[2]) * ty : (u.head<3>().dot(w) + u[3]) * ty;
  const double y = coplanar ? (u[3] * w.x() + u[4] * w.y() + 1) * ty : (u.segment<3>(4).dot(w) + 1) * ty;
  const bool flip = std::signbit(x) != std::signbit(sensor[far].x()) || std::signbit(y) != std::signbit(sensor[far].y());
  return flip ? -ty : ty;
}

Eigen::Vector2d ApproximateFocalAndTz(const std::vector<Eigen::Vector3d>& world,
                                      const std::vector<Eigen::Vector2d>& sensor, const Eigen::Matrix3d& r,
                                      double ty, const std::string& view) {
  const Eigen::Index n = static_cast<Eigen::Index>(world.size());
  Eigen::MatrixXd m(n, 2);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& w = world[i];
    const double yd = sensor[i].y();
    m(i, 0) = r.row(1).dot(w) + ty;
    m(i, 1) = -yd;
    b[i] = r.row(2).dot(w) * yd;
  }
  return SolveFullRank(m, b, view, "cannot solve for f and Tz (all points on the image centre row?)");
}

namespace {

struct RacSolution {
  Eigen::Matrix3d r;  // rows from the RAC, third row from their cross product
  double tx = 0, ty = 0, sx_scale = 1;
};

RacSolution CoplanarRac(const std::vector<Eigen::Vector3d>& world, const std::vector<Eigen::Vector2d>& sensor,
                        const std::string& view) {
  const Eigen::VectorXd u = RadialAlignmentUnknowns(world, sensor, true, view);
  RacSolution s;
  s.ty = TyFromUnknowns(u, world, sensor, true);
  s.tx = u[2] * s.ty;
  const double r1 = u[0] * s.ty, r2 = u[1] * s.ty, r4 = u[3] * s.ty, r5 = u[4] * s.ty;
  const double r3 = std::sqrt(std::max(0.0, 1 - r1 * r1 - r2 * r2));
  double r6 = std::sqrt(std::max(0.0, 1 - r4 * r4 - r5 * r5));
  if (!std::signbit(r1 * r4 + r2 * r5)) r6 = -r6;  // rows 1 and 2 orthogonal
  s.r.row(0) << r1, r2, r3;
  s.r.row(1) << r4, r5, r6;
  s.r.row(2) = s.r.row(0).cross(s.r.row(1));
  return s;
}

RacSolution NonCoplanarRac(const std::vector<Eigen::Vector3d>& world, const std::vector<Eigen::Vector2d>& sensor,
                           const std::string& view) {
  const Eigen::VectorXd u = RadialAlignmentUnknowns(world, sensor, false, view);
  RacSolution s;
  s.ty = TyFromUnknowns(u, world, sensor, false);
  s.sx_scale = u.head<3>().norm() * std::abs(s.ty);
  s.tx = u[3] * s.ty / s.sx_scale;
  s.r.row(0) = u.head<3>().transpose() * s.ty / s.sx_scale;
  s.r.row(1) = u.segment<3>(4).transpose() * s.ty;
  s.r.row(2) = s.r.row(0).cross(s.r.row(1));
  return s;
}

}  // namespace

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

LinearEstimate RadialAlignmentStage(const std::vector<PointPair>& points, const std::vector<Eigen::Vector2d>& sensor,
                                    bool coplanar, const std::string& view) {
  const std::size_t needed = coplanar ? 5 : 7;
  if (points.size() < needed)
    throw Error(view + ": " + std::to_string(points.size()) + " points, Tsai's " +
                (coplanar ? "coplanar" : "non-coplanar") + " method needs at least " + std::to_string(needed));
  const Eigen::Vector3d origin = points[FarthestFromCentreRow(sensor)].world;
  std::vector<Eigen::Vector3d> world(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) world[i] = points[i].world - origin;

  RacSolution rac = coplanar ? CoplanarRac(world, sensor, view) : NonCoplanarRac(world, sensor, view);
  Eigen::Vector2d f_tz = ApproximateFocalAndTz(world, sensor, rac.r, rac.ty, view);
  if (f_tz[0] < 0 && !coplanar)
    throw Error(view + ": negative focal length: the world frame is probably left-handed relative to the image "
                "(x along columns, y along rows)");
  if (f_tz[0] < 0) {
    // A planar target leaves the sign of r3, r6 open: take the other solution, flipping
    // r3, r6 and hence r7, r8 (Tsai 1987, step iii).
    rac.r(0, 2) = -rac.r(0, 2);
    rac.r(1, 2) = -rac.r(1, 2);
    rac.r(2, 0) = -rac.r(2, 0);
    rac.r(2, 1) = -rac.r(2, 1);
    f_tz = ApproximateFocalAndTz(world, sensor, rac.r, rac.ty, view);
    if (f_tz[0] < 0)
      throw Error(view + ": negative focal length for both rotation solutions: the world frame is "
                  "probably left-handed relative to the image (x along columns, y along rows)");
  }
  LinearEstimate e;
  e.pose.rotation = NearestRotation(rac.r);
  // Re-solve f, Tz for the orthonormal rotation the later stages start from.
  f_tz = ApproximateFocalAndTz(world, sensor, e.pose.rotation, rac.ty, view);
  e.f = f_tz[0];
  e.sx_scale = rac.sx_scale;
  // x_cam = R (w - origin) + T'  =>  T = T' - R origin.
  e.pose.translation = Eigen::Vector3d(rac.tx, rac.ty, f_tz[1]) - e.pose.rotation * origin;
  return e;
}

}  // namespace hdtrack::calib::detail
