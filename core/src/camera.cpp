#include "hdtrack/core/camera.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <Eigen/LU>
#include <Eigen/QR>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "hdtrack/core/error.h"

namespace hdtrack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// OpenCV's forward model on normalised coordinates.
Eigen::Vector2d OpenCvDistortNormalised(const Eigen::Matrix<double, 5, 1>& d, const Eigen::Vector2d& p) {
  const double x = p.x(), y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

// Least-squares OpenCV (k1, k2, k3) for Tsai's radial model over the image's radii.
Eigen::Matrix<double, 5, 1> ApproximateTsaiByOpenCv(const Camera& cam) {
  const TsaiIntrinsics& t = *cam.tsai;
  const double corner_x = std::max(cam.cx, cam.width - cam.cx) / cam.fx;
  const double corner_y = std::max(cam.cy, cam.height - cam.cy) / cam.fy;
  const double r_max = std::hypot(corner_x, corner_y);
  constexpr int kSamples = 64;
  Eigen::MatrixXd a(kSamples, 3);
  Eigen::VectorXd b(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    const double r = r_max * (i + 1) / kSamples;  // normalised undistorted radius
    const double rd_mm = TsaiDistortedRadius(t.kappa1, r * t.f_mm);
    const double ratio = std::isfinite(rd_mm) ? rd_mm / (r * t.f_mm) : 1.0;
    const double r2 = r * r;
    a.row(i) << r2, r2 * r2, r2 * r2 * r2;
    b[i] = ratio - 1;
  }
  const Eigen::Vector3d k = a.colPivHouseholderQr().solve(b);
  Eigen::Matrix<double, 5, 1> d;
  d << k[0], k[1], 0, 0, k[2];
  return d;
}

}  // namespace

double TsaiDistortedRadius(double kappa1, double ru) {
  if (kappa1 == 0 || ru == 0) return ru;
  double rd = ru;
  for (int it = 0; it < 50; ++it) {
    const double g = rd * (1 + kappa1 * rd * rd) - ru;
    const double dg = 1 + 3 * kappa1 * rd * rd;
    if (dg <= 1e-12) return kNaN;  // beyond the radius where the model folds over
    const double step = g / dg;
    rd -= step;
    if (std::abs(step) < 1e-14 * (1 + std::abs(rd))) break;
  }
  return rd;
}

Camera Camera::Pinhole(int width, int height, double fx, double fy, double cx, double cy,
                       const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = fx;
  c.fy = fy;
  c.cx = cx;
  c.cy = cy;
  c.rotation = rotation;
  c.translation = translation;
  return c;
}

Camera Camera::FromTsai(int width, int height, const TsaiIntrinsics& tsai,
                        const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  Camera c = Pinhole(width, height, tsai.f_mm * tsai.sx / tsai.dpx, tsai.f_mm / tsai.dpy, tsai.cx, tsai.cy,
                     rotation, translation);
  c.tsai = tsai;
  c.distortion = ApproximateTsaiByOpenCv(c);
  return c;
}

bool Camera::HasDistortion() const {
  return tsai ? tsai->kappa1 != 0 : distortion.cwiseAbs().maxCoeff() > 0;
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& n) const {
  if (tsai) {
    const TsaiIntrinsics& t = *tsai;
    const Eigen::Vector2d xu = n * t.f_mm;  // undistorted sensor mm
    const double ru = xu.norm();
    const double rd = TsaiDistortedRadius(t.kappa1, ru);
    const Eigen::Vector2d xd = ru > 0 ? Eigen::Vector2d(xu * (rd / ru)) : xu;
    return {t.sx * xd.x() / t.dpx + t.cx, xd.y() / t.dpy + t.cy};
  }
  const Eigen::Vector2d d = OpenCvDistortNormalised(distortion, n);
  return {fx * d.x() + cx, fy * d.y() + cy};
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& pixel) const {
  if (tsai) {
    const TsaiIntrinsics& t = *tsai;
    const Eigen::Vector2d xd((pixel.x() - t.cx) * t.dpx / t.sx, (pixel.y() - t.cy) * t.dpy);
    const Eigen::Vector2d xu = xd * (1 + t.kappa1 * xd.squaredNorm());
    return xu / t.f_mm;
  }
  const Eigen::Vector2d d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
  if (distortion.cwiseAbs().maxCoeff() == 0) return d;
  // Fixed-point iteration as in cv::undistortPoints, then Newton polish via the residual.
  Eigen::Vector2d n = d;
  for (int it = 0; it < 40; ++it) {
    const Eigen::Vector2d residual = OpenCvDistortNormalised(distortion, n) - d;
    n -= residual;
    if (residual.norm() < 1e-14) break;
  }
  return n;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = ToCamera(world);
  if (c.z() <= 0) return {kNaN, kNaN};
  return Distort({c.x() / c.z(), c.y() / c.z()});
}

Eigen::Vector3d Camera::RayDirection(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = Undistort(pixel);
  return (rotation.transpose() * Eigen::Vector3d(n.x(), n.y(), 1)).normalized();
}

std::optional<Eigen::Vector3d> Camera::BackProjectToPlane(const Eigen::Vector2d& pixel, double height_mm) const {
  const Eigen::Vector3d origin = Centre();
  const Eigen::Vector3d dir = RayDirection(pixel);
  if (std::abs(dir.z()) < 1e-12) return std::nullopt;
  const double s = (height_mm - origin.z()) / dir.z();
  if (s <= 0) return std::nullopt;
  return origin + s * dir;
}

// ---- camera.yml ----

namespace {

cv::Mat ReadMat(const cv::FileStorage& fs, const std::string& path, const char* key, int rows, int cols) {
  cv::Mat m;
  fs[key] >> m;
  if (m.empty()) throw Error(path + ": missing key '" + key + "' (expected a " + std::to_string(rows) + "x" +
                             std::to_string(cols) + " opencv-matrix)");
  if (m.total() != static_cast<size_t>(rows * cols))
    throw Error(path + ": key '" + key + "' has " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                " values, expected " + std::to_string(rows) + "x" + std::to_string(cols));
  m.convertTo(m, CV_64F);
  return m.reshape(1, rows);
}

double ReadReal(const cv::FileStorage& fs, const std::string& path, const char* key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || (!n.isReal() && !n.isInt())) throw Error(path + ": missing or non-numeric key '" + std::string(key) + "'");
  return static_cast<double>(n);
}

}  // namespace

Camera LoadCamera(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error(path + ": camera file not found");
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw Error(path + ": not a readable OpenCV YAML camera file (" + e.msg + ")");
  }
  if (!fs.isOpened()) throw Error(path + ": cannot open camera file");
  Camera c;
  c.width = static_cast<int>(ReadReal(fs, path, "image_width"));
  c.height = static_cast<int>(ReadReal(fs, path, "image_height"));
  if (c.width <= 0 || c.height <= 0) throw Error(path + ": image_width and image_height must be positive");
  const cv::Mat k = ReadMat(fs, path, "camera_matrix", 3, 3);
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  if (!(c.fx > 0 && c.fy > 0)) throw Error(path + ": camera_matrix must have positive focal lengths");
  cv::Mat d;
  fs["distortion_coefficients"] >> d;
  if (d.empty()) throw Error(path + ": missing key 'distortion_coefficients'");
  d.convertTo(d, CV_64F);
  d = d.reshape(1, 1);
  if (d.total() < 4 || (d.total() > 5 && d.total() != 8 && d.total() != 12 && d.total() != 14))
    throw Error(path + ": distortion_coefficients must have 4, 5, 8, 12 or 14 values");
  for (int i = 0; i < 5 && i < static_cast<int>(d.total()); ++i) c.distortion[i] = d.at<double>(0, i);
  cv::cv2eigen(ReadMat(fs, path, "rotation", 3, 3), c.rotation);
  cv::cv2eigen(ReadMat(fs, path, "translation", 3, 1), c.translation);
  if (std::abs(c.rotation.determinant() - 1) > 1e-3 ||
      (c.rotation * c.rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3)
    throw Error(path + ": 'rotation' is not a rotation matrix (orthonormal, determinant 1)");
  if (!fs["reprojection_rms_px"].empty()) c.reprojection_rms_px = ReadReal(fs, path, "reprojection_rms_px");
  if (!fs["tsai_f_mm"].empty()) {
    TsaiIntrinsics t;
    t.f_mm = ReadReal(fs, path, "tsai_f_mm");
    t.kappa1 = ReadReal(fs, path, "tsai_kappa1");
    t.cx = ReadReal(fs, path, "tsai_cx");
    t.cy = ReadReal(fs, path, "tsai_cy");
    t.sx = ReadReal(fs, path, "tsai_sx");
    t.ncx = ReadReal(fs, path, "tsai_ncx");
    t.nfx = ReadReal(fs, path, "tsai_nfx");
    t.dx = ReadReal(fs, path, "tsai_dx");
    t.dy = ReadReal(fs, path, "tsai_dy");
    t.dpx = ReadReal(fs, path, "tsai_dpx");
    t.dpy = ReadReal(fs, path, "tsai_dpy");
    if (!(t.f_mm > 0 && t.dpx > 0 && t.dpy > 0 && t.sx > 0))
      throw Error(path + ": Tsai parameters need positive tsai_f_mm, tsai_dpx, tsai_dpy and tsai_sx");
    const double rms = c.reprojection_rms_px;
    c = Camera::FromTsai(c.width, c.height, t, c.rotation, c.translation);
    c.reprojection_rms_px = rms;
  }
  return c;
}

void SaveCamera(const Camera& c, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw Error(path + ": cannot write camera file");
    fs << "image_width" << c.width << "image_height" << c.height;
    const cv::Matx33d k(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    fs << "camera_matrix" << cv::Mat(k);
    cv::Mat d(1, 5, CV_64F);
    for (int i = 0; i < 5; ++i) d.at<double>(0, i) = c.distortion[i];
    fs << "distortion_coefficients" << d;
    cv::Mat r, t;
    cv::eigen2cv(c.rotation, r);
    cv::eigen2cv(c.translation, t);
    fs << "rotation" << r << "translation" << t;
    if (c.reprojection_rms_px >= 0) fs << "reprojection_rms_px" << c.reprojection_rms_px;
    if (c.tsai) {
      const TsaiIntrinsics& ts = *c.tsai;
      fs << "tsai_f_mm" << ts.f_mm << "tsai_kappa1" << ts.kappa1 << "tsai_cx" << ts.cx << "tsai_cy" << ts.cy
         << "tsai_sx" << ts.sx << "tsai_ncx" << ts.ncx << "tsai_nfx" << ts.nfx << "tsai_dx" << ts.dx
         << "tsai_dy" << ts.dy << "tsai_dpx" << ts.dpx << "tsai_dpy" << ts.dpy;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(path + ": cannot rename temporary camera file: " + ec.message());
}

}  // namespace hdtrack
