#include "hdtrack/core/body/camera.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"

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

Eigen::Matrix3d LookAtRotation(const Eigen::Vector3d& centre, const Eigen::Vector3d& target,
                               const Eigen::Vector3d& up, double roll) {
  const Eigen::Vector3d z = (target - centre).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) {  // looking along `up`: the world's x (or y) axis, perpendicular to the view
    x = Eigen::Vector3d::UnitX() - z.x() * z;
    if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitY() - z.y() * z;
  }
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = std::cos(roll) * x + std::sin(roll) * y;
  r.row(1) = -std::sin(roll) * x + std::cos(roll) * y;
  r.row(2) = z;
  return r;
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

std::string Shape(int rows, int cols) { return std::to_string(rows) + "x" + std::to_string(cols); }

// OpenCV 4.6 swaps the parts of a parse error: the "file(line): what" text is in
// e.func. Returns "line N: what" for those, OpenCV's description otherwise.
std::string OpenCvReadError(const cv::Exception& e, const std::string& path) {
  if (e.code != cv::Error::StsParseError) return e.err;
  const std::string& text = e.func;
  const std::string prefix = path + "(";
  const std::size_t close = text.find("): ");
  if (text.rfind(prefix, 0) == 0 && close != std::string::npos)
    return "line " + text.substr(prefix.size(), close - prefix.size()) + ": " + text.substr(close + 3);
  return text.empty() ? e.err : text;
}

// The declared shape of an opencv-matrix node, checked before OpenCV reads it
// (OpenCV asserts on a disagreeing shape and allocates whatever rows x cols says).
struct MatShape {
  int rows = 0, cols = 0;
};

MatShape ReadMatShape(const cv::FileNode& node, const std::string& path, const char* key, const std::string& expected) {
  constexpr int kMaxSide = 64;  // far above any camera key's size
  const auto side = [&](const char* name) {
    const cv::FileNode n = node[name];
    const double v = n.isInt() || n.isReal() ? static_cast<double>(n) : -1;
    if (!(v >= 1 && v <= kMaxSide) || v != std::floor(v))
      throw Error(path + ": key '" + key + "': '" + name + "' must be a whole number from 1 to " +
                  std::to_string(kMaxSide) + " (" + expected + ")");
    return static_cast<int>(v);
  };
  MatShape shape{side("rows"), side("cols")};
  const cv::FileNode data = node["data"];
  if (!data.isSeq() || data.size() != static_cast<size_t>(shape.rows) * static_cast<size_t>(shape.cols))
    throw Error(path + ": key '" + key + "': 'data' must list rows x cols = " +
                std::to_string(shape.rows * shape.cols) + " numbers (" + expected + ")");
  if (node["dt"].isString()) {
    const std::string dt = node["dt"].string();
    if (dt.size() != 1 || std::string("ucwsifd").find(dt[0]) == std::string::npos)
      throw Error(path + ": key '" + key + "': 'dt' is '" + dt + "', expected a one-channel type such as d (" +
                  expected + ")");
  } else {
    throw Error(path + ": key '" + key + "': missing 'dt' (" + expected + ")");
  }
  return shape;
}

cv::Mat ReadMat(const cv::FileStorage& fs, const std::string& path, const char* key, int rows, int cols) {
  const std::string expected = "expected a " + Shape(rows, cols) + " opencv-matrix";
  const cv::FileNode node = fs[key];
  if (node.empty()) throw Error(path + ": missing key '" + key + "' (" + expected + ")");
  if (!node.isMap()) throw Error(path + ": key '" + key + "' is not an opencv-matrix (" + expected + ")");
  const MatShape shape = ReadMatShape(node, path, key, expected);
  if (shape.rows * shape.cols != rows * cols)
    throw Error(path + ": key '" + key + "' is " + Shape(shape.rows, shape.cols) + ", " + expected);
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    throw Error(path + ": key '" + key + "': malformed opencv-matrix (" + expected + "): " + OpenCvReadError(e, path));
  }
  if (m.total() != static_cast<size_t>(rows * cols) || m.channels() != 1)
    throw Error(path + ": key '" + key + "' does not hold " + Shape(rows, cols) + " numbers (" + expected + ")");
  m.convertTo(m, CV_64F);
  m = m.reshape(1, rows);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      if (!std::isfinite(m.at<double>(r, c)))
        throw Error(path + ": key '" + key + "': entry (" + std::to_string(r) + ", " + std::to_string(c) +
                    ") is not a finite number");
  return m;
}

double ReadReal(const cv::FileStorage& fs, const std::string& path, const char* key) {
  const cv::FileNode n = fs[key];
  if (n.empty()) throw Error(path + ": missing key '" + std::string(key) + "' (expected a number)");
  if (!n.isReal() && !n.isInt()) throw Error(path + ": key '" + std::string(key) + "' is not a number");
  const double value = static_cast<double>(n);
  if (!std::isfinite(value)) throw Error(path + ": key '" + std::string(key) + "' is not a finite number");
  return value;
}

// Image sizes: whole numbers within what any camera delivers.
int ReadPixels(const cv::FileStorage& fs, const std::string& path, const char* key) {
  constexpr double kMaxPixels = 100000;
  const double value = ReadReal(fs, path, key);
  if (!(value >= 1 && value <= kMaxPixels) || value != std::floor(value))
    throw Error(path + ": key '" + std::string(key) + "' is " + std::to_string(value) +
                ", expected a whole number of pixels, 1 to 100000");
  return static_cast<int>(value);
}

// K = [fx 0 cx; 0 fy cy; 0 0 1]: skew and a scaled last row are not part of the model.
void CheckCameraMatrix(const cv::Mat& k, const std::string& path) {
  const bool shape_ok = k.at<double>(0, 1) == 0 && k.at<double>(1, 0) == 0 && k.at<double>(2, 0) == 0 &&
                        k.at<double>(2, 1) == 0 && k.at<double>(2, 2) == 1;
  if (!shape_ok)
    throw Error(path + ": key 'camera_matrix' must be [fx 0 cx; 0 fy cy; 0 0 1] (no skew, last row 0 0 1)");
  if (!(k.at<double>(0, 0) > 0 && k.at<double>(1, 1) > 0))
    throw Error(path + ": key 'camera_matrix' must have positive focal lengths fx, fy");
}

// What OpenCV 4.6's YAML reader cannot be trusted with, found before it parses: a document
// marker with text after it on its line ("---key: 1") sends it into a loop that does not end
// (fuzz_camera; docs/BENCHMARKS.md "libFuzzer over the readers"). Camera files are a few
// hundred bytes; a megabyte is not one.
void CheckCameraText(const std::string& path, std::uintmax_t size) {
  constexpr std::uintmax_t kMaxBytes = 1 << 20;
  if (size > kMaxBytes)
    throw Error(path + ": " + std::to_string(size) + " bytes is not a camera file (expected camera.yml keys, " +
                "a few hundred bytes)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open camera file");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.rfind("---", 0) != 0 && line.rfind("...", 0) != 0) continue;
    if (line.find_first_not_of(" \t\r", 3) != std::string::npos)
      throw Error(path + ": not a readable OpenCV YAML camera file: line " + std::to_string(number) + ": '" +
                  line.substr(0, 3) + "' must stand on a line of its own (expected '%YAML:1.0', then '---', " +
                  "then one key per line)");
  }
}

cv::FileStorage OpenCameraFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path + ": camera file not found");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path + ": not a regular file (expected camera.yml)");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (size == 0) throw Error(path + ": empty file (expected camera.yml keys)");
  CheckCameraText(path, size);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw Error(path + ": not a readable OpenCV YAML camera file: " + OpenCvReadError(e, path));
  } catch (const std::exception& e) {  // OpenCV's parser lets some of its own failures through (fuzzing)
    throw Error(path + ": not a readable OpenCV YAML camera file (the parser failed: " + e.what() + ")");
  }
  if (!fs.isOpened()) throw Error(path + ": cannot open camera file (expected OpenCV FileStorage YAML)");
  if (!fs.root().isMap()) throw Error(path + ": expected a YAML mapping of camera keys at the top level");
  return fs;
}

TsaiIntrinsics ReadTsai(const cv::FileStorage& fs, const std::string& path) {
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
  return t;
}

Camera ReadCamera(const cv::FileStorage& fs, const std::string& path) {
  Camera c;
  c.width = ReadPixels(fs, path, "image_width");
  c.height = ReadPixels(fs, path, "image_height");
  const cv::Mat k = ReadMat(fs, path, "camera_matrix", 3, 3);
  CheckCameraMatrix(k, path);
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  c.cx = k.at<double>(0, 2);
  c.cy = k.at<double>(1, 2);
  const std::string distortion_expected = "expected an opencv-matrix of 4, 5, 8, 12 or 14 values";
  const cv::FileNode dn = fs["distortion_coefficients"];
  if (dn.empty()) throw Error(path + ": missing key 'distortion_coefficients' (" + distortion_expected + ")");
  if (!dn.isMap()) throw Error(path + ": key 'distortion_coefficients' is not an opencv-matrix (" + distortion_expected + ")");
  const MatShape dshape = ReadMatShape(dn, path, "distortion_coefficients", distortion_expected);
  const int count = dshape.rows * dshape.cols;
  if ((dshape.rows != 1 && dshape.cols != 1) || count < 4 || (count > 5 && count != 8 && count != 12 && count != 14))
    throw Error(path + ": key 'distortion_coefficients' is " + Shape(dshape.rows, dshape.cols) + ", " +
                distortion_expected);
  const cv::Mat d = ReadMat(fs, path, "distortion_coefficients", 1, count);
  for (int i = 0; i < 5 && i < count; ++i) c.distortion[i] = d.at<double>(0, i);
  cv::cv2eigen(ReadMat(fs, path, "rotation", 3, 3), c.rotation);
  cv::cv2eigen(ReadMat(fs, path, "translation", 3, 1), c.translation);
  if (std::abs(c.rotation.determinant() - 1) > 1e-3 ||
      (c.rotation * c.rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3)
    throw Error(path + ": key 'rotation' is not a rotation matrix (expected orthonormal, determinant 1)");
  if (!fs["reprojection_rms_px"].empty()) c.reprojection_rms_px = ReadReal(fs, path, "reprojection_rms_px");
  if (!fs["tsai_f_mm"].empty()) {
    const double rms = c.reprojection_rms_px;
    c = Camera::FromTsai(c.width, c.height, ReadTsai(fs, path), c.rotation, c.translation);
    c.reprojection_rms_px = rms;
  }
  return c;
}

}  // namespace

Camera LoadCamera(const std::string& path) {
  const cv::FileStorage fs = OpenCameraFile(path);
  try {
    return ReadCamera(fs, path);
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {  // any other malformed node OpenCV trips over
    throw Error(path + ": malformed camera file: " + OpenCvReadError(e, path));
  } catch (const std::exception& e) {
    throw Error(path + ": malformed camera file (" + std::string(e.what()) + ")");
  }
}

void SaveCamera(const Camera& c, const std::string& path) {
  std::string text;
  {
    // Written to memory (the format given, not taken from the name), then to the file atomically.
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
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
    text = fs.releaseAndGetString();
  }
  WriteFileAtomically(path, text);
}

}  // namespace hdtrack
