#pragma once
// Tsai's camera calibration (R. Y. Tsai, CVPR 1986 and IEEE J. Robotics and
// Automation RA-3(4) 1987), with Willson's v3.0b3 implementation as the reference
// for conventions and results:
//   Xd = dpx (Xf - Cx) / sx,  Yd = dpy (Yf - Cy)               (distorted sensor mm)
//   Xu = Xd (1 + kappa1 r^2), r^2 = Xd^2 + Yd^2                  (undistorted sensor mm)
//   Xu = f xc / zc, Yu = f yc / zc,  x_cam = R x_world + T        (pinhole)
// Stages, per view:
//   1. radial alignment constraint (RAC), linear: Xd / Yd = xc / yc does not depend
//      on f, Tz or kappa1, so least squares gives R, Tx, Ty (and sx for a 3D target);
//   2. f and Tz, linear with kappa1 = 0, then (f, Tz, kappa1) by Levenberg-Marquardt;
// then, jointly over all views (shared intrinsics, one pose per view):
//   3. every parameter but the image centre, then every parameter including Cx, Cy
//      (and sx when the data can determine it), Levenberg-Marquardt.
// Rotations are optimised as rotation vectors; Willson's Rx, Ry, Rz (R = Rz Ry Rx)
// are derived for comparison.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/core/body/camera.h"

namespace hdtrack::calib {

struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // x_cam = rotation x_world + translation
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   // mm
};

// What the non-linear stages minimise.
enum class TsaiObjective {
  kImagePixels,        // distorted image-plane reprojection error, pixels (what RMS reports)
  kUndistortedSensor,  // Willson's: undistorted sensor-plane error, mm (measured points undistorted)
};

enum class SxMode {
  kAuto,   // refined for a 3D target or several views; fixed for a single planar view
  kFixed,  // kept at the starting value
  kFree,   // always refined (needs data that determines it)
};

struct TsaiOptions {
  TsaiObjective objective = TsaiObjective::kImagePixels;
  SxMode sx = SxMode::kAuto;
  bool full_optimisation = true;  // false: stop after stage 2 (Tsai's basic method)
};

// Parameters after one stage, for reporting how the estimate evolves. Stages 1 and 2
// run view by view (one intrinsics per view); stage 3 shares one intrinsics.
struct TsaiStage {
  std::string name;
  std::vector<TsaiIntrinsics> intrinsics;
  std::vector<Pose> poses;
};

struct TsaiResult {
  TsaiIntrinsics intrinsics;
  std::vector<Pose> poses;  // one per view, in input order
  bool coplanar = true;     // every view is a planar (z = 0) target
  bool sx_refined = false;
  bool centre_refined = false;
  std::vector<TsaiStage> stages;
  int iterations = 0;  // Levenberg-Marquardt iterations of the final stage

  // The calibrated camera in view `view`'s pose.
  Camera CameraForView(std::size_t view, int width, int height) const;
};

// Calibrates from one or more views. `start` gives the sensor (ncx, nfx, dx, dy, dpx,
// dpy) and the starting image centre and sx; f and kappa1 in it are ignored.
// Throws hdtrack::Error when the data cannot determine the parameters (too few points,
// a coplanar target not in z = 0 mixed up as 3D, handedness problems).
TsaiResult CalibrateTsai(const std::vector<View>& views, const TsaiIntrinsics& start,
                         const TsaiOptions& options = {});

// Willson's v3.0b3 procedure for one view, step for step: his stage sequence (coplanar:
// f-Tz-kappa1, two five-parameter stages, all but the centre, all; 3D: f-Tz-kappa1, all
// but the centre, all), Euler angles, one error per point, MINPACK lmdif with his
// tolerances (ftol 1e-5, xtol 1e-7, forward differences). It reproduces his published
// numbers, including where his optimiser stops short of the least-squares minimum that
// CalibrateTsai reaches (1 % in f on his coplanar sample, within the noise).
TsaiResult CalibrateTsaiWillson(const View& view, const TsaiIntrinsics& start);

// The pose of one view with the intrinsics held fixed (Willson's extrinsic-only
// calibration; the held-out view of leave-one-out): RAC on undistorted points, Tz with
// f known, then Levenberg-Marquardt on the six pose parameters.
Pose EstimateTsaiPose(const View& view, const TsaiIntrinsics& intrinsics,
                      TsaiObjective objective = TsaiObjective::kImagePixels);

// Sensor for a camera with no data sheet: ncx = nfx = width, one sensor element of
// unit size (dx = dy = dpx = dpy = 1, so f is in pixels and kappa1 in 1/pixel^2),
// image centre at the middle of the image, sx = 1.
TsaiIntrinsics SensorFromImageSize(int width, int height);
// Parses "Ncx,Nfx,dx,dy,dpx,dpy" (Willson's camera-file values); the image centre
// start is the middle of a width x height image, sx = 1.
TsaiIntrinsics ParseSensor(const std::string& text, int width, int height);

// Willson's roll-pitch-yaw convention: R = Rz(rz) Ry(ry) Rx(rx), radians.
Eigen::Matrix3d RotationFromWillsonAngles(const Eigen::Vector3d& rx_ry_rz);
Eigen::Vector3d WillsonAnglesFromRotation(const Eigen::Matrix3d& rotation);

}  // namespace hdtrack::calib
