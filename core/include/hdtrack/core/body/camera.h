#pragma once
// The calibrated camera shared by every module: world (mm, z up, ground z = 0)
// to image (pixels) and back. Two lens models:
//  - OpenCV (Zhang): pinhole K with distortion (k1, k2, p1, p2, k3) applied to
//    normalised undistorted coordinates.
//  - Tsai (1987, Willson's conventions): f, kappa1, Cx, Cy, sx and sensor element
//    sizes. kappa1 maps distorted sensor coordinates to undistorted ones,
//    Xu = Xd (1 + kappa1 rd^2), so projecting a world point solves a cubic for rd.
#include <Eigen/Core>
#include <optional>
#include <string>

namespace hdtrack {

// Tsai's intrinsics in Willson's naming (millimetres on the sensor, pixels in the frame).
struct TsaiIntrinsics {
  double f_mm = 0;       // effective focal length
  double kappa1 = 0;     // 1/mm^2, distorted -> undistorted
  double cx = 0, cy = 0; // image centre, pixels
  double sx = 1;         // horizontal scale uncertainty
  double ncx = 0, nfx = 0;       // sensor elements and frame pixels per line
  double dx = 0, dy = 0;         // sensor element size, mm
  double dpx = 0, dpy = 0;       // effective pixel size, mm (dpx = dx * ncx / nfx)
};

// Tsai's radial model solved for the distorted sensor radius: rd (1 + kappa1 rd^2) = ru (mm),
// the root nearest ru (Newton); NaN beyond the radius where the model folds over (kappa1 < 0).
double TsaiDistortedRadius(double kappa1, double undistorted_radius_mm);

class Camera {
 public:
  int width = 0, height = 0;
  // Ideal pinhole intrinsics in pixels (for Tsai: fx = f sx / dpx, fy = f / dpy).
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // OpenCV distortion (k1, k2, p1, p2, k3); for a Tsai camera a least-squares
  // OpenCV approximation of its radial model, kept so OpenCV tools can use the file.
  Eigen::Matrix<double, 5, 1> distortion = Eigen::Matrix<double, 5, 1>::Zero();
  std::optional<TsaiIntrinsics> tsai;   // present: Tsai's model is the one projected
  // Extrinsics: x_cam = rotation * x_world + translation (mm).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double reprojection_rms_px = -1;      // from calibration, -1 when unknown

  // A pinhole camera without distortion.
  static Camera Pinhole(int width, int height, double fx, double fy, double cx, double cy,
                        const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);
  // Derives fx, fy, cx, cy and the OpenCV approximation from `tsai`.
  static Camera FromTsai(int width, int height, const TsaiIntrinsics& tsai,
                         const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

  Eigen::Vector3d ToCamera(const Eigen::Vector3d& world) const { return rotation * world + translation; }
  Eigen::Vector3d Centre() const { return -rotation.transpose() * translation; }  // world mm

  // World point -> distorted pixel. Points behind the camera give NaN.
  Eigen::Vector2d Project(const Eigen::Vector3d& world) const;
  // Normalised undistorted (x/z, y/z) -> distorted pixel, with the active lens model.
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalised) const;
  // Distorted pixel -> normalised undistorted coordinates (inverse of Distort).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& pixel) const;
  // Ray through a pixel (world frame, unit direction).
  Eigen::Vector3d RayDirection(const Eigen::Vector2d& pixel) const;
  // Back-projects a pixel onto the horizontal plane z = height_mm; empty when the
  // ray is parallel to it or meets it behind the camera.
  std::optional<Eigen::Vector3d> BackProjectToPlane(const Eigen::Vector2d& pixel, double height_mm = 0) const;

  bool HasDistortion() const;
};

// The rotation (x_cam = R x_world + t) of a camera at `centre` looking at `target`: rows are
// the camera's x (image right), y (image down) and z (viewing) axes in world terms. With
// roll 0, `up` (a world direction, not along the view) points up the image and x is
// perpendicular to it; `roll` (radians) then turns x towards y (the scene turns the other
// way in the image). Looking along `up`, x is the world x axis made perpendicular to the view.
Eigen::Matrix3d LookAtRotation(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                               const Eigen::Vector3d& up, double roll);

// camera.yml (SPEC section 4), OpenCV FileStorage YAML, readable by cv::FileStorage.
// Load errors name the file and the missing or malformed key.
Camera LoadCamera(const std::string& path);
// Written to a temporary name, then renamed.
void SaveCamera(const Camera& camera, const std::string& path);

}  // namespace hdtrack
