#include "hdtrack/calibration/walk_calibration.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "hdtrack/core/util/stats.h"
#include "hdtrack/core/util/error.h"
#include "lm_functor.h"

namespace hdtrack::calib {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
// A residual for a frame whose ray misses the floor (above the horizon): large, so the fit
// moves away, but finite, so the solver keeps its bearings.
constexpr double kMissPx = 500;

// Rotation world -> camera for a camera looking along +y, pitched down and rolled.
Eigen::Matrix3d AttitudeRotation(double pitch, double roll) {
  const double cp = std::cos(pitch), sp = std::sin(pitch), cr = std::cos(roll), sr = std::sin(roll);
  const Eigen::RowVector3d x(1, 0, 0), y(0, -sp, -cp), z(0, cp, -sp);
  Eigen::Matrix3d r;
  r.row(0) = cr * x + sr * y;
  r.row(1) = -sr * x + cr * y;
  r.row(2) = z;
  return r;
}

// core/util/stats.h's median, 0 for no values (the fit's fallbacks expect a number).
double Median(std::vector<double> v) { return v.empty() ? 0 : hdtrack::Median(std::move(v)); }

// The camera model of the fit: centre (0, 0, h), principal point c, focal f.
struct FitCamera {
  double f, h;
  Eigen::Matrix3d r;
  Eigen::Vector2d c;

  Eigen::Vector3d Ray(const Eigen::Vector2d& px) const {  // world direction
    return r.transpose() * Eigen::Vector3d((px.x() - c.x()) / f, (px.y() - c.y()) / f, 1);
  }
  // The pixel's ray meets the plane z = plane at a point in front of the camera.
  bool OnPlane(const Eigen::Vector2d& px, double plane, Eigen::Vector3d& point) const {
    const Eigen::Vector3d d = Ray(px);
    if (std::abs(d.z()) < 1e-12) return false;
    const double t = (plane - h) / d.z();
    if (t <= 0) return false;
    point = Eigen::Vector3d(0, 0, h) + t * d;
    return true;
  }
};

// Parameters: pitch, roll, log(h), and log(f) when it is free.
struct WalkProblem : detail::LmFunctor {
  const std::vector<WalkObservation>& obs;
  Eigen::Vector2d centre;
  double walking_height, fixed_focal;
  bool free_focal;

  WalkProblem(const std::vector<WalkObservation>& o, Eigen::Vector2d c, double walking, double focal, bool free)
      : LmFunctor(free ? 4 : 3, static_cast<int>(4 * o.size())), obs(o), centre(c), walking_height(walking),
        fixed_focal(focal), free_focal(free) {}

  FitCamera CameraAt(const Eigen::VectorXd& p) const {
    return {free_focal ? std::exp(p[3]) : fixed_focal, std::exp(p[2]), AttitudeRotation(p[0], p[1]), centre};
  }

  // The frame's residuals at its best floor point P (the person's position, a latent of the
  // frame): foot observed - project(P, 0) and head observed - project(P, walking height),
  // P found by Gauss-Newton from the foot back-projected onto the floor (variable projection:
  // the camera is fitted to the reduced cost, so that neither point's noise is amplified by
  // back-projecting it along a grazing ray).
  static void FrameResiduals(const FitCamera& cam, const WalkObservation& o, double walking, double* r) {
    Eigen::Vector3d start;
    if (!cam.OnPlane(o.foot_px, 0, start)) {
      if (!cam.OnPlane(o.head_px, walking, start)) {
        r[0] = r[1] = r[2] = r[3] = kMissPx;
        return;
      }
    }
    Eigen::Vector2d floor = start.head<2>();
    Eigen::Matrix<double, 4, 1> res;
    Eigen::Matrix<double, 4, 2> jac;
    bool valid = false;
    for (int iteration = 0; iteration < 8; ++iteration) {
      valid = PointResiduals(cam, o, walking, floor, res, jac);
      if (!valid) break;
      const Eigen::Vector2d step = (jac.transpose() * jac).ldlt().solve(-jac.transpose() * res);
      if (!step.allFinite()) break;
      floor += step;
      if (step.norm() < 1e-6) break;
    }
    valid = valid && PointResiduals(cam, o, walking, floor, res, jac);
    for (int k = 0; k < 4; ++k) r[k] = valid ? res[k] : kMissPx;
  }

  // Residuals and their derivatives with respect to the floor point; false when either point
  // is behind the camera.
  static bool PointResiduals(const FitCamera& cam, const WalkObservation& o, double walking,
                             const Eigen::Vector2d& floor, Eigen::Matrix<double, 4, 1>& res,
                             Eigen::Matrix<double, 4, 2>& jac) {
    const Eigen::Vector2d* observed[2] = {&o.foot_px, &o.head_px};
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d q = cam.r * (Eigen::Vector3d(floor.x(), floor.y(), k ? walking : 0) -
                                         Eigen::Vector3d(0, 0, cam.h));
      if (q.z() <= 1e-6) return false;
      res[2 * k] = cam.c.x() + cam.f * q.x() / q.z() - observed[k]->x();
      res[2 * k + 1] = cam.c.y() + cam.f * q.y() / q.z() - observed[k]->y();
      for (int axis = 0; axis < 2; ++axis) {
        const Eigen::Vector3d dq = cam.r.col(axis);
        jac(2 * k, axis) = cam.f * (dq.x() * q.z() - q.x() * dq.z()) / (q.z() * q.z());
        jac(2 * k + 1, axis) = cam.f * (dq.y() * q.z() - q.y() * dq.z()) / (q.z() * q.z());
      }
    }
    return true;
  }

  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    const FitCamera cam = CameraAt(p);
    for (std::size_t i = 0; i < obs.size(); ++i) FrameResiduals(cam, obs[i], walking_height, r.data() + 4 * i);
    return 0;
  }
};

struct Fit {
  Eigen::VectorXd p;
  double cost = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd covariance;
};

Fit Solve(const WalkProblem& problem, Eigen::VectorXd start) {
  Eigen::NumericalDiff<WalkProblem, Eigen::Central> diff(problem);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<WalkProblem, Eigen::Central>> lm(diff);
  lm.parameters.ftol = 1e-12;
  lm.parameters.xtol = 1e-12;
  lm.parameters.maxfev = 2000;
  lm.minimize(start);
  Fit fit;
  fit.p = start;
  Eigen::VectorXd r(problem.values());
  problem(start, r);
  fit.cost = r.squaredNorm();
  Eigen::MatrixXd j(problem.values(), problem.inputs());
  diff.df(start, j);
  // Each frame's floor point took two of its four residuals' degrees of freedom.
  const double dof = std::max(1, problem.values() / 2 - problem.inputs());
  const Eigen::MatrixXd normal = j.transpose() * j;
  fit.covariance = normal.completeOrthogonalDecomposition().pseudoInverse() * (fit.cost / dof);
  return fit;
}

// Height start for a pitch and focal: the horizon's row against the person's rows.
double StartHeight(const std::vector<WalkObservation>& obs, const Eigen::Vector2d& centre, double focal, double pitch,
                   double walking) {
  const double horizon_y = centre.y() - focal * std::tan(pitch);
  std::vector<double> ratios;
  for (const WalkObservation& o : obs) {
    const double span = o.foot_px.y() - o.head_px.y();
    if (span > 1) ratios.push_back((o.foot_px.y() - horizon_y) / span);
  }
  return std::max(100.0, walking * Median(ratios));
}

// Best of several starting pitches.
Fit FitFrom(const std::vector<WalkObservation>& obs, const Eigen::Vector2d& centre, double walking, double focal,
            bool free_focal) {
  const WalkProblem problem(obs, centre, walking, focal, free_focal);
  Fit best;
  for (double pitch_deg : {-5.0, 5.0, 15.0, 30.0, 45.0}) {
    Eigen::VectorXd start(problem.inputs());
    start[0] = pitch_deg * kDeg;
    start[1] = 0;
    start[2] = std::log(StartHeight(obs, centre, focal, start[0], walking));
    if (free_focal) start[3] = std::log(focal);
    Fit fit = Solve(problem, start);
    if (fit.cost < best.cost) best = std::move(fit);
  }
  return best;
}

// Per-frame residual norms (head and foot) of a fit.
std::vector<double> FrameErrors(const WalkProblem& problem, const Eigen::VectorXd& p) {
  const FitCamera cam = problem.CameraAt(p);
  std::vector<double> e;
  for (const WalkObservation& o : problem.obs) {
    double r[4];
    WalkProblem::FrameResiduals(cam, o, problem.walking_height, r);
    e.push_back(std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]));
  }
  return e;
}

// Robust fit: drop frames far worse than the median, refit, until none is dropped.
Fit RobustFit(std::vector<WalkObservation>& obs, const Eigen::Vector2d& centre, double walking, double focal,
              bool free_focal, double outlier_factor, std::vector<long>& rejected) {
  Fit fit = FitFrom(obs, centre, walking, focal, free_focal);
  for (int round = 0; round < 5; ++round) {
    const WalkProblem problem(obs, centre, walking, focal, free_focal);
    const std::vector<double> errors = FrameErrors(problem, fit.p);
    const double limit = std::max(1.0, outlier_factor * Median(errors));
    std::vector<WalkObservation> kept;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (errors[i] <= limit) kept.push_back(obs[i]);
      else rejected.push_back(obs[i].frame);
    }
    if (kept.size() == obs.size()) break;
    obs = std::move(kept);
    const WalkProblem refit(obs, centre, walking, focal, free_focal);
    Eigen::VectorXd start = fit.p;
    fit = Solve(refit, start);
  }
  return fit;
}

}  // namespace

double FocalFromHfov(double hfov_deg, int width) { return 0.5 * width / std::tan(0.5 * hfov_deg * kDeg); }
double HfovFromFocal(double focal_px, int width) { return 2 * std::atan(0.5 * width / focal_px) / kDeg; }

Camera AttitudeCamera(int width, int height, double focal_px, double height_mm, double pitch_deg, double roll_deg,
                      double x_mm, double y_mm, double yaw_deg) {
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d r = AttitudeRotation(pitch_deg * kDeg, roll_deg * kDeg) * yaw.transpose();
  const Eigen::Vector3d centre(x_mm, y_mm, height_mm);
  return Camera::Pinhole(width, height, focal_px, focal_px, (width - 1) / 2.0, (height - 1) / 2.0, r, -r * centre);
}

CameraAttitude AttitudeOf(const Camera& camera) {
  CameraAttitude a;
  const Eigen::Vector3d axis = camera.rotation.row(2).transpose();  // optical axis in the world
  a.yaw_deg = std::atan2(-axis.x(), axis.y()) / kDeg;
  const Eigen::Matrix3d r =
      camera.rotation * Eigen::AngleAxisd(a.yaw_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  a.pitch_deg = std::asin(std::clamp(-r(2, 2), -1.0, 1.0)) / kDeg;
  a.roll_deg = std::atan2(-r(0, 2), -r(1, 2)) / kDeg;
  a.height_mm = camera.Centre().z();
  return a;
}

WalkCalibration CalibrateFromWalk(const std::vector<WalkObservation>& observations, int width, int height,
                                  const WalkCalibrationOptions& options) {
  if (static_cast<int>(observations.size()) < options.min_observations)
    throw Error("walk calibration: " + std::to_string(observations.size()) +
                " usable frames (the whole person in view, standing on the floor); at least " +
                std::to_string(options.min_observations) + " needed");
  if (!(options.stature_mm > 0)) throw Error("walk calibration: the stature must be positive");
  WalkCalibration result;
  result.observations = static_cast<int>(observations.size());
  result.walking_height_mm = options.stature_mm * options.walking_height_per_stature;
  const double walking = result.walking_height_mm;
  const Eigen::Vector2d centre((width - 1) / 2.0, (height - 1) / 2.0);

  std::vector<WalkObservation> kept = observations;
  const double assumed_focal = FocalFromHfov(options.hfov_deg.value_or(options.fallback_hfov_deg), width);
  Fit fit;
  bool free_focal = !options.hfov_deg.has_value();
  if (free_focal) {
    std::vector<long> rejected;
    std::vector<WalkObservation> trial = kept;
    Fit free = RobustFit(trial, centre, walking, assumed_focal, true, options.outlier_factor, rejected);
    const double focal = std::exp(free.p[3]);
    result.focal_relative_error = std::sqrt(std::max(0.0, free.covariance(3, 3)));
    const double hfov = HfovFromFocal(focal, width);
    char note[256];
    if (result.focal_relative_error > options.max_focal_relative_error) {
      std::snprintf(note, sizeof note,
                    "too little perspective in the walk for the focal length (its standard error would be %.1f %%, "
                    "above %.1f %%)",
                    100 * result.focal_relative_error, 100 * options.max_focal_relative_error);
      free_focal = false;
    } else if (hfov < options.min_hfov_deg || hfov > options.max_hfov_deg) {
      std::snprintf(note, sizeof note, "the fitted field of view, %.1f degrees, is implausible", hfov);
      free_focal = false;
    } else {
      std::snprintf(note, sizeof note, "estimated from the walk's perspective (standard error %.1f %%)",
                    100 * result.focal_relative_error);
      fit = std::move(free);
      kept = std::move(trial);
      result.rejected_frames = std::move(rejected);
    }
    result.focal_note = note;
  } else {
    result.focal_note = "fixed by WalkCalibrationOptions::hfov_deg";
  }
  result.focal_estimated = free_focal;
  if (!free_focal) {
    if (!options.hfov_deg) {
      char note[160];
      std::snprintf(note, sizeof note, "; assumed a phone camera's %.1f degree horizontal field of view (give WalkCalibrationOptions::hfov_deg)",
                    options.fallback_hfov_deg);
      result.focal_note += note;
    }
    fit = RobustFit(kept, centre, walking, assumed_focal, false, options.outlier_factor, result.rejected_frames);
  }
  if (static_cast<int>(kept.size()) < options.min_observations)
    throw Error("walk calibration: only " + std::to_string(kept.size()) + " of " +
                std::to_string(observations.size()) + " frames agree with one camera; at least " +
                std::to_string(options.min_observations) + " needed");

  const WalkProblem problem(kept, centre, walking, assumed_focal, free_focal);
  const FitCamera cam = problem.CameraAt(fit.p);
  result.used = static_cast<int>(kept.size());
  result.pitch_deg = fit.p[0] / kDeg;
  result.roll_deg = fit.p[1] / kDeg;
  result.height_mm = cam.h;
  result.focal_px = cam.f;
  result.hfov_deg = HfovFromFocal(cam.f, width);
  result.pitch_error_deg = std::sqrt(std::max(0.0, fit.covariance(0, 0))) / kDeg;
  result.roll_error_deg = std::sqrt(std::max(0.0, fit.covariance(1, 1))) / kDeg;
  result.height_error_mm = cam.h * std::sqrt(std::max(0.0, fit.covariance(2, 2)));
  result.rms_px = std::sqrt(fit.cost / (4.0 * kept.size()));
  if (!(result.rms_px < kMissPx / 4))
    throw Error("walk calibration: no camera puts the feet on a floor below the horizon in most frames");

  // The person's height above the floor, frame by frame, and the walk's median floor point.
  std::vector<double> floor_y;
  double sum2 = 0, sum = 0;
  int n = 0;
  for (const WalkObservation& o : kept) {
    Eigen::Vector3d foot;
    if (!cam.OnPlane(o.foot_px, 0, foot)) continue;
    floor_y.push_back(foot.y());
    // The head ray's height where it passes above the foot point (closest approach, horizontally).
    const Eigen::Vector3d d = cam.Ray(o.head_px);
    const Eigen::Vector2d dh = d.head<2>();
    if (dh.squaredNorm() < 1e-12) continue;
    const double t = foot.head<2>().dot(dh) / dh.squaredNorm();
    const double above = cam.h + t * d.z();
    sum += above - walking;
    sum2 += (above - walking) * (above - walking);
    ++n;
  }
  if (n > 0) {
    result.height_above_floor_rms_mm = std::sqrt(sum2 / n);
    const double mean = sum / n;
    result.height_above_floor_sd_percent = 100 * std::sqrt(std::max(0.0, sum2 / n - mean * mean)) / walking;
  }
  result.camera = AttitudeCamera(width, height, cam.f, cam.h, result.pitch_deg, result.roll_deg, 0, -Median(floor_y));
  result.camera.reprojection_rms_px = result.rms_px;
  return result;
}

}  // namespace hdtrack::calib
