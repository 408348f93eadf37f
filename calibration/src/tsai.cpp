#include "hdtrack/calibration/tsai.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "hdtrack/core/util/stats.h"
#include "hdtrack/core/util/error.h"
#include "tsai_linear.h"
#include "tsai_refine.h"

namespace hdtrack::calib {
namespace {

using detail::kCx;
using detail::kCy;
using detail::kF;
using detail::kKappa1;
using detail::kNumIntrinsics;
using detail::kPoseParameters;
using detail::kSx;
using detail::TsaiProblem;


// Xd = dpx (Xf - Cx) / sx, Yd = dpy (Yf - Cy), optionally undistorted: Xu = Xd (1 + kappa1 r^2).
std::vector<Eigen::Vector2d> SensorCoordinates(const std::vector<PointPair>& points, const TsaiIntrinsics& in,
                                               bool undistort) {
  std::vector<Eigen::Vector2d> s(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d d(in.dpx * (points[i].image.x() - in.cx) / in.sx, in.dpy * (points[i].image.y() - in.cy));
    if (undistort) d *= 1 + in.kappa1 * d.squaredNorm();
    s[i] = d;
  }
  return s;
}

void CheckSensor(const TsaiIntrinsics& s) {
  if (!(s.dpx > 0 && s.dpy > 0 && s.sx > 0 && std::isfinite(s.cx) && std::isfinite(s.cy)))
    throw Error("Tsai calibration: the sensor needs positive dpx, dpy and sx and a finite image centre");
}

void CheckEnoughEquations(std::size_t points, std::size_t parameters, const std::string& what) {
  if (2 * points < parameters)
    throw Error(what + ": " + std::to_string(points) + " points give " + std::to_string(2 * points) +
                " equations, fewer than the " + std::to_string(parameters) + " parameters to estimate");
}

std::vector<int> PoseIndices(int num_views) {
  std::vector<int> idx;
  for (int v = 0; v < num_views; ++v)
    for (int k = 0; k < kPoseParameters; ++k) idx.push_back(TsaiProblem::PoseIndex(v, k));
  return idx;
}

// Stage 2 for one view: (f, Tz, kappa1) with R, Tx, Ty from the RAC (Willson's objective,
// as in Tsai's method).
void ThreeParameterStage(const View& view, TsaiIntrinsics* in, Pose* pose) {
  const TsaiProblem problem({view}, in->dpx, in->dpy, TsaiObjective::kUndistortedSensor);
  std::vector<Pose> poses = {*pose};
  Eigen::VectorXd p = problem.Pack(*in, poses);
  problem.Minimise({kF, kKappa1, TsaiProblem::PoseIndex(0, 5)}, &p);
  problem.Unpack(p, in, &poses);
  *pose = poses[0];
}

}  // namespace

Camera TsaiResult::CameraForView(std::size_t view, int width, int height) const {
  return Camera::FromTsai(width, height, intrinsics, poses.at(view).rotation, poses.at(view).translation);
}

TsaiResult CalibrateTsai(const std::vector<View>& views, const TsaiIntrinsics& start, const TsaiOptions& options) {
  if (views.empty()) throw Error("Tsai calibration: no views");
  CheckSensor(start);
  TsaiResult result;
  const int num_views = static_cast<int>(views.size());
  std::size_t total_points = 0;
  for (const View& v : views) {
    total_points += v.points.size();
    if (!IsCoplanarZ0(v.points)) result.coplanar = false;
  }
  result.sx_refined = options.sx == SxMode::kFree || (options.sx == SxMode::kAuto && (!result.coplanar || num_views > 1));
  result.centre_refined = options.full_optimisation;
  const std::size_t final_parameters = (options.full_optimisation ? 4 + (result.sx_refined ? 1 : 0) : 2) +
                                       static_cast<std::size_t>(num_views) * kPoseParameters;
  CheckEnoughEquations(total_points, final_parameters, "Tsai calibration");

  // Stages 1 and 2, view by view.
  std::vector<TsaiIntrinsics> per_view(num_views, start);
  std::vector<Pose> poses(num_views);
  TsaiStage linear{"linear (radial alignment, then f and Tz with kappa1 = 0)", {}, {}};
  TsaiStage three{"f, Tz and kappa1 (R, Tx, Ty from the radial alignment)", {}, {}};
  for (int v = 0; v < num_views; ++v) {
    const View& view = views[v];
    const std::string name = view.name.empty() ? "view " + std::to_string(v + 1) : view.name;
    CheckEnoughEquations(view.points.size(), 3, name);
    const detail::LinearEstimate e = detail::RadialAlignmentStage(
        view.points, SensorCoordinates(view.points, start, false), IsCoplanarZ0(view.points), name);
    TsaiIntrinsics& in = per_view[v];
    in.f_mm = e.f;
    in.kappa1 = 0;
    in.sx = start.sx * e.sx_scale;
    poses[v] = e.pose;
    linear.intrinsics.push_back(in);
    linear.poses.push_back(poses[v]);
    ThreeParameterStage(view, &in, &poses[v]);
    three.intrinsics.push_back(in);
    three.poses.push_back(poses[v]);
  }
  result.stages.push_back(linear);
  result.stages.push_back(three);

  // Shared intrinsics: the median over views; each view's Tz rescaled to keep its Tz / f.
  std::vector<double> fs, kappas, sxs;
  for (const TsaiIntrinsics& in : per_view) {
    fs.push_back(in.f_mm);
    kappas.push_back(in.kappa1);
    sxs.push_back(in.sx);
  }
  TsaiIntrinsics shared = start;
  shared.f_mm = MidpointMedian(fs);  // the views' shared intrinsics (core/util/stats.h)
  shared.kappa1 = MidpointMedian(kappas);
  shared.sx = result.sx_refined ? MidpointMedian(sxs) : start.sx;
  for (int v = 0; v < num_views; ++v) poses[v].translation.z() *= shared.f_mm / per_view[v].f_mm;

  // Stage 3: all parameters but the centre, then all of them, jointly over the views.
  const TsaiProblem problem(views, start.dpx, start.dpy, options.objective);
  Eigen::VectorXd p = problem.Pack(shared, poses);
  if (options.full_optimisation) {
    std::vector<int> free = {kF, kKappa1};
    if (result.sx_refined) free.push_back(kSx);
    const std::vector<int> pose_idx = PoseIndices(num_views);
    free.insert(free.end(), pose_idx.begin(), pose_idx.end());
    problem.Minimise(free, &p);
    problem.Unpack(p, &shared, &poses);
    result.stages.push_back({"every parameter but the image centre", {shared}, poses});
    free.push_back(kCx);
    free.push_back(kCy);
    result.iterations = problem.Minimise(free, &p);
    problem.Unpack(p, &shared, &poses);
    result.stages.push_back({"every parameter", {shared}, poses});
  } else if (num_views > 1) {
    // Basic method on several views: shared f and kappa1, per-view poses.
    std::vector<int> free = {kF, kKappa1};
    const std::vector<int> pose_idx = PoseIndices(num_views);
    free.insert(free.end(), pose_idx.begin(), pose_idx.end());
    result.iterations = problem.Minimise(free, &p);
    problem.Unpack(p, &shared, &poses);
  }
  if (!(shared.f_mm > 0) || !std::isfinite(shared.kappa1))
    throw Error("Tsai calibration did not converge (f = " + std::to_string(shared.f_mm) + ")");
  result.intrinsics = shared;
  result.poses = poses;
  return result;
}

Pose EstimateTsaiPose(const View& view, const TsaiIntrinsics& in, TsaiObjective objective) {
  CheckSensor(in);
  const std::string name = view.name.empty() ? "view" : view.name;
  CheckEnoughEquations(view.points.size(), kPoseParameters, name);
  const bool coplanar = IsCoplanarZ0(view.points);
  const std::vector<Eigen::Vector2d> undistorted = SensorCoordinates(view.points, in, true);
  detail::LinearEstimate e = detail::RadialAlignmentStage(view.points, undistorted, coplanar, name);
  // Tz with f known, least squares over f xc - Xu zc = 0 and f yc - Yu zc = 0.
  const Eigen::Matrix3d& r = e.pose.rotation;
  double num = 0, den = 0;
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    const Eigen::Vector3d c = r * view.points[i].world + Eigen::Vector3d(e.pose.translation.x(), e.pose.translation.y(), 0);
    const Eigen::Vector2d& u = undistorted[i];
    num += (in.f_mm * c.x() - u.x() * c.z()) * u.x() + (in.f_mm * c.y() - u.y() * c.z()) * u.y();
    den += u.squaredNorm();
  }
  if (den > 0) e.pose.translation.z() = num / den;
  std::vector<Pose> poses = {e.pose};
  const TsaiProblem problem({view}, in.dpx, in.dpy, objective);
  Eigen::VectorXd p = problem.Pack(in, poses);
  problem.Minimise(PoseIndices(1), &p);
  TsaiIntrinsics unused = in;
  problem.Unpack(p, &unused, &poses);
  return poses[0];
}

TsaiIntrinsics SensorFromImageSize(int width, int height) {
  TsaiIntrinsics s;
  s.ncx = s.nfx = width;
  s.dx = s.dy = s.dpx = s.dpy = 1;
  s.cx = width / 2.0;
  s.cy = height / 2.0;
  s.sx = 1;
  return s;
}

TsaiIntrinsics ParseSensor(const std::string& text, int width, int height) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string field;
  while (std::getline(in, field, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(field, &used));
      if (field.find_first_not_of(" \t", used) != std::string::npos) throw std::invalid_argument(field);
    } catch (const std::exception&) {
      throw Error("ParseSensor(text) '" + text + "': '" + field + "' is not a number (expected Ncx,Nfx,dx,dy,dpx,dpy)");
    }
  }
  if (v.size() != 6) throw Error("ParseSensor(text) '" + text + "': expected 6 values Ncx,Nfx,dx,dy,dpx,dpy");
  for (double x : v)
    if (!(x > 0)) throw Error("ParseSensor(text) '" + text + "': every value must be positive");
  TsaiIntrinsics s;
  s.ncx = v[0];
  s.nfx = v[1];
  s.dx = v[2];
  s.dy = v[3];
  s.dpx = v[4];
  s.dpy = v[5];
  s.cx = width / 2.0;
  s.cy = height / 2.0;
  s.sx = 1;
  return s;
}

Eigen::Matrix3d RotationFromWillsonAngles(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d WillsonAnglesFromRotation(const Eigen::Matrix3d& r) {
  // R. P. Paul, Robot Manipulators, p. 70, as in Willson's solve_RPY_transform.
  const double rz = std::atan2(r(1, 0), r(0, 0));
  const double sg = std::sin(rz), cg = std::cos(rz);
  const double ry = std::atan2(-r(2, 0), r(0, 0) * cg + r(1, 0) * sg);
  const double rx = std::atan2(r(0, 2) * sg - r(1, 2) * cg, r(1, 1) * cg - r(0, 1) * sg);
  return {rx, ry, rz};
}

}  // namespace hdtrack::calib
