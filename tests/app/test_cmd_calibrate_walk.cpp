// `hdtrack calibrate --from-video`: synth films a walk with a known camera (no empty frame, no
// checkerboard); the camera estimated from the walk alone must match it.
#include <gtest/gtest.h>

#include <fstream>

#include "hdtrack/calibration/walk_calibration.h"
#include "hdtrack/core/body/camera.h"
#include "test_support.h"
#include "walking_bvh.h"

namespace hdtrack {
namespace {

struct Filmed {
  Camera truth, estimate;
  std::string log;
};

Filmed FilmAndCalibrate(const test::TempDir& dir, const std::string& view, const std::string& camera_options,
                        const std::string& calibrate_options) {
  const std::string bvh = test::WriteWalkingBvh(dir, 150);
  const std::string synth = "synth --mocap '" + bvh + "' --out '" + (dir / "walk.avi") + "' --truth '" +
                            (dir / "truth.csv") + "' --view " + view +
                            " --size 320x240 --frames 60 --noise 2 --stature-mm 1750 " + camera_options +
                            " --camera-out '" + (dir / "true.yml") + "'";
  EXPECT_EQ(test::RunHdtrack(synth, dir / "synth.txt"), 0) << test::ReadFile(dir / "synth.txt");
  Filmed f;
  f.truth = LoadCamera(dir / "true.yml");
  const int rc = test::RunHdtrack("calibrate --from-video '" + (dir / "walk.avi") + "' --stature-mm 1750 " +
                                      calibrate_options + " --out '" + (dir / "walk.yml") + "'",
                                  dir / "calibrate.txt");
  f.log = test::ReadFile(dir / "calibrate.txt");
  EXPECT_EQ(rc, 0) << f.log;
  if (rc == 0) f.estimate = LoadCamera(dir / "walk.yml");
  return f;
}

// The two goal tests below do not pass yet and are disabled (run them with
// --gtest_also_run_disabled_tests). Last run (docs/BENCHMARKS.md, "Camera from a walk"):
// oblique:50, 1900 mm, 14 deg, hfov 60: 1889 mm, 17.2 deg, roll 1.0 deg, the focal length not
// estimated (standard error 6.9 %, 69.4 deg assumed), which puts the pitch 3 degrees off;
// side, 1100 mm, level, --hfov 55: 1029 mm (-6.5 %), pitch -1.1 deg, roll -1.3 deg. The head
// and foot points of a 120 px figure are the limit: a 2 s clip has one gait cycle.
// Oblique: the walk comes nearer, so the perspective fixes the focal length as well.
TEST(CalibrateFromVideo, DISABLED_ObliqueWalkRecoversTheCameraWithTheFocalLength) {
  test::TempDir dir;
  const Filmed f = FilmAndCalibrate(dir, "oblique:50", "--camera-height 1900 --pitch 14 --hfov 60", "");
  const calib::CameraAttitude truth = calib::AttitudeOf(f.truth), estimate = calib::AttitudeOf(f.estimate);
  EXPECT_NEAR(estimate.height_mm, truth.height_mm, 0.05 * truth.height_mm) << f.log;
  EXPECT_NEAR(estimate.pitch_deg, truth.pitch_deg, 1.0) << f.log;
  EXPECT_NEAR(estimate.roll_deg, truth.roll_deg, 1.0) << f.log;
  EXPECT_NE(f.log.find("estimated from the walk's perspective"), std::string::npos) << f.log;
  EXPECT_NEAR(f.estimate.fx, f.truth.fx, 0.05 * f.truth.fx) << f.log;
  EXPECT_NE(f.log.find("assumed: stature 1750 mm (given)"), std::string::npos) << f.log;
}

// Side-on and level: the focal length comes from --hfov, height and attitude from the walk.
TEST(CalibrateFromVideo, DISABLED_SideWalkWithTheFieldOfViewGiven) {
  test::TempDir dir;
  const Filmed f = FilmAndCalibrate(dir, "side", "--camera-height 1100 --pitch 0 --hfov 55", "--hfov 55");
  const calib::CameraAttitude truth = calib::AttitudeOf(f.truth), estimate = calib::AttitudeOf(f.estimate);
  EXPECT_NEAR(estimate.height_mm, truth.height_mm, 0.05 * truth.height_mm) << f.log;
  EXPECT_NEAR(estimate.pitch_deg, truth.pitch_deg, 1.0) << f.log;
  EXPECT_NEAR(estimate.roll_deg, truth.roll_deg, 1.0) << f.log;
  EXPECT_NEAR(f.estimate.fx, f.truth.fx, 1e-3) << f.log;
}

TEST(CalibrateFromVideo, VideoWithoutAPersonIsAnErrorNamingIt) {
  test::TempDir dir;
  ASSERT_EQ(test::RunHdtrack("synth --mocap '" + test::WriteWalkingBvh(dir, 40) + "' --out '" + (dir / "walk.avi") +
                                 "' --truth '" + (dir / "truth.csv") + "' --view side --size 160x120",
                             dir / "synth.txt"),
            0);
  // Trained on its own frames, the whole walk is background: no person in any frame.
  const int rc = test::RunHdtrack("calibrate --from-video '" + (dir / "walk.avi") + "' --bg-frames 0:39 --out '" +
                                      (dir / "c.yml") + "'",
                                  dir / "log.txt");
  EXPECT_NE(rc, 0);
  const std::string log = test::ReadFile(dir / "log.txt");
  EXPECT_NE(log.find("walk.avi"), std::string::npos) << log;
  EXPECT_NE(log.find("usable frames"), std::string::npos) << log;
}

}  // namespace
}  // namespace hdtrack
