#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <vector>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "test_support.h"

namespace hdtrack {
namespace {

// A camera 5 m from the origin looking along +y at the walking person (z up).
Camera SideCamera() {
  Eigen::Matrix3d r;
  r << 1, 0, 0,   // camera x = world x
      0, 0, -1,   // camera y (down) = -world z
      0, 1, 0;    // camera z (forward) = world y
  return Camera::Pinhole(640, 480, 800, 800, 320, 240, r, Eigen::Vector3d(0, 1000, 5000));
}

TEST(Camera, PinholeProjectsKnownPoints) {
  const Camera cam = SideCamera();
  // World (0, 0, 1000) -> camera (0, 0, 5000)... y_cam = -1000 + 1000 = 0.
  Eigen::Vector2d p = cam.Project({0, 0, 1000});
  EXPECT_NEAR(p.x(), 320, 1e-9);
  EXPECT_NEAR(p.y(), 240, 1e-9);
  // World (500, 1000, 0): camera (500, 1000, 6000) -> (320 + 800/12, 240 + 800/6).
  p = cam.Project({500, 1000, 0});
  EXPECT_NEAR(p.x(), 320 + 800.0 * 500 / 6000, 1e-6);
  EXPECT_NEAR(p.y(), 240 + 800.0 * 1000 / 6000, 1e-6);
  EXPECT_TRUE(std::isnan(cam.Project({0, -6000, 0}).x()));  // behind the camera
}

TEST(Camera, OpenCvDistortionRoundTrips) {
  Camera cam = SideCamera();
  cam.distortion << -0.25, 0.08, 0.001, -0.0015, -0.01;
  for (double u = 10; u < 640; u += 90)
    for (double v = 10; v < 480; v += 70) {
      const Eigen::Vector2d back = cam.Distort(cam.Undistort({u, v}));
      EXPECT_NEAR(back.x(), u, 1e-6);
      EXPECT_NEAR(back.y(), v, 1e-6);
    }
}

TEST(Camera, TsaiDistortionRoundTrips) {
  TsaiIntrinsics t;
  t.f_mm = 8.0;
  t.kappa1 = 2e-3;
  t.cx = 330;
  t.cy = 236;
  t.sx = 1.02;
  t.ncx = 640;
  t.nfx = 640;
  t.dx = t.dy = t.dpx = t.dpy = 0.0098;
  const Camera ref = SideCamera();
  const Camera cam = Camera::FromTsai(640, 480, t, ref.rotation, ref.translation);
  for (double u = 0; u <= 640; u += 80)
    for (double v = 0; v <= 480; v += 60) {
      const Eigen::Vector2d back = cam.Distort(cam.Undistort({u, v}));
      EXPECT_NEAR(back.x(), u, 1e-6);
      EXPECT_NEAR(back.y(), v, 1e-6);
    }
  // The OpenCV approximation stays within a fraction of a pixel of Tsai's model.
  Camera approx = cam;
  approx.tsai.reset();
  for (double u = 40; u <= 600; u += 80) {
    const Eigen::Vector2d n = cam.Undistort({u, 400});
    EXPECT_NEAR((approx.Distort(n) - cam.Distort(n)).norm(), 0, 0.05);
  }
}

TEST(Camera, DistortedProjectionMatchesOpenCv) {
  Camera cam = SideCamera();
  cam.distortion << -0.28, 0.09, 0.0012, -0.0008, -0.02;
  cam.rotation = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, -0.2).normalized()) * cam.rotation;
  std::vector<cv::Point3d> world;
  for (double x = -1500; x <= 1500; x += 500)
    for (double z = 0; z <= 1800; z += 300) world.emplace_back(x, 300, z);
  cv::Mat rvec, r, t, k, d;
  cv::eigen2cv(cam.rotation, r);
  cv::Rodrigues(r, rvec);
  cv::eigen2cv(cam.translation, t);
  k = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  cv::eigen2cv(cam.distortion, d);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(world, rvec, t, k, d, expected);
  for (size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector2d p = cam.Project({world[i].x, world[i].y, world[i].z});
    EXPECT_NEAR(p.x(), expected[i].x, 1e-6);
    EXPECT_NEAR(p.y(), expected[i].y, 1e-6);
  }
}

TEST(Camera, TsaiProjectionSolvesForTheDistortedRadius) {
  // Tsai: Xu = Xd (1 + kappa1 rd^2) on the sensor (mm), Xu = f xc / zc; pixels
  // u = sx Xd / dpx + Cx, v = Yd / dpy + Cy. Projection must satisfy these exactly.
  TsaiIntrinsics t;
  t.f_mm = 8.5;
  t.kappa1 = 3e-3;
  t.cx = 318;
  t.cy = 243;
  t.sx = 1.01;
  t.ncx = t.nfx = 640;
  t.dx = t.dy = t.dpx = t.dpy = 0.0098;
  const Camera ref = SideCamera();
  const Camera cam = Camera::FromTsai(640, 480, t, ref.rotation, ref.translation);
  for (double x = -1500; x <= 1500; x += 375)
    for (double z = 0; z <= 1800; z += 450) {
      const Eigen::Vector3d world(x, 200, z);
      const Eigen::Vector3d c = cam.ToCamera(world);
      const Eigen::Vector2d pixel = cam.Project(world);
      const double xd = (pixel.x() - t.cx) * t.dpx / t.sx, yd = (pixel.y() - t.cy) * t.dpy;
      const double factor = 1 + t.kappa1 * (xd * xd + yd * yd);
      EXPECT_NEAR(xd * factor, t.f_mm * c.x() / c.z(), 1e-9);
      EXPECT_NEAR(yd * factor, t.f_mm * c.y() / c.z(), 1e-9);
      // and undistorting the pixel gives the pinhole direction back
      EXPECT_NEAR((cam.Undistort(pixel) - Eigen::Vector2d(c.x() / c.z(), c.y() / c.z())).norm(), 0, 1e-12);
    }
}

TEST(Camera, LookAtRotationAimsTheCameraWithUpUpTheImage) {
  const Eigen::Vector3d centre(3000, -2000, 1500), target(200, 100, 900), up = Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d r = LookAtRotation(centre, target, up, 0);
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1, 1e-12);
  EXPECT_NEAR((r.row(2).transpose() - (target - centre).normalized()).norm(), 0, 1e-12);
  const Camera cam = Camera::Pinhole(640, 480, 800, 800, 320, 240, r, -r * centre);
  EXPECT_NEAR((cam.Project(target) - Eigen::Vector2d(320, 240)).norm(), 0, 1e-9);
  // A point straight above the target is straight above it in the image.
  const Eigen::Vector2d above = cam.Project(target + 300 * up);
  EXPECT_NEAR(above.x(), 320, 1e-9);
  EXPECT_LT(above.y(), 240 - 10);
  // Roll turns the camera's x towards its y: the same rows turned in the image plane, the
  // scene counter-clockwise (the point above the target moves left).
  const double roll = 0.3;
  Eigen::Matrix3d turn;
  turn << std::cos(roll), std::sin(roll), 0, -std::sin(roll), std::cos(roll), 0, 0, 0, 1;
  const Eigen::Matrix3d rolled = LookAtRotation(centre, target, up, roll);
  EXPECT_NEAR((rolled - turn * r).norm(), 0, 1e-12);
  const Camera rolled_cam = Camera::Pinhole(640, 480, 800, 800, 320, 240, rolled, -rolled * centre);
  EXPECT_LT(rolled_cam.Project(target + 300 * up).x(), 320 - 10);
  // Looking straight along `up`: x is the world's x axis, still a rotation.
  const Eigen::Matrix3d down = LookAtRotation({0, 0, 2000}, {0, 0, 0}, up, 0);
  EXPECT_NEAR((down.row(0).transpose() - Eigen::Vector3d::UnitX()).norm(), 0, 1e-12);
  EXPECT_NEAR(down.determinant(), 1, 1e-12);
}

TEST(Camera, OpenCvYamlRoundTripKeepsTheDistortion) {
  test::TempDir dir;
  Camera cam = SideCamera();
  cam.distortion << -0.21, 0.05, 0.001, 0.002, -0.004;
  const std::string path = dir / "pinhole.yml";
  SaveCamera(cam, path);
  const Camera back = LoadCamera(path);
  EXPECT_FALSE(back.tsai.has_value());
  EXPECT_EQ(back.distortion, cam.distortion);
  EXPECT_EQ(back.translation, cam.translation);
  const Eigen::Vector3d x(-400, 900, 1300);
  EXPECT_NEAR((back.Project(x) - cam.Project(x)).norm(), 0, 1e-9);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  cv::Mat d;
  fs["distortion_coefficients"] >> d;
  ASSERT_EQ(d.total(), 5u);
  EXPECT_DOUBLE_EQ(d.at<double>(0), -0.21);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["image_width"]), 640);
}

TEST(Camera, BackProjectionMeetsTheGround) {
  const Camera cam = SideCamera();
  const Eigen::Vector3d world(-300, 800, 0);
  const auto hit = cam.BackProjectToPlane(cam.Project(world), 0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR((*hit - world).norm(), 0, 1e-6);
  const auto high = cam.BackProjectToPlane(cam.Project({100, 200, 900}), 900);
  ASSERT_TRUE(high.has_value());
  EXPECT_NEAR(high->x(), 100, 1e-6);
}

TEST(Camera, YamlRoundTripIsReadableByOpenCv) {
  test::TempDir dir;
  TsaiIntrinsics t;
  t.f_mm = 6.5;
  t.kappa1 = 1e-3;
  t.cx = 321.5;
  t.cy = 239.25;
  t.sx = 0.99;
  t.ncx = t.nfx = 640;
  t.dx = t.dy = t.dpx = t.dpy = 0.01;
  const Camera ref = SideCamera();
  Camera cam = Camera::FromTsai(640, 480, t, Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()) * ref.rotation,
                                ref.translation);
  cam.reprojection_rms_px = 0.42;
  const std::string path = dir / "camera.yml";
  SaveCamera(cam, path);
  const Camera back = LoadCamera(path);
  EXPECT_EQ(back.width, 640);
  EXPECT_DOUBLE_EQ(back.fx, cam.fx);
  EXPECT_DOUBLE_EQ(back.tsai->kappa1, t.kappa1);
  EXPECT_NEAR((back.rotation - cam.rotation).norm(), 0, 1e-15);
  EXPECT_DOUBLE_EQ(back.reprojection_rms_px, 0.42);
  const Eigen::Vector3d x(120, 340, 910);
  EXPECT_NEAR((back.Project(x) - cam.Project(x)).norm(), 0, 1e-9);

  cv::FileStorage fs(path, cv::FileStorage::READ);
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  ASSERT_EQ(k.rows, 3);
  EXPECT_NEAR(k.at<double>(0, 0), cam.fx, 1e-9);
  EXPECT_EQ(d.total(), 5u);
}

TEST(Camera, LoadNamesTheMissingKey) {
  test::TempDir dir;
  const std::string path = dir / "bad.yml";
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << 640 << "image_height" << 480;
  }
  try {
    LoadCamera(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera_matrix"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadCamera(dir / "absent.yml"), Error);
}

}  // namespace
}  // namespace hdtrack
