// The camera from a walking person's head and foot points (calibration/walk_calibration.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hdtrack/calibration/walk_calibration.h"
#include "hdtrack/core/util/error.h"

namespace hdtrack {
namespace {

using calib::WalkObservation;

// Head and foot points of a person of walking height `walking_mm` crossing the floor from
// `from` to `to` (mm), seen by `camera`, with Gaussian pixel noise.
std::vector<WalkObservation> Walk(const Camera& camera, Eigen::Vector2d from, Eigen::Vector2d to, double walking_mm,
                                  int frames, double noise_px, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_px);
  std::vector<WalkObservation> out;
  for (int i = 0; i < frames; ++i) {
    const Eigen::Vector2d p = from + (to - from) * (i / (frames - 1.0));
    WalkObservation o;
    o.frame = i;
    o.foot_px = camera.Project({p.x(), p.y(), 0}) + Eigen::Vector2d(noise(rng), noise(rng));
    o.head_px = camera.Project({p.x(), p.y(), walking_mm}) + Eigen::Vector2d(noise(rng), noise(rng));
    out.push_back(o);
  }
  return out;
}

TEST(WalkCalibration, AttitudeRoundTrip) {
  const Camera c = calib::AttitudeCamera(640, 480, 700, 1850, 17.5, -3.25, 120, -4000, 30);
  const calib::CameraAttitude a = calib::AttitudeOf(c);
  EXPECT_NEAR(a.height_mm, 1850, 1e-9);
  EXPECT_NEAR(a.pitch_deg, 17.5, 1e-9);
  EXPECT_NEAR(a.roll_deg, -3.25, 1e-9);
  EXPECT_NEAR(a.yaw_deg, 30, 1e-9);
  // Pitched down: the horizon (a point far ahead at the camera's height) moves up in the image.
  const Camera pitched = calib::AttitudeCamera(640, 480, 700, 1000, 10, 0);
  EXPECT_NEAR(pitched.Project({0, 1e7, 1000}).y(), 239.5 - 700 * std::tan(10 * M_PI / 180), 1e-3);
  // Rolled (right side down): a point to the right at the camera's height moves up.
  const Camera rolled = calib::AttitudeCamera(640, 480, 700, 1000, 0, 5);
  EXPECT_LT(rolled.Project({1000, 5000, 1000}).y(), 239.5 - 5);
  EXPECT_NEAR(calib::HfovFromFocal(calib::FocalFromHfov(66, 1280), 1280), 66, 1e-9);
}

struct Case {
  double height_mm, pitch_deg, roll_deg, hfov_deg;
};

// A walk towards and across the camera (depth 3.5 to 9 m): enough perspective for the focal length.
TEST(WalkCalibration, RecoversHeightAttitudeAndFocalFromADiagonalWalk) {
  const double stature = 1750;
  calib::WalkCalibrationOptions options;
  options.stature_mm = stature;
  const double walking = stature * options.walking_height_per_stature;
  for (const Case& k : {Case{800, 5, 0, 60}, Case{1500, 10, 1.5, 50}, Case{2500, 25, -2, 70}}) {
    const double f = calib::FocalFromHfov(k.hfov_deg, 640);
    const Camera truth = calib::AttitudeCamera(640, 480, f, k.height_mm, k.pitch_deg, k.roll_deg);
    const double near = std::max(3500.0, k.height_mm / std::tan((k.pitch_deg + 12) * M_PI / 180));
    const auto walk = Walk(truth, {-1200, near}, {1200, near + 5000}, walking, 120, 0.7);
    const calib::WalkCalibration c = calib::CalibrateFromWalk(walk, 640, 480, options);
    SCOPED_TRACE(testing::Message() << "height " << k.height_mm << " pitch " << k.pitch_deg << ": " << c.focal_note);
    EXPECT_TRUE(c.focal_estimated);
    EXPECT_NEAR(c.height_mm, k.height_mm, 0.02 * k.height_mm);
    EXPECT_NEAR(c.pitch_deg, k.pitch_deg, 0.3);
    EXPECT_NEAR(c.roll_deg, k.roll_deg, 0.3);
    EXPECT_NEAR(c.focal_px, f, 0.02 * f);
    EXPECT_LT(c.rms_px, 1.5);
    const calib::CameraAttitude a = calib::AttitudeOf(c.camera);
    EXPECT_NEAR(a.height_mm, c.height_mm, 1e-6);
    EXPECT_NEAR(a.pitch_deg, c.pitch_deg, 1e-9);
    EXPECT_NEAR(a.yaw_deg, 0, 1e-9);
  }
}

// A level camera: the vertical vanishing point is at infinity and the focal length cannot be
// told from the distance (f and every depth scale together), however the walk runs.
TEST(WalkCalibration, LevelCameraLeavesTheFocalLengthToTheFieldOfView) {
  calib::WalkCalibrationOptions options;
  const double walking = options.stature_mm * options.walking_height_per_stature;
  const Camera truth = calib::AttitudeCamera(640, 480, calib::FocalFromHfov(60, 640), 900, 0, 0);
  const auto walk = Walk(truth, {-1200, 3500}, {1200, 8500}, walking, 120, 0.7, 2);
  const calib::WalkCalibration c = calib::CalibrateFromWalk(walk, 640, 480, options);
  EXPECT_FALSE(c.focal_estimated) << c.focal_note;
  EXPECT_NEAR(c.height_mm, 900, 0.02 * 900);  // the horizon's row against the person's: no focal length needed
  EXPECT_NEAR(c.pitch_deg, 0, 0.3);
  EXPECT_NEAR(c.roll_deg, 0, 0.3);
}

// Side-on at one distance with a level camera: the focal length is not determined; it comes
// from the given field of view and the rest still fits.
TEST(WalkCalibration, SideWalkFallsBackToTheFieldOfView) {
  calib::WalkCalibrationOptions options;
  options.stature_mm = 1650;
  const double walking = options.stature_mm * options.walking_height_per_stature;
  const double f = calib::FocalFromHfov(64, 1280);
  const Camera truth = calib::AttitudeCamera(1280, 720, f, 950, 2, 0.5);
  const auto walk = Walk(truth, {-2500, 4500}, {2500, 4500}, walking, 200, 0.7, 3);
  calib::WalkCalibration c = calib::CalibrateFromWalk(walk, 1280, 720, options);
  EXPECT_FALSE(c.focal_estimated) << c.focal_note;
  EXPECT_NE(c.focal_note.find("perspective"), std::string::npos) << c.focal_note;
  EXPECT_NE(c.focal_note.find("assumed"), std::string::npos) << c.focal_note;
  EXPECT_NEAR(c.hfov_deg, calib::kAssumedPhoneHfovDeg, 1e-6);
  options.hfov_deg = 64;
  c = calib::CalibrateFromWalk(walk, 1280, 720, options);
  EXPECT_NEAR(c.height_mm, 950, 0.03 * 950);
  EXPECT_NEAR(c.pitch_deg, 2, 0.5);
  EXPECT_NEAR(c.roll_deg, 0.5, 0.3);
  EXPECT_NEAR(c.focal_px, f, 1e-6);
  EXPECT_EQ(c.focal_note, "fixed by WalkCalibrationOptions::hfov_deg");
}

TEST(WalkCalibration, MisSegmentedFramesAreRejected) {
  calib::WalkCalibrationOptions options;
  const double walking = options.stature_mm * options.walking_height_per_stature;
  const double f = calib::FocalFromHfov(55, 640);
  const Camera truth = calib::AttitudeCamera(640, 480, f, 1700, 15, 0);
  auto walk = Walk(truth, {-1000, 4000}, {1000, 9000}, walking, 100, 0.5, 4);
  for (int i = 5; i < 100; i += 10) walk[i].head_px.y() += 40;  // the head cut off by a bad mask
  const calib::WalkCalibration c = calib::CalibrateFromWalk(walk, 640, 480, options);
  // The ten bad frames, and at most a few good ones in the noise's tail.
  for (int i = 5; i < 100; i += 10)
    EXPECT_NE(std::find(c.rejected_frames.begin(), c.rejected_frames.end(), i), c.rejected_frames.end()) << i;
  EXPECT_LE(c.rejected_frames.size(), 14u);
  EXPECT_EQ(c.used, 100 - static_cast<int>(c.rejected_frames.size()));
  EXPECT_NEAR(c.height_mm, 1700, 0.02 * 1700);
  EXPECT_NEAR(c.pitch_deg, 15, 0.3);
  EXPECT_NEAR(c.focal_px, f, 0.02 * f);
}

TEST(WalkCalibration, TooFewFramesIsAnError) {
  const Camera truth = calib::AttitudeCamera(640, 480, 600, 1500, 10, 0);
  const auto walk = Walk(truth, {-1000, 4000}, {1000, 5000}, 1700, 5, 0.5);
  EXPECT_THROW(calib::CalibrateFromWalk(walk, 640, 480), Error);
}

}  // namespace
}  // namespace hdtrack
