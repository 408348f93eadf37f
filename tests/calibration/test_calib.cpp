#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "hdtrack/calibration/calibrate.h"
#include "hdtrack/calibration/checkerboard.h"
#include "hdtrack/calibration/error_measures.h"
#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/calibration/tsai.h"
#include "hdtrack/calibration/zhang.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "test_support.h"

namespace hdtrack::calib {
namespace {

constexpr double kDeg = M_PI / 180;
const char* kWillson = "calibration/tsai-willson";

// ---- synthetic cameras ----

// A 640x480 camera with 6 um pixels, f = 4 mm, visible barrel distortion and an
// off-centre image centre.
TsaiIntrinsics TrueIntrinsics(double sx) {
  TsaiIntrinsics t;
  t.ncx = t.nfx = 640;
  t.dx = t.dy = t.dpx = t.dpy = 0.006;
  t.f_mm = 4.0;
  t.kappa1 = 0.015;  // 1/mm^2: about 8 % at the image corners
  t.cx = 331.5;
  t.cy = 228.25;
  t.sx = sx;
  return t;
}

// Start of the calibration: the sensor, the centre of the image, sx = 1.
TsaiIntrinsics Start(const TsaiIntrinsics& truth) {
  TsaiIntrinsics s = truth;
  s.f_mm = s.kappa1 = 0;
  s.cx = 320;
  s.cy = 240;
  s.sx = 1;
  return s;
}

// Camera at `centre` looking at `target` (world z up, image y down), turned `roll` radians
// about its axis (the opposite sense to LookAtRotation's roll, as these poses were made).
Pose LookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target, double roll) {
  Pose p;
  p.rotation = LookAtRotation(centre, target, Eigen::Vector3d::UnitZ(), -roll);
  p.translation = -p.rotation * centre;
  return p;
}

// A 9x6 board of 30 mm squares seen from several positions above it.
std::vector<Pose> BoardPoses(int count) {
  const Eigen::Vector3d board_centre(120, 75, 0);
  std::vector<Pose> poses;
  for (int i = 0; i < count; ++i) {
    const double azimuth = 2 * M_PI * i / count, tilt = (25 + 10 * (i % 3)) * kDeg, distance = 520 + 40 * (i % 4);
    const Eigen::Vector3d centre =
        board_centre + distance * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                                                  std::cos(tilt));
    poses.push_back(LookAt(centre, board_centre + Eigen::Vector3d(10 * (i % 2), -8 * (i % 3), 0), 0.3 * i));
  }
  return poses;
}

std::vector<Eigen::Vector3d> BoardPoints() {
  std::vector<Eigen::Vector3d> pts;
  for (int row = 0; row < 6; ++row)
    for (int col = 0; col < 9; ++col) pts.emplace_back(30.0 * col, 30.0 * row, 0);
  return pts;
}

// A 3D target: three 8x8 grids of 55 mm at heights 0, 90 and 180 mm.
std::vector<Eigen::Vector3d> CubePoints() {
  std::vector<Eigen::Vector3d> pts;
  for (int level = 0; level < 3; ++level)
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j) pts.emplace_back(55.0 * i + 9 * level, 55.0 * j - 6 * level, 90.0 * level);
  return pts;
}

Pose CubePose() { return LookAt({560, -330, 610}, {190, 190, 90}, 0.2); }

View Observe(const TsaiIntrinsics& truth, const Pose& pose, const std::vector<Eigen::Vector3d>& world, double noise_px,
             std::mt19937* rng, const std::string& name) {
  const Camera cam = Camera::FromTsai(640, 480, truth, pose.rotation, pose.translation);
  std::normal_distribution<double> noise(0, noise_px);
  View v;
  v.name = name;
  for (const Eigen::Vector3d& w : world) {
    Eigen::Vector2d px = cam.Project(w);
    if (noise_px > 0) px += Eigen::Vector2d(noise(*rng), noise(*rng));
    v.points.push_back({w, px});
  }
  return v;
}

double RotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

double Relative(double estimate, double truth) { return std::abs(estimate / truth - 1); }

void ExpectRecovered(const TsaiResult& r, const TsaiIntrinsics& truth, const std::vector<Pose>& poses, double tol) {
  EXPECT_LT(Relative(r.intrinsics.f_mm, truth.f_mm), tol) << r.intrinsics.f_mm;
  EXPECT_LT(Relative(r.intrinsics.kappa1, truth.kappa1), tol) << r.intrinsics.kappa1;
  EXPECT_LT(Relative(r.intrinsics.cx, truth.cx), tol) << r.intrinsics.cx;
  EXPECT_LT(Relative(r.intrinsics.cy, truth.cy), tol) << r.intrinsics.cy;
  EXPECT_LT(Relative(r.intrinsics.sx, truth.sx), tol) << r.intrinsics.sx;
  ASSERT_EQ(r.poses.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT((r.poses[i].translation - poses[i].translation).norm() / poses[i].translation.norm(), tol) << "view " << i;
    EXPECT_LT(RotationAngle(r.poses[i].rotation, poses[i].rotation), tol) << "view " << i;
  }
}

TEST(TsaiSynthetic, NoiseFreeCoplanarViewsRecoverEveryParameter) {
  const TsaiIntrinsics truth = TrueIntrinsics(1.004);
  const std::vector<Pose> poses = BoardPoses(5);
  std::vector<View> views;
  for (std::size_t i = 0; i < poses.size(); ++i)
    views.push_back(Observe(truth, poses[i], BoardPoints(), 0, nullptr, "board " + std::to_string(i)));
  const TsaiResult r = CalibrateTsai(views, Start(truth));
  EXPECT_TRUE(r.coplanar);
  EXPECT_TRUE(r.sx_refined);
  ExpectRecovered(r, truth, poses, 1e-6);
}

TEST(TsaiSynthetic, NoiseFreeSingleCoplanarViewRecoversEveryParameter) {
  const TsaiIntrinsics truth = TrueIntrinsics(1.0);  // one planar view cannot determine sx (Willson keeps it)
  const std::vector<Pose> poses = {BoardPoses(3)[1]};
  const TsaiResult r = CalibrateTsai({Observe(truth, poses[0], BoardPoints(), 0, nullptr, "board")}, Start(truth));
  EXPECT_FALSE(r.sx_refined);
  ExpectRecovered(r, truth, poses, 1e-6);
}

TEST(TsaiSynthetic, NoiseFreeNonCoplanarTargetRecoversEveryParameter) {
  const TsaiIntrinsics truth = TrueIntrinsics(1.003);
  const std::vector<Pose> poses = {CubePose()};
  const TsaiResult r = CalibrateTsai({Observe(truth, poses[0], CubePoints(), 0, nullptr, "cube")}, Start(truth));
  EXPECT_FALSE(r.coplanar);
  EXPECT_TRUE(r.sx_refined);
  ExpectRecovered(r, truth, poses, 1e-6);
}

TEST(TsaiSynthetic, NoisyPointsKeepFocalLengthAndDistortion) {
  std::mt19937 rng(7);
  const TsaiIntrinsics truth = TrueIntrinsics(1.002);
  std::vector<View> boards;
  const std::vector<Pose> poses = BoardPoses(8);
  for (std::size_t i = 0; i < poses.size(); ++i)
    boards.push_back(Observe(truth, poses[i], BoardPoints(), 0.2, &rng, "board " + std::to_string(i)));
  const TsaiResult planar = CalibrateTsai(boards, Start(truth));
  EXPECT_LT(Relative(planar.intrinsics.f_mm, truth.f_mm), 0.005) << planar.intrinsics.f_mm;
  EXPECT_LT(Relative(planar.intrinsics.kappa1, truth.kappa1), 0.10) << planar.intrinsics.kappa1;

  const View cube = Observe(truth, CubePose(), CubePoints(), 0.2, &rng, "cube");
  const TsaiResult solid = CalibrateTsai({cube}, Start(truth));
  EXPECT_LT(Relative(solid.intrinsics.f_mm, truth.f_mm), 0.005) << solid.intrinsics.f_mm;
  EXPECT_LT(Relative(solid.intrinsics.kappa1, truth.kappa1), 0.10) << solid.intrinsics.kappa1;
  // The residual is the noise: RMS near 0.2 sqrt(2) px.
  const CalibrationErrors e = MeasureErrors(solid.CameraForView(0, 640, 480), cube.points);
  EXPECT_NEAR(e.distorted_px.rms, 0.2 * std::sqrt(2.0), 0.06);
}

TEST(TsaiSynthetic, PoseWithKnownIntrinsicsIsRecovered) {
  const TsaiIntrinsics truth = TrueIntrinsics(1.0);
  const Pose pose = BoardPoses(4)[2];
  const Pose estimate = EstimateTsaiPose(Observe(truth, pose, BoardPoints(), 0, nullptr, "board"), truth);
  EXPECT_LT((estimate.translation - pose.translation).norm(), 1e-6);
  EXPECT_LT(RotationAngle(estimate.rotation, pose.rotation), 1e-9);
}

TEST(TsaiErrors, FewerPointsThanParametersIsAnError) {
  const TsaiIntrinsics truth = TrueIntrinsics(1.0);
  const View board = Observe(truth, BoardPoses(3)[0], BoardPoints(), 0, nullptr, "board");
  View four = board;
  four.points.resize(4);
  try {
    CalibrateTsai({four}, Start(truth));
    FAIL() << "4 points calibrated";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("8 equations, fewer than the 10 parameters"), std::string::npos) << e.what();
  }
  View cube = Observe(truth, CubePose(), CubePoints(), 0, nullptr, "cube");
  cube.points.resize(6);  // 12 equations for 11 parameters, but the 3D RAC needs 7 points
  EXPECT_THROW(CalibrateTsai({cube}, Start(truth)), Error);
  View few = board;
  few.points.resize(9);
  EXPECT_THROW(CalibrateTsaiWillson(few, Start(truth)), Error);  // one error a point: 9 < 10
  View three = board;
  three.points.resize(2);
  EXPECT_THROW(EstimateTsaiPose(three, truth), Error);
}

TEST(TsaiErrors, LeftHandedWorldFrameIsReported) {
  const TsaiIntrinsics truth = TrueIntrinsics(1.0);
  View cube = Observe(truth, CubePose(), CubePoints(), 0, nullptr, "cube");
  for (PointPair& p : cube.points) p.world.x() = -p.world.x();  // mirror the target
  EXPECT_THROW(CalibrateTsai({cube}, Start(truth)), Error);
}

TEST(TsaiRotation, WillsonAnglesRoundTrip) {
  const Eigen::Vector3d a(20 * kDeg, 5 * kDeg, 88 * kDeg);
  const Eigen::Matrix3d r = RotationFromWillsonAngles(a);
  // Willson's ccal.log prints R for these angles.
  EXPECT_NEAR(r(0, 0), 0.034767, 1e-6);
  EXPECT_NEAR(r(0, 1), -0.938080, 1e-6);
  EXPECT_NEAR(r(2, 0), -0.087156, 1e-6);
  EXPECT_NEAR(r(1, 2), 0.069913, 1e-6);
  EXPECT_LT((WillsonAnglesFromRotation(r) - a).norm(), 1e-12);
}

// ---- Willson's reference data ----

struct WillsonCamera {
  TsaiIntrinsics intrinsics;
  Pose pose;
  Eigen::Vector3d angles;
};

WillsonCamera ReadCpcc(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<double> v;
  while (in >> line) {
    try {
      v.push_back(std::stod(line));
    } catch (const std::exception&) {  // the header line of the extrinsic-only files
    }
  }
  EXPECT_EQ(v.size(), 19u) << path;
  WillsonCamera c;
  TsaiIntrinsics& t = c.intrinsics;
  t.ncx = v[0];
  t.nfx = v[1];
  t.dx = v[2];
  t.dy = v[3];
  t.dpx = v[4];
  t.dpy = v[5];
  t.cx = v[6];
  t.cy = v[7];
  t.sx = v[8];
  t.f_mm = v[9];
  t.kappa1 = v[10];
  c.pose.translation = {v[11], v[12], v[13]};
  c.angles = {v[14], v[15], v[16]};
  c.pose.rotation = RotationFromWillsonAngles(c.angles);
  return c;
}

// Photometrics Star I as in Willson's files, centre guess (258, 204).
TsaiIntrinsics WillsonStart() {
  TsaiIntrinsics s;
  s.ncx = s.nfx = 576;
  s.dx = s.dy = s.dpx = s.dpy = 0.023;
  s.cx = 258;
  s.cy = 204;
  s.sx = 1;
  return s;
}

void ExpectMatchesWillson(const TsaiResult& r, const WillsonCamera& ref, double tol) {
  const TsaiIntrinsics& a = r.intrinsics;
  const TsaiIntrinsics& b = ref.intrinsics;
  EXPECT_LT(Relative(a.f_mm, b.f_mm), tol) << a.f_mm;
  EXPECT_LT(Relative(a.kappa1, b.kappa1), tol) << a.kappa1;
  EXPECT_LT(Relative(a.cx, b.cx), tol) << a.cx;
  EXPECT_LT(Relative(a.cy, b.cy), tol) << a.cy;
  EXPECT_LT(Relative(a.sx, b.sx), tol) << a.sx;
  for (int i = 0; i < 3; ++i) EXPECT_LT(Relative(r.poses[0].translation[i], ref.pose.translation[i]), tol) << "T" << i;
  const Eigen::Vector3d angles = WillsonAnglesFromRotation(r.poses[0].rotation);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(angles[i] / kDeg, ref.angles[i] / kDeg, 0.01) << "angle " << i;
}

// The reference camera through hdtrack::Camera reproduces Willson's error tables
// (ccal.log, nccal.log): same projection, distortion and error conventions.
TEST(TsaiWillson, ReferenceCamerasReproduceWillsonsErrorMeasures) {
  HDTRACK_REQUIRE_DATA(kWillson);
  const std::string dir = (test::SharedData() / kWillson).string() + "/";
  struct Expected {
    const char* name;
    double mean_px, max_px, sse_px2, undistorted_mean_px, object_mean_mm, nce;
  };
  for (const Expected& x : {Expected{"cc", 0.096750, 0.280107, 1.213781, 0.094672, 0.053412, 0.231899},
                            Expected{"ncc", 0.079657, 0.251662, 2.401149, 0.079024, 0.053611, 0.193568}}) {
    const WillsonCamera ref = ReadCpcc(dir + x.name + "_cpcc.dat");
    const Camera cam = Camera::FromTsai(576, 384, ref.intrinsics, ref.pose.rotation, ref.pose.translation);
    const CalibrationErrors e = MeasureErrors(cam, LoadPointPairs(dir + x.name + "_cd.dat"));
    EXPECT_NEAR(e.distorted_px.mean, x.mean_px, 2e-6) << x.name;
    EXPECT_NEAR(e.distorted_px.max, x.max_px, 2e-6) << x.name;
    EXPECT_NEAR(e.distorted_px.sse, x.sse_px2, 2e-6) << x.name;
    EXPECT_NEAR(e.undistorted_px.mean, x.undistorted_mean_px, 2e-6) << x.name;
    EXPECT_NEAR(e.object_mm.mean, x.object_mean_mm, 2e-6) << x.name;
    EXPECT_NEAR(e.normalised.mean, x.nce, 2e-6) << x.name;
  }
}

TEST(TsaiWillson, ReproducesWillsonsFullOptimisation) {
  HDTRACK_REQUIRE_DATA(kWillson);
  const std::string dir = (test::SharedData() / kWillson).string() + "/";
  for (const auto& [name, nce] : {std::pair<const char*, double>{"cc", 0.231899}, {"ncc", 0.193568}}) {
    SCOPED_TRACE(name);
    const View data{name, LoadPointPairs(dir + name + "_cd.dat")};
    const WillsonCamera ref = ReadCpcc(dir + name + "_cpcc.dat");
    const TsaiResult r = CalibrateTsaiWillson(data, WillsonStart());
    ExpectMatchesWillson(r, ref, 1e-3);
    const double ours = MeasureErrors(r.CameraForView(0, 576, 384), data.points).normalised.mean;
    EXPECT_NEAR(ours, nce, 5e-4);
    EXPECT_EQ(std::lround(ours * 1000), std::lround(nce * 1000)) << ours;  // same to 3 digits
  }
}

// On the same objective CalibrateTsai goes past where Willson's lmdif stops (ftol 1e-5):
// a lower sum of squares, and within 1.5 % of his parameters (the coplanar f-Tz valley).
TEST(TsaiWillson, FullMinimisationReachesALowerErrorThanWillsonsStop) {
  HDTRACK_REQUIRE_DATA(kWillson);
  const std::string dir = (test::SharedData() / kWillson).string() + "/";
  for (const char* name : {"cc", "ncc"}) {
    SCOPED_TRACE(name);
    const View data{name, LoadPointPairs(dir + std::string(name) + "_cd.dat")};
    const WillsonCamera ref = ReadCpcc(dir + name + "_cpcc.dat");
    TsaiOptions o;
    o.objective = TsaiObjective::kUndistortedSensor;
    const TsaiResult r = CalibrateTsai({data}, WillsonStart(), o);
    const Camera reference = Camera::FromTsai(576, 384, ref.intrinsics, ref.pose.rotation, ref.pose.translation);
    EXPECT_LT(MeasureErrors(r.CameraForView(0, 576, 384), data.points).undistorted_px.sse,
              MeasureErrors(reference, data.points).undistorted_px.sse);
    ExpectMatchesWillson(r, ref, 0.015);
  }
}

// Willson's extrinsic-only calibration (ecal.log): the pose with his intrinsics held.
TEST(TsaiWillson, ExtrinsicOnlyCalibrationMatchesWillson) {
  HDTRACK_REQUIRE_DATA(kWillson);
  const std::string dir = (test::SharedData() / kWillson).string() + "/";
  for (const auto& [name, extrinsic] : {std::pair<const char*, const char*>{"cc", "ecccpcc.dat"}, {"ncc", "encccpcc.dat"}}) {
    SCOPED_TRACE(name);
    const View data{name, LoadPointPairs(dir + std::string(name) + "_cd.dat")};
    const WillsonCamera ref = ReadCpcc(dir + extrinsic);
    const Pose p = EstimateTsaiPose(data, ref.intrinsics, TsaiObjective::kUndistortedSensor);
    for (int i = 0; i < 3; ++i) EXPECT_LT(Relative(p.translation[i], ref.pose.translation[i]), 1e-4) << "T" << i;
    const Eigen::Vector3d a = WillsonAnglesFromRotation(p.rotation);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i] / kDeg, ref.angles[i] / kDeg, 1e-3) << "angle " << i;
  }
}

// ---- files, boards and the command ----

TEST(CalibFiles, PointFileErrorsNameFileAndLine) {
  test::TempDir dir;
  const std::string path = dir / "points.dat";
  {
    std::ofstream out(path);
    out << "1 2 0 10 20\n\n3 4 0 oops 30\n";
  }
  try {
    LoadPointPairs(path);
    FAIL() << "parsed a bad line";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":3:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadPointPairs(dir / "absent.dat"), Error);
  EXPECT_THROW(ParseBoardSize("9-6"), Error);
  EXPECT_EQ(ParseBoardSize("9x6").columns, 9);
  EXPECT_THROW(ParseSensor("576,576,0.023", 576, 384), Error);
  EXPECT_DOUBLE_EQ(ParseSensor("576,576,0.023,0.023,0.023,0.023", 576, 384).dpy, 0.023);
}

void WritePoints(const View& v, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  for (const PointPair& p : v.points)
    out << p.world.x() << ' ' << p.world.y() << ' ' << p.world.z() << ' ' << p.image.x() << ' ' << p.image.y() << '\n';
}

TEST(CalibCommand, CameraFileLoadsBackIdenticalAndOpenCvReadsIt) {
  test::TempDir dir;
  std::mt19937 rng(3);
  const TsaiIntrinsics truth = TrueIntrinsics(1.003);
  const View cube = Observe(truth, CubePose(), CubePoints(), 0.1, &rng, "cube");
  const std::string points = dir / "cube.dat";
  WritePoints(cube, points);
  const std::string yml = dir / "camera.yml", log = dir / "log.txt";
  ASSERT_EQ(test::RunHdtrack("calibrate --points '" + points + "' --sensor 640,640,0.006,0.006,0.006,0.006 "
                             "--image-size 640x480 --out '" + yml + "'", log), 0);

  // The same calibration in-process: the file holds exactly that camera.
  CalibrationSetup setup;
  setup.width = 640;
  setup.height = 480;
  setup.sensor = ParseSensor("640,640,0.006,0.006,0.006,0.006", 640, 480);
  const MethodReport report = Calibrate(Method::kTsai, {View{"cube.dat", LoadPointPairs(points)}}, setup);
  const Camera& expected = report.cameras[0];
  const Camera loaded = LoadCamera(yml);
  EXPECT_EQ(loaded.width, 640);
  EXPECT_EQ(loaded.height, 480);
  EXPECT_EQ(loaded.fx, expected.fx);
  EXPECT_EQ(loaded.fy, expected.fy);
  EXPECT_EQ(loaded.cx, expected.cx);
  EXPECT_EQ(loaded.cy, expected.cy);
  EXPECT_EQ(loaded.distortion, expected.distortion);
  EXPECT_EQ(loaded.rotation, expected.rotation);
  EXPECT_EQ(loaded.translation, expected.translation);
  EXPECT_EQ(loaded.reprojection_rms_px, expected.reprojection_rms_px);
  ASSERT_TRUE(loaded.tsai.has_value());
  EXPECT_EQ(loaded.tsai->f_mm, expected.tsai->f_mm);
  EXPECT_EQ(loaded.tsai->kappa1, expected.tsai->kappa1);
  EXPECT_EQ(loaded.tsai->sx, expected.tsai->sx);
  EXPECT_EQ(loaded.tsai->dpx, 0.006);
  EXPECT_LT(Relative(loaded.tsai->f_mm, truth.f_mm), 0.005);
  // Saving the loaded camera again gives the same file.
  SaveCamera(loaded, dir / "again.yml");
  std::ifstream a(yml), b(dir / "again.yml");
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());

  cv::FileStorage fs(yml, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k, d, r, t;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  fs["rotation"] >> r;
  fs["translation"] >> t;
  EXPECT_EQ(k.at<double>(0, 0), expected.fx);
  EXPECT_EQ(d.total(), 5u);
  EXPECT_EQ(r.at<double>(1, 2), expected.rotation(1, 2));
  EXPECT_EQ(t.at<double>(2, 0), expected.translation.z());
  EXPECT_EQ(static_cast<double>(fs["reprojection_rms_px"]), expected.reprojection_rms_px);
  EXPECT_EQ(static_cast<double>(fs["tsai_kappa1"]), expected.tsai->kappa1);
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
}

TEST(CalibCommand, ImagesWithoutABoardAreAnErrorListingThem) {
  test::TempDir dir;
  int shade = 40;
  for (const char* name : {"a.png", "b.png", "c.png"}) {
    cv::Mat image(120, 160, CV_8UC1, cv::Scalar(shade += 50));
    cv::circle(image, {80, 60}, 30, cv::Scalar(255 - shade), -1);
    cv::imwrite(dir / name, image);
  }
  try {
    DetectBoards({dir / "a.png", dir / "b.png", dir / "c.png", dir / "missing.png"}, {9, 6}, 25);
    FAIL() << "found a board in noise";
  } catch (const Error& e) {
    const std::string m = e.what();
    for (const char* name : {"a.png", "b.png", "c.png"}) EXPECT_NE(m.find(dir / name), std::string::npos) << m;
    EXPECT_NE(m.find("missing.png: file not found"), std::string::npos) << m;
  }
  const std::string log = dir / "log.txt";
  EXPECT_EQ(test::RunHdtrack("calibrate --images '" + dir.path().string() + "' --board 9x6 --square 25 --out '" +
                                 (dir / "camera.yml") + "'",
                             log),
            1);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  for (const char* name : {"a.png", "b.png", "c.png"}) EXPECT_NE(text.str().find(name), std::string::npos) << text.str();
  EXPECT_FALSE(std::filesystem::exists(dir / "camera.yml"));
}

// OpenCV's sample series (Debian opencv-doc): 13 boards, Zhang as OpenCV's Python gives,
// Tsai within the goals (RMS within 10 % of Zhang's, fx within 2 %).
TEST(CalibImages, OpenCvSampleBoards) {
  const std::filesystem::path data = "/usr/share/doc/opencv-doc/examples/data";
  if (!std::filesystem::exists(data / "left01.jpg")) GTEST_SKIP() << "opencv-doc sample images not installed";
  std::vector<std::string> images;
  for (int i = 1; i <= 14; ++i)
    if (i != 10) images.push_back((data / cv::format("left%02d.jpg", i)).string());
  const BoardSet boards = DetectBoards(images, {9, 6}, 25);
  ASSERT_EQ(boards.views.size(), 13u);
  CalibrationSetup setup;
  setup.width = boards.width;
  setup.height = boards.height;
  setup.sensor = SensorFromImageSize(setup.width, setup.height);
  const MethodReport zhang = Calibrate(Method::kZhang, boards.views, setup);
  const MethodReport tsai = Calibrate(Method::kTsai, boards.views, setup);
  EXPECT_NEAR(zhang.overall.distorted_px.rms, 0.409, 0.005);
  EXPECT_NEAR(zhang.zhang->rms_px, zhang.overall.distorted_px.rms, 1e-6);  // same RMS definition as OpenCV
  EXPECT_NEAR(zhang.cameras[0].fx, 536.07, 0.5);
  EXPECT_LT(tsai.overall.distorted_px.rms, 1.10 * zhang.overall.distorted_px.rms);
  EXPECT_LT(Relative(tsai.cameras[0].fx, zhang.cameras[0].fx), 0.02);
  // The world frame: board plane z = 0, z towards the camera.
  for (const Camera& c : tsai.cameras) EXPECT_GT(c.Centre().z(), 100);
  EXPECT_GT(tsai.cameras[0].rotation.determinant(), 0.999);
}

}  // namespace
}  // namespace hdtrack::calib
