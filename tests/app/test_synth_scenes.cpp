// hdtrack synth's scenes (issue 16 item 5): each option draws what it says, checked on the
// pixels, the masks and the truth.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "hdtrack/core/io/track_csv.h"
#include "test_support.h"
#include "walking_bvh.h"

namespace hdtrack {
namespace {

namespace fs = std::filesystem;
using test::WriteWalkingBvh;

constexpr int kFrames = 12;

// Renders the walk over black with flat colours, no noise, frames and masks as PNGs.
void Synth(const std::string& bvh, const test::TempDir& dir, const std::string& name, const std::string& extra,
           const std::string& background = "0,0,0") {
  const fs::path run = dir.path() / name;
  fs::create_directories(run);
  ASSERT_EQ(test::RunHdtrack("synth --mocap " + bvh + " --out " + (run / "video.mp4").string() + " --truth " +
                                 (run / "truth.csv").string() + " --view side --size 320x240 --background " + background +
                                 " --texture 0 --antialias 1 --frames " + std::to_string(kFrames) + " --masks " +
                                 (run / "masks").string() + " --png-frames " + (run / "frames").string() +
                                 " --background-out " + (run / "background.png").string() + " " + extra,
                             run / "log.txt"),
            0)
      << name;
}

cv::Mat Read(const test::TempDir& dir, const std::string& run, const std::string& folder, int frame) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d.png", frame);
  const cv::Mat image = cv::imread((dir.path() / run / folder / name).string(), cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(image.empty()) << run << "/" << folder << "/" << name;
  return image;
}

std::string Log(const test::TempDir& dir, const std::string& run) {
  std::ifstream in(dir.path() / run / "log.txt");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

cv::Mat NonBlack(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return grey > 0;
}

// The occluder stands in the empty scene (background-out), is drawn over the person in
// every frame, and the masks keep only the person's visible pixels.
TEST(SynthScenes, OccluderIsInTheSceneInFrontOfThePersonAndOutOfTheMasks) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, kFrames);
  Synth(bvh, dir, "plain", "");
  for (const char* kind : {"pillar", "table"}) {
    Synth(bvh, dir, kind, std::string("--occluder ") + kind);
    const cv::Mat background = cv::imread((dir.path() / kind / "background.png").string());
    const cv::Mat occluder = NonBlack(background);
    const int area = cv::countNonZero(occluder);
    EXPECT_GT(area, 1500) << kind;
    EXPECT_LT(area, 320 * 240 / 2) << kind;
    const cv::Rect box = cv::boundingRect(occluder);
    if (std::string(kind) == "pillar") {
      EXPECT_GT(box.height, 2 * box.width) << "a pillar is tall and narrow";
    } else {
      EXPECT_GT(box.width, box.height) << "a table is wide and low";
      EXPECT_GE(box.y + box.height, 200) << "a table stands on the floor, low in the image";
    }
    long hidden = 0;
    for (int k = 0; k < kFrames; ++k) {
      const cv::Mat full = Read(dir, "plain", "masks", k), visible = Read(dir, kind, "masks", k);
      const cv::Mat frame = Read(dir, kind, "frames", k);
      // The visible mask is the unoccluded mask minus the occluder, exactly.
      EXPECT_EQ(cv::countNonZero(visible != (full & ~occluder)), 0) << kind << " frame " << k;
      hidden += cv::countNonZero(full & occluder);
      // Over the occluder the frame is the empty scene's occluder, person or not.
      cv::Mat diff;
      cv::absdiff(frame, background, diff);
      cv::Mat grey;
      cv::cvtColor(diff, grey, cv::COLOR_BGR2GRAY);
      EXPECT_EQ(cv::countNonZero(grey & occluder), 0) << kind << " frame " << k;
    }
    EXPECT_GT(hidden, 500) << kind << ": the occluder should hide part of the walk";
    EXPECT_NE(Log(dir, kind).find("partly hidden in frames"), std::string::npos);
  }
}

// The step multiplies every pixel from its frame on; the drift goes linearly to its gain.
TEST(SynthScenes, LightingStepAndDriftScaleEveryPixel) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, kFrames);
  const std::string grey = "200,160,120";
  Synth(bvh, dir, "lit", "", grey);
  Synth(bvh, dir, "step", "--light-step 5,0.7", grey);
  Synth(bvh, dir, "drift", "--light-drift 0.5", grey);
  for (int k = 0; k < kFrames; ++k) {
    cv::Mat lit, step, drift;
    Read(dir, "lit", "frames", k).convertTo(lit, CV_32FC3);
    Read(dir, "step", "frames", k).convertTo(step, CV_32FC3);
    Read(dir, "drift", "frames", k).convertTo(drift, CV_32FC3);
    const double step_gain = k >= 5 ? 0.7 : 1.0, drift_gain = 1 - 0.5 * k / (kFrames - 1.0);
    // Rounded to whole grey levels: within 0.5 + rounding of the scaled value.
    EXPECT_LE(cv::norm(step, lit * step_gain, cv::NORM_INF), 0.51) << "frame " << k;
    EXPECT_LE(cv::norm(drift, lit * drift_gain, cv::NORM_INF), 0.51) << "frame " << k;
    // The person is still there: the masks do not change.
    EXPECT_EQ(cv::countNonZero(Read(dir, "step", "masks", k) != Read(dir, "lit", "masks", k)), 0);
  }
  // The clean background is the first frame's scene, lit as at frame 0 (R,G,B 200,160,120 is BGR 120,160,200).
  const cv::Mat background = cv::imread((dir.path() / "step" / "background.png").string());
  EXPECT_EQ(background.at<cv::Vec3b>(10, 10), cv::Vec3b(120, 160, 200));
}

// A second person crosses behind the first (hides nothing of the first; drawn where the
// first is not) or in front (the first person's mask loses the pixels it covers); the truth
// stays the first person's.
TEST(SynthScenes, SecondPersonCrossesBehindOrInFront) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, kFrames);
  Synth(bvh, dir, "one", "");
  Synth(bvh, dir, "behind", "--second-person " + bvh + " --second-depth 800");
  Synth(bvh, dir, "front", "--second-person " + bvh + " --second-depth -800");
  const std::vector<TrackRow> one = ReadTrackCsv(dir.path() / "one" / "truth.csv");
  const std::vector<TrackRow> behind = ReadTrackCsv(dir.path() / "behind" / "truth.csv");
  ASSERT_EQ(one.size(), behind.size());
  for (size_t k = 0; k < one.size(); ++k) EXPECT_EQ(*one[k].pose, *behind[k].pose);
  long second_pixels = 0, covered = 0;
  for (int k = 0; k < kFrames; ++k) {
    const cv::Mat mask = Read(dir, "one", "masks", k);
    EXPECT_EQ(cv::countNonZero(Read(dir, "behind", "masks", k) != mask), 0) << "frame " << k;
    // Behind: the first person's pixels are as they were; the second shows elsewhere.
    const cv::Mat lone = Read(dir, "one", "frames", k), both = Read(dir, "behind", "frames", k);
    cv::Mat diff;
    cv::absdiff(lone, both, diff);
    const cv::Mat changed = NonBlack(diff);
    EXPECT_EQ(cv::countNonZero(changed & mask), 0) << "frame " << k;
    second_pixels += cv::countNonZero(changed);
    // In front: the visible mask is the lone mask minus what the second person covers.
    const cv::Mat front = Read(dir, "front", "masks", k);
    EXPECT_EQ(cv::countNonZero(front & ~mask), 0) << "frame " << k;
    covered += cv::countNonZero(mask & ~front);
  }
  EXPECT_GT(second_pixels, 5000) << "the second person should be drawn";
  EXPECT_GT(covered, 200) << "the second person in front should cover part of the first";
}

// Standing still: frame FRAME's pose held N more frames, then the walk goes on.
TEST(SynthScenes, PauseHoldsThePoseThenWalksOn) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, kFrames);
  Synth(bvh, dir, "walk", "");
  Synth(bvh, dir, "pause", "--pause 4,6");
  const std::vector<TrackRow> walk = ReadTrackCsv(dir.path() / "walk" / "truth.csv");
  const std::vector<TrackRow> pause = ReadTrackCsv(dir.path() / "pause" / "truth.csv");
  ASSERT_EQ(pause.size(), walk.size() + 6);
  for (size_t k = 0; k < pause.size(); ++k) {
    const size_t source = k <= 4 ? k : (k <= 10 ? 4 : k - 6);
    EXPECT_EQ(*pause[k].pose, *walk[source].pose) << "frame " << k;
    EXPECT_EQ(pause[k].frame, static_cast<long>(k));
  }
  for (int k = 5; k <= 10; ++k)
    EXPECT_EQ(cv::countNonZero(Read(dir, "pause", "masks", k) != Read(dir, "walk", "masks", 4)), 0);
}

// Out of view: the frames show the empty scene, the masks are empty and the truth says
// no_person; the frames after are the plain walk's (it went on unseen).
TEST(SynthScenes, AwayShowsTheEmptySceneThenTheWalkWhereItHasGoneOn) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, kFrames);
  Synth(bvh, dir, "walk", "");
  Synth(bvh, dir, "away", "--away 3,4");
  const std::vector<TrackRow> walk = ReadTrackCsv(dir.path() / "walk" / "truth.csv");
  const std::vector<TrackRow> away = ReadTrackCsv(dir.path() / "away" / "truth.csv");
  ASSERT_EQ(away.size(), walk.size());
  const cv::Mat empty = cv::imread((dir.path() / "away" / "background.png").string());
  for (int k = 0; k < kFrames; ++k) {
    const bool out = k >= 3 && k < 7;
    EXPECT_EQ(away[k].status, out ? TrackStatus::NoPerson : TrackStatus::Ok) << "frame " << k;
    EXPECT_EQ(away[k].pose.has_value(), !out) << "frame " << k;
    if (!out) EXPECT_EQ(*away[k].pose, *walk[k].pose) << "frame " << k;
    const cv::Mat frame = Read(dir, "away", "frames", k), mask = Read(dir, "away", "masks", k);
    if (out) {
      EXPECT_EQ(cv::countNonZero(mask), 0) << "frame " << k;
      EXPECT_EQ(cv::norm(frame, empty, cv::NORM_INF), 0) << "frame " << k;
    } else {
      EXPECT_GT(cv::countNonZero(mask), 500) << "frame " << k;
      EXPECT_EQ(cv::countNonZero(mask != Read(dir, "walk", "masks", k)), 0) << "frame " << k;
    }
  }
  EXPECT_NE(Log(dir, "away").find("out of view in frames 3-6"), std::string::npos) << Log(dir, "away");
}

TEST(SynthScenes, BadSceneArgumentsAreErrors) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 5);
  const auto fails = [&](const std::string& extra, const std::string& says) {
    const fs::path log = dir.path() / "bad.txt";
    EXPECT_NE(test::RunHdtrack("synth --mocap " + bvh + " --out " + (dir / "v.mp4") + " --truth " + (dir / "t.csv") +
                                   " --view side --size 160x120 " + extra,
                               log),
              0)
        << extra;
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NE(text.str().find(says), std::string::npos) << extra << ": " << text.str();
  };
  fails("--occluder wall", "--occluder");
  fails("--light-step 3", "--light-step");
  fails("--light-step 3,-1", "--light-step");
  fails("--pause 9,3", "--pause");
  fails("--pause 2,0", "--pause");
  fails("--away 3,3", "--away");
  fails("--away 1,0", "--away");
  fails("--second-person " + bvh + " --second-start 100", "--second-start");
}

}  // namespace
}  // namespace hdtrack
