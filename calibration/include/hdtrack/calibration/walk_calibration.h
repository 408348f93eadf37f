#pragma once
// A camera from a walking person alone (`hdtrack calibrate --from-video`): no checkerboard.
//
// Input: the image points of the top of the head and the bottom of the feet in many frames
// of one person of constant height walking on a flat floor. After Lv, Zhao & Nevatia (2006)
// and Krahnstoever & Mendonca (2005): the head-foot lines meet in the vertical vanishing
// point, the lines through the heads and through the feet of two frames meet on the horizon,
// and the horizon and the vertical vanishing point give the focal length (the horizon is the
// vanishing point's polar), the pitch and the roll; the person's height in the image against
// the horizon's height gives the camera's height in units of the person's.
//
// Here all of that is one least-squares fit of the camera to the points (so that every frame
// counts by its pixel error and no vanishing point at infinity needs special care): a pinhole
// camera with the principal point at the image centre, square pixels and no distortion, at
// height h above the floor, pitched down by theta and rolled by rho; per frame the person
// stands at a floor point P (the frame's latent, solved by Gauss-Newton for each camera tried:
// variable projection) with the foot at P and the head straight above it at the walking height
// H = stature * walking_height_per_stature, residuals the four pixel coordinates' errors (so
// that no point's noise is amplified by back-projecting it along a grazing ray).
// Levenberg-Marquardt over the camera from several starting pitches;
// frames whose residual exceeds `outlier_factor` times the median are dropped and the fit
// repeated (a robust fit: a mis-segmented frame does not move it).
//
// The focal length is estimated only when the walk shows enough perspective: when its
// standard error (from the fit's covariance) is below `max_focal_relative_error` of it and
// the field of view it implies is plausible. A walk seen side-on at a constant distance by a
// level camera fixes the camera's height and attitude but hardly the focal length; then the
// focal length comes from the horizontal field of view given (or an assumed phone camera's)
// and the rest is fitted with it.
//
// World frame of the result (SPEC section 4's conventions): z up, floor z = 0, the camera
// looking along +y (no yaw), straight above x = 0, with the walk's median floor point at y = 0.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hdtrack/core/body/camera.h"

namespace hdtrack::calib {

struct WalkObservation {
  long frame = 0;
  Eigen::Vector2d head_px = Eigen::Vector2d::Zero();  // top of the head
  Eigen::Vector2d foot_px = Eigen::Vector2d::Zero();  // bottom of the feet (on the floor)
};

// A phone's main camera: 26 mm equivalent focal length, 2 atan(18 / 26) horizontally.
inline constexpr double kAssumedPhoneHfovDeg = 69.4;

struct WalkCalibrationOptions {
  double stature_mm = 1700;                    // the person's standing height
  // Head top to soles while walking, over the stature: the knees and the stride lower the head
  // a little from the standing height.
  double walking_height_per_stature = 0.985;
  std::optional<double> hfov_deg;              // given: the focal length is fixed from it
  double fallback_hfov_deg = kAssumedPhoneHfovDeg;  // when the focal length cannot be estimated
  double max_focal_relative_error = 0.02;      // standard error over the focal length
  double min_hfov_deg = 15, max_hfov_deg = 120;  // plausible fields of view for an estimate
  int min_observations = 15;
  double outlier_factor = 3;
};

struct WalkCalibration {
  Camera camera;
  // pitch: the optical axis below the horizontal; roll: about the optical axis, positive when the camera's
  // right side dips (the scene turns anticlockwise in the image).
  double height_mm = 0, pitch_deg = 0, roll_deg = 0;
  double focal_px = 0, hfov_deg = 0;
  bool focal_estimated = false;
  std::string focal_note;  // why the focal length was or was not estimated
  // Standard errors from the fit's covariance (the focal length's even when it was then fixed).
  double focal_relative_error = 0, height_error_mm = 0, pitch_error_deg = 0, roll_error_deg = 0;
  int observations = 0, used = 0;  // frames given, frames kept by the robust fit
  double rms_px = 0;               // head and foot residual RMS over the frames kept
  // How well the floor-plane model fits: the person's height above the floor under the feet,
  // per frame kept (head back-projected above the foot point), against the walking height.
  double height_above_floor_rms_mm = 0, height_above_floor_sd_percent = 0;
  double walking_height_mm = 0;
  std::vector<long> rejected_frames;
};

// Throws hdtrack::Error when fewer than min_observations frames are given or kept, or when no
// fit puts the floor below the horizon.
WalkCalibration CalibrateFromWalk(const std::vector<WalkObservation>& observations, int width, int height,
                                  const WalkCalibrationOptions& options = {});

// A pinhole camera (principal point at the image centre) at `height_mm` above the floor at
// (x_mm, y_mm), looking along +y turned by yaw_deg about z (positive: towards -x), pitched
// down by pitch_deg and rolled by roll_deg.
Camera AttitudeCamera(int width, int height, double focal_px, double height_mm, double pitch_deg, double roll_deg,
                      double x_mm = 0, double y_mm = 0, double yaw_deg = 0);

struct CameraAttitude {
  double height_mm = 0, pitch_deg = 0, roll_deg = 0, yaw_deg = 0;
};
// AttitudeCamera's parameters read back from any camera (z up, floor z = 0).
CameraAttitude AttitudeOf(const Camera& camera);

// Focal length in pixels for a horizontal field of view over `width` pixels, and back.
double FocalFromHfov(double hfov_deg, int width);
double HfovFromFocal(double focal_px, int width);

}  // namespace hdtrack::calib
