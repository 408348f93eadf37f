#include "hdtrack/calibration/zhang.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "hdtrack/core/util/error.h"

namespace hdtrack::calib {
namespace {

void ToOpenCv(const View& v, std::vector<cv::Point3f>* world, std::vector<cv::Point2f>* image) {
  for (const PointPair& p : v.points) {
    world->emplace_back(static_cast<float>(p.world.x()), static_cast<float>(p.world.y()), static_cast<float>(p.world.z()));
    image->emplace_back(static_cast<float>(p.image.x()), static_cast<float>(p.image.y()));
  }
}

Pose PoseFromRodrigues(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Pose p;
  cv::cv2eigen(r, p.rotation);
  cv::cv2eigen(tvec.reshape(1, 3), p.translation);
  return p;
}

cv::Mat CameraMatrix(const ZhangResult& z) { return (cv::Mat_<double>(3, 3) << z.fx, 0, z.cx, 0, z.fy, z.cy, 0, 0, 1); }

cv::Mat Distortion(const ZhangResult& z) {
  cv::Mat d(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(0, i) = z.distortion[i];
  return d;
}

}  // namespace

Camera ZhangResult::CameraForView(std::size_t view, int width, int height) const {
  Camera c = Camera::Pinhole(width, height, fx, fy, cx, cy, poses.at(view).rotation, poses.at(view).translation);
  c.distortion = distortion;
  return c;
}

ZhangResult CalibrateZhang(const std::vector<View>& views, int width, int height) {
  if (views.empty()) throw Error("Zhang calibration: no views");
  std::vector<std::vector<cv::Point3f>> world(views.size());
  std::vector<std::vector<cv::Point2f>> image(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (!IsCoplanarZ0(views[i].points))
      throw Error(views[i].name + ": Zhang's method (cv::calibrateCamera) needs a planar target in z = 0");
    if (views[i].points.size() < 4) throw Error(views[i].name + ": Zhang's method needs at least 4 points a view");
    ToOpenCv(views[i], &world[i], &image[i]);
  }
  cv::Mat k, d;
  std::vector<cv::Mat> rvecs, tvecs;
  ZhangResult z;
  try {
    z.rms_px = cv::calibrateCamera(world, image, cv::Size(width, height), k, d, rvecs, tvecs);
  } catch (const cv::Exception& e) {
    throw Error("Zhang calibration (cv::calibrateCamera) failed: " + e.msg);
  }
  z.fx = k.at<double>(0, 0);
  z.fy = k.at<double>(1, 1);
  z.cx = k.at<double>(0, 2);
  z.cy = k.at<double>(1, 2);
  d = d.reshape(1, 1);
  for (int i = 0; i < 5 && i < static_cast<int>(d.total()); ++i) z.distortion[i] = d.at<double>(0, i);
  for (std::size_t i = 0; i < views.size(); ++i) z.poses.push_back(PoseFromRodrigues(rvecs[i], tvecs[i]));
  return z;
}

Pose EstimateZhangPose(const View& view, const ZhangResult& z) {
  std::vector<cv::Point3f> world;
  std::vector<cv::Point2f> image;
  ToOpenCv(view, &world, &image);
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(world, image, CameraMatrix(z), Distortion(z), rvec, tvec))
    throw Error(view.name + ": cv::solvePnP found no pose");
  return PoseFromRodrigues(rvec, tvec);
}

}  // namespace hdtrack::calib
