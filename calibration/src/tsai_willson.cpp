// Willson's Tsai v3.0b3 calibration sequence, step for step (cal_main.c), to
// reproduce his published results. His MINPACK lmdif settings (ftol 1e-5, xtol 1e-7,
// forward differences) end the full optimisation before the least-squares minimum
// in the flat f-Tz valley of the coplanar data; CalibrateTsai goes on to the minimum.
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <cmath>
#include <functional>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "hdtrack/calibration/tsai.h"
#include "hdtrack/core/util/error.h"
#include "lm_functor.h"
#include "tsai_linear.h"

namespace hdtrack::calib {
namespace {

// cal_main.h: MINPACK lmdif parameters.
constexpr double kFtol = 1e-5, kXtol = 1e-7, kEpsfcn = 1e-16, kFactor = 100;

using Residuals = std::function<int(const Eigen::VectorXd& x, Eigen::VectorXd& err)>;

struct ResidualFunctor : detail::LmFunctor {
  ResidualFunctor(int inputs, int values, Residuals f) : LmFunctor(inputs, values), f(std::move(f)) {}
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& err) const { return f(x, err); }
  Residuals f;
};

// MINPACK lmdif (mode 1: internal scaling; forward-difference Jacobian). Returns iterations.
int Lmdif(int values, Eigen::VectorXd* x, Residuals residuals) {
  const int n = static_cast<int>(x->size());
  Eigen::NumericalDiff<ResidualFunctor> functor(ResidualFunctor(n, values, std::move(residuals)), kEpsfcn);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<ResidualFunctor>> lm(functor);
  lm.parameters.ftol = kFtol;
  lm.parameters.xtol = kXtol;
  lm.parameters.gtol = 0;
  lm.parameters.maxfev = 1000 * n;
  lm.parameters.factor = kFactor;
  if (lm.minimize(*x) == Eigen::LevenbergMarquardtSpace::UserAsked)
    throw Error("Willson's Tsai calibration: possible handedness problem with the data");
  return static_cast<int>(lm.iter);
}

Eigen::Matrix3d ApplyRpy(const Eigen::Vector3d& a) { return RotationFromWillsonAngles(a); }

// Willson's calibration state: camera parameters, calibration constants, work arrays.
struct State {
  const std::vector<PointPair>& points;
  std::vector<Eigen::Vector3d> world;
  std::string name;
  double dpx, dpy, cx, cy, sx;
  double f = 0, kappa1 = 0, tx = 0, ty = 0, tz = 0;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();  // r1..r9, not always orthonormal
  std::vector<Eigen::Vector2d> sensor = {};          // Xd, Yd (or Xu, Yu)
  Eigen::VectorXd u = {};
  int Count() const { return static_cast<int>(points.size()); }
};

void ComputeXdYd(State& s) {
  s.sensor.resize(s.points.size());
  for (std::size_t i = 0; i < s.points.size(); ++i)
    s.sensor[i] = {s.dpx * (s.points[i].image.x() - s.cx) / s.sx, s.dpy * (s.points[i].image.y() - s.cy)};
}

void RemoveSensorDistortion(State& s) {
  for (Eigen::Vector2d& d : s.sensor) d *= 1 + s.kappa1 * d.squaredNorm();
}

void ComputeU(State& s, bool coplanar) { s.u = detail::RadialAlignmentUnknowns(s.world, s.sensor, coplanar, s.name); }

void CoplanarTxTy(State& s) {
  s.ty = detail::TyFromUnknowns(s.u, s.world, s.sensor, true);
  s.tx = s.u[2] * s.ty;
}

void CoplanarR(State& s) {
  const double r1 = s.u[0] * s.ty, r2 = s.u[1] * s.ty, r4 = s.u[3] * s.ty, r5 = s.u[4] * s.ty;
  const double r3 = std::sqrt(1 - r1 * r1 - r2 * r2);
  double r6 = std::sqrt(1 - r4 * r4 - r5 * r5);
  if (!std::signbit(r1 * r4 + r2 * r5)) r6 = -r6;
  s.r.row(0) << r1, r2, r3;
  s.r.row(1) << r4, r5, r6;
  s.r.row(2) = s.r.row(0).cross(s.r.row(1));
  s.rpy = WillsonAnglesFromRotation(s.r);
}

void NonCoplanarTxTyAndSx(State& s) {
  s.ty = detail::TyFromUnknowns(s.u, s.world, s.sensor, false);
  s.tx = s.u[3] * s.ty;  // as in v3.0b3 (the sx factor is left to the optimisation)
  s.sx = s.u.head<3>().norm() * std::abs(s.ty);
}

// ncc_compute_better_R: RPY angles from rows 1, 2 and r7, then an orthonormal R from them.
void NonCoplanarBetterR(State& s) {
  const Eigen::Vector3d row1 = s.u.head<3>() * s.ty / s.sx, row2 = s.u.segment<3>(4) * s.ty;
  Eigen::Matrix3d r;
  r.row(0) = row1;
  r.row(1) = row2;
  r.row(2) = row1.cross(row2);
  s.rpy = WillsonAnglesFromRotation(r);
  s.r = ApplyRpy(s.rpy);
}

void ApproximateFAndTz(State& s) {
  const Eigen::Vector2d f_tz = detail::ApproximateFocalAndTz(s.world, s.sensor, s.r, s.ty, s.name);
  s.f = f_tz[0];
  s.tz = f_tz[1];
  s.kappa1 = 0;  // the assumption the linear solution is made under
}

// Returns false when both rotation solutions give a negative f (handedness problem).
bool ApproximateFAndTzWithFlip(State& s) {
  ApproximateFAndTz(s);
  if (s.f >= 0) return true;
  s.r(0, 2) = -s.r(0, 2);
  s.r(1, 2) = -s.r(1, 2);
  s.r(2, 0) = -s.r(2, 0);
  s.r(2, 1) = -s.r(2, 1);
  s.rpy = WillsonAnglesFromRotation(s.r);
  ApproximateFAndTz(s);
  return s.f >= 0;
}

// |f x_cam / z_cam - Xd (1 + kappa1 |Xd|^2)| on the sensor (mm).
double SensorError(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, double f, double kappa1,
                   const Eigen::Vector2d& xd, const Eigen::Vector3d& w) {
  const Eigen::Vector3d c = r * w + t;
  const double factor = 1 + kappa1 * xd.squaredNorm();
  return std::hypot(f * c.x() / c.z() - xd.x() * factor, f * c.y() / c.z() - xd.y() * factor);
}

Eigen::Vector2d MeasuredXd(const State& s, int i, double cx, double cy, double sx) {
  return {s.dpx * (s.points[i].image.x() - cx) / sx, s.dpy * (s.points[i].image.y() - cy)};
}

void ExactFAndTz(State& s) {
  Eigen::VectorXd x(3);
  x << s.f, s.tz, s.kappa1;
  Lmdif(s.Count(), &x, [&s](const Eigen::VectorXd& p, Eigen::VectorXd& err) {
    for (int i = 0; i < s.Count(); ++i)
      err[i] = SensorError(s.r, {s.tx, s.ty, p[1]}, p[0], p[2], s.sensor[i], s.points[i].world);
    return 0;
  });
  s.f = x[0];
  s.tz = x[1];
  s.kappa1 = x[2];
}

void ThreeParameterOptimisation(State& s, bool coplanar) {
  ComputeXdYd(s);
  ComputeU(s, coplanar);
  if (coplanar) {
    CoplanarTxTy(s);
    CoplanarR(s);
  } else {
    NonCoplanarTxTyAndSx(s);
    ComputeXdYd(s);
    NonCoplanarBetterR(s);
  }
  if (!ApproximateFAndTzWithFlip(s)) throw Error("Willson's Tsai calibration: possible handedness problem with the data");
  ExactFAndTz(s);
}

// Five parameters (f, Tz, kappa1, Cx, Cy); R, Tx, Ty recomputed by the RAC at every
// evaluation, the distortion removed after (late) or before (early) the RAC.
void FiveParameterOptimisation(State& s, bool early) {
  Eigen::VectorXd x(5);
  x << s.f, s.tz, s.kappa1, s.cx, s.cy;
  Lmdif(s.Count(), &x, [&s, early](const Eigen::VectorXd& p, Eigen::VectorXd& err) {
    if (early) s.kappa1 = p[2];
    s.cx = p[3];
    s.cy = p[4];
    ComputeXdYd(s);
    if (early) RemoveSensorDistortion(s);
    ComputeU(s, true);
    CoplanarTxTy(s);
    CoplanarR(s);
    if (!ApproximateFAndTzWithFlip(s)) return -1;
    const double kappa1 = early ? 0 : p[2];
    for (int i = 0; i < s.Count(); ++i)
      err[i] = SensorError(s.r, {s.tx, s.ty, p[1]}, p[0], kappa1, s.sensor[i], s.points[i].world);
    return 0;
  });
  s.f = x[0];
  s.tz = x[1];
  s.kappa1 = x[2];
  s.cx = x[3];
  s.cy = x[4];
}

// Rx, Ry, Rz, Tx, Ty, Tz, kappa1, f, then sx (3D targets) and Cx, Cy (with `centre`).
int JointOptimisation(State& s, bool coplanar, bool centre) {
  const int n = 8 + (coplanar ? 0 : 1) + (centre ? 2 : 0);
  Eigen::VectorXd x(n);
  x.head<8>() << s.rpy, s.tx, s.ty, s.tz, s.kappa1, s.f;
  int k = 8;
  if (!coplanar) x[k++] = s.sx;
  if (centre) {
    x[k++] = s.cx;
    x[k++] = s.cy;
  }
  auto unpack = [&s, coplanar, centre](const Eigen::VectorXd& p, double* sx, double* cx, double* cy) {
    int j = 8;
    *sx = coplanar ? s.sx : p[j++];
    *cx = centre ? p[j++] : s.cx;
    *cy = centre ? p[j++] : s.cy;
  };
  const int iterations = Lmdif(s.Count(), &x, [&s, &unpack](const Eigen::VectorXd& p, Eigen::VectorXd& err) {
    double sx, cx, cy;
    unpack(p, &sx, &cx, &cy);
    const Eigen::Matrix3d r = ApplyRpy(p.head<3>());
    for (int i = 0; i < s.Count(); ++i)
      err[i] = SensorError(r, p.segment<3>(3), p[7], p[6], MeasuredXd(s, i, cx, cy, sx), s.points[i].world);
    return 0;
  });
  s.rpy = x.head<3>();
  s.r = ApplyRpy(s.rpy);
  s.tx = x[3];
  s.ty = x[4];
  s.tz = x[5];
  s.kappa1 = x[6];
  s.f = x[7];
  unpack(x, &s.sx, &s.cx, &s.cy);
  return iterations;
}

TsaiStage Snapshot(const State& s, const TsaiIntrinsics& sensor, const std::string& name) {
  TsaiIntrinsics in = sensor;
  in.f_mm = s.f;
  in.kappa1 = s.kappa1;
  in.cx = s.cx;
  in.cy = s.cy;
  in.sx = s.sx;
  Pose pose;
  pose.rotation = ApplyRpy(s.rpy);
  pose.translation = {s.tx, s.ty, s.tz};
  return {name, {in}, {pose}};
}

}  // namespace

TsaiResult CalibrateTsaiWillson(const View& view, const TsaiIntrinsics& start) {
  const bool coplanar = IsCoplanarZ0(view.points);
  const std::size_t parameters = coplanar ? 10 : 11;
  if (view.points.size() < parameters)
    throw Error((view.name.empty() ? "view" : view.name) + ": " + std::to_string(view.points.size()) +
                " points, Willson's full optimisation needs at least " + std::to_string(parameters));
  std::vector<Eigen::Vector3d> world;
  for (const PointPair& p : view.points) world.push_back(p.world);
  State s{view.points, world, view.name.empty() ? "view" : view.name, start.dpx, start.dpy, start.cx, start.cy, start.sx};
  TsaiResult result;
  result.coplanar = coplanar;
  result.sx_refined = !coplanar;
  result.centre_refined = true;
  ThreeParameterOptimisation(s, coplanar);
  result.stages.push_back(Snapshot(s, start, "f, Tz and kappa1"));
  if (coplanar) {
    FiveParameterOptimisation(s, false);
    result.stages.push_back(Snapshot(s, start, "f, Tz, kappa1, Cx, Cy (late distortion removal)"));
    FiveParameterOptimisation(s, true);
    result.stages.push_back(Snapshot(s, start, "f, Tz, kappa1, Cx, Cy (early distortion removal)"));
  }
  JointOptimisation(s, coplanar, false);
  result.stages.push_back(Snapshot(s, start, "every parameter but the image centre"));
  result.iterations = JointOptimisation(s, coplanar, true);
  result.stages.push_back(Snapshot(s, start, "every parameter"));
  const TsaiStage& last = result.stages.back();
  result.intrinsics = last.intrinsics[0];
  result.poses = last.poses;
  return result;
}

}  // namespace hdtrack::calib
