#include "tsai_refine.h"

#include <Eigen/Geometry>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>
#include <unsupported/Eigen/NonLinearOptimization>

#include "hdtrack/core/body/camera.h"
#include "lm_functor.h"

namespace hdtrack::calib::detail {
namespace {

constexpr int kLocalParameters = kNumIntrinsics + kPoseParameters;
using Jet = Eigen::AutoDiffScalar<Eigen::Matrix<double, kLocalParameters, 1>>;

inline double ValueOf(double x) { return x; }
inline double ValueOf(const Jet& x) { return x.value(); }

// Rodrigues: rotates p by the rotation vector w (first order near w = 0 so that
// derivatives stay finite there).
template <typename T>
Eigen::Matrix<T, 3, 1> Rotate(const T* w, const Eigen::Vector3d& p) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  const T wxp[3] = {w[1] * p.z() - w[2] * p.y(), w[2] * p.x() - w[0] * p.z(), w[0] * p.y() - w[1] * p.x()};
  Eigen::Matrix<T, 3, 1> out;
  if (ValueOf(theta2) > 1e-24) {
    const T theta = sqrt(theta2);
    const T c = cos(theta), s = sin(theta);
    const T wdotp = w[0] * p.x() + w[1] * p.y() + w[2] * p.z();
    const T a = s / theta, b = (1.0 - c) / theta2;
    for (int i = 0; i < 3; ++i) out[i] = p[i] * c + wxp[i] * a + w[i] * wdotp * b;
  } else {
    for (int i = 0; i < 3; ++i) out[i] = p[i] + wxp[i];
  }
  return out;
}

// Residual of one point: `in` = f, kappa1, Cx, Cy, sx; `pose` = rotation vector, T.
template <typename T>
void PointResidual(const T* in, const T* pose, const Eigen::Vector3d& world, const Eigen::Vector2d& image,
                   double dpx, double dpy, TsaiObjective objective, T* r) {
  const Eigen::Matrix<T, 3, 1> rotated = Rotate(pose, world);
  const T xc = rotated[0] + pose[3], yc = rotated[1] + pose[4], zc = rotated[2] + pose[5];
  const T xu = in[kF] * xc / zc, yu = in[kF] * yc / zc;  // undistorted sensor mm
  if (objective == TsaiObjective::kUndistortedSensor) {
    // Willson: undistort the measured point with the current centre, sx and kappa1.
    const T xd = dpx * (image.x() - in[kCx]) / in[kSx];
    const T yd = dpy * (image.y() - in[kCy]);
    const T factor = 1.0 + in[kKappa1] * (xd * xd + yd * yd);
    r[0] = xu - xd * factor;
    r[1] = yu - yd * factor;
    return;
  }
  // Distort the projection: rd^2 = s solves s (1 + kappa1 s)^2 = ru^2. The root is found
  // in doubles, then one Newton step in T carries the exact first derivatives.
  const T ru2 = xu * xu + yu * yu;
  const double k0 = ValueOf(in[kKappa1]), q0 = ValueOf(ru2);
  double rd0 = TsaiDistortedRadius(k0, std::sqrt(q0));
  if (!std::isfinite(rd0)) rd0 = 1 / std::sqrt(-3 * k0);  // past the fold: its turning point
  const double s0 = rd0 * rd0;
  const double slope = (1 + k0 * s0) * (1 + 3 * k0 * s0);
  T s = T(s0);
  if (std::abs(slope) > 1e-12) {
    const T one_plus = 1.0 + in[kKappa1] * s0;
    s = s0 - (s0 * one_plus * one_plus - ru2) / slope;
  }
  const T scale = 1.0 / (1.0 + in[kKappa1] * s);  // Xd = Xu / (1 + kappa1 rd^2)
  r[0] = in[kSx] * xu * scale / dpx + in[kCx] - image.x();
  r[1] = yu * scale / dpy + in[kCy] - image.y();
}

struct Functor : LmFunctor {
  Functor(const TsaiProblem& problem, const std::vector<int>& free, const Eigen::VectorXd& base)
      : LmFunctor(static_cast<int>(free.size()), problem.NumResiduals()),
        problem(problem), free(free), full(base) {}

  void Scatter(const Eigen::VectorXd& x) const {
    for (std::size_t j = 0; j < free.size(); ++j) full[free[j]] = x[static_cast<Eigen::Index>(j)];
  }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& residuals) const {
    Scatter(x);
    problem.Residuals(full, &residuals);
    return residuals.allFinite() ? 0 : -1;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jacobian) const {
    Scatter(x);
    problem.Jacobian(full, free, &jacobian);
    return 0;
  }

  const TsaiProblem& problem;
  const std::vector<int>& free;
  mutable Eigen::VectorXd full;
};

}  // namespace

TsaiProblem::TsaiProblem(const std::vector<View>& views, double dpx, double dpy, TsaiObjective objective)
    : num_views_(static_cast<int>(views.size())), dpx_(dpx), dpy_(dpy), objective_(objective) {
  for (int v = 0; v < num_views_; ++v)
    for (const PointPair& p : views[v].points) observations_.push_back({v, p.world, p.image});
}

Eigen::VectorXd TsaiProblem::Pack(const TsaiIntrinsics& in, const std::vector<Pose>& poses) const {
  Eigen::VectorXd p(kNumIntrinsics + kPoseParameters * num_views_);
  p[kF] = in.f_mm;
  p[kKappa1] = in.kappa1;
  p[kCx] = in.cx;
  p[kCy] = in.cy;
  p[kSx] = in.sx;
  for (int v = 0; v < num_views_; ++v) {
    const Eigen::AngleAxisd aa(poses[v].rotation);
    p.segment<3>(PoseIndex(v, 0)) = aa.angle() * aa.axis();
    p.segment<3>(PoseIndex(v, 3)) = poses[v].translation;
  }
  return p;
}

void TsaiProblem::Unpack(const Eigen::VectorXd& p, TsaiIntrinsics* in, std::vector<Pose>* poses) const {
  in->f_mm = p[kF];
  in->kappa1 = p[kKappa1];
  in->cx = p[kCx];
  in->cy = p[kCy];
  in->sx = p[kSx];
  poses->resize(num_views_);
  for (int v = 0; v < num_views_; ++v) {
    const Eigen::Vector3d w = p.segment<3>(PoseIndex(v, 0));
    const double angle = w.norm();
    (*poses)[v].rotation =
        angle > 0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    (*poses)[v].translation = p.segment<3>(PoseIndex(v, 3));
  }
}

void TsaiProblem::Residuals(const Eigen::VectorXd& p, Eigen::VectorXd* r) const {
  r->resize(NumResiduals());
  for (std::size_t i = 0; i < observations_.size(); ++i) {
    const Observation& o = observations_[i];
    PointResidual(p.data(), p.data() + PoseIndex(o.view, 0), o.world, o.image, dpx_, dpy_, objective_,
                  r->data() + 2 * i);
  }
}

void TsaiProblem::Jacobian(const Eigen::VectorXd& p, const std::vector<int>& free, Eigen::MatrixXd* jacobian) const {
  std::vector<int> column(static_cast<std::size_t>(p.size()), -1);
  for (std::size_t j = 0; j < free.size(); ++j) column[free[j]] = static_cast<int>(j);
  jacobian->setZero(NumResiduals(), static_cast<Eigen::Index>(free.size()));
  Jet local[kLocalParameters];
  for (std::size_t i = 0; i < observations_.size(); ++i) {
    const Observation& o = observations_[i];
    int packed[kLocalParameters];
    for (int k = 0; k < kNumIntrinsics; ++k) packed[k] = k;
    for (int k = 0; k < kPoseParameters; ++k) packed[kNumIntrinsics + k] = PoseIndex(o.view, k);
    for (int k = 0; k < kLocalParameters; ++k)
      local[k] = Jet(p[packed[k]], kLocalParameters, k);
    Jet r[2];
    PointResidual(local, local + kNumIntrinsics, o.world, o.image, dpx_, dpy_, objective_, r);
    for (int k = 0; k < kLocalParameters; ++k) {
      const int col = column[packed[k]];
      if (col < 0) continue;
      (*jacobian)(2 * i, col) = r[0].derivatives()[k];
      (*jacobian)(2 * i + 1, col) = r[1].derivatives()[k];
    }
  }
}

int TsaiProblem::Minimise(const std::vector<int>& free, Eigen::VectorXd* params) const {
  Functor functor(*this, free, *params);
  Eigen::VectorXd x(free.size());
  for (std::size_t j = 0; j < free.size(); ++j) x[static_cast<Eigen::Index>(j)] = (*params)[free[j]];
  Eigen::LevenbergMarquardt<Functor> lm(functor);
  lm.parameters.ftol = 1e-15;
  lm.parameters.xtol = 1e-13;
  lm.parameters.gtol = 0;
  lm.parameters.maxfev = 200 * (static_cast<Eigen::Index>(free.size()) + 1);
  lm.minimize(x);
  functor.Scatter(x);
  *params = functor.full;
  return static_cast<int>(lm.iter);
}

}  // namespace hdtrack::calib::detail
