// The background estimated from the video itself (--background auto) and --bg-frames A:B.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/segmentation/background_estimate.h"
#include "hdtrack/segmentation/evaluation.h"
#include "hdtrack/segmentation/segmenter.h"
#include "seg_clip.h"
#include "test_support.h"
#include "walking_bvh.h"

namespace hdtrack {
namespace {

// Share of pixels whose largest channel difference between a and b is at most `tolerance`.
double ShareWithin(const cv::Mat& a, const cv::Mat& b, int tolerance) {
  cv::Mat difference, channels[3], largest;
  cv::absdiff(a, b, difference);
  cv::split(difference, channels);
  cv::max(channels[0], channels[1], largest);
  cv::max(largest, channels[2], largest);
  return static_cast<double>(cv::countNonZero(largest <= tolerance)) / static_cast<double>(largest.total());
}

TEST(BackgroundEstimate, WalkingFigureIsRemovedFromTheMedian) {
  std::mt19937 rng(5);
  const cv::Size size(200, 120);
  const cv::Mat background = test::TexturedBackground(size, 3);
  std::vector<cv::Mat> frames;
  // Every frame shows the figure; any one pixel is covered in well under half of them.
  for (int i = 0; i < 40; ++i)
    frames.push_back(test::MakeScene(background, rng, 2.0, true, true, {10 + 5 * i, 112}, 90).frame);
  const seg::BackgroundEstimate e = seg::EstimateBackground(frames);
  EXPECT_GT(ShareWithin(e.image, background, 3), 0.99);
  EXPECT_TRUE(e.trusted) << e.Summary();
  EXPECT_EQ(e.sample_frames.size(), 40u);
  // A plain median of all frames keeps the figure's shadow and limbs where they linger; the
  // masked re-estimate is no worse anywhere that matters.
  EXPECT_LT(e.mean_coverage, 0.2);
}

TEST(BackgroundEstimate, SomethingStandingStillForMostFramesIsNotTrusted) {
  std::mt19937 rng(6);
  const cv::Size size(200, 120);
  const cv::Mat background = test::TexturedBackground(size, 4);
  std::vector<cv::Mat> frames;
  // Standing at x = 150 for 24 of 40 frames, then walking away to the left.
  for (int i = 0; i < 40; ++i) {
    const int x = i < 24 ? 150 : 150 - 8 * (i - 23);
    frames.push_back(test::MakeScene(background, rng, 2.0, true, false, {x, 112}, 90).frame);
  }
  const seg::BackgroundEstimate e = seg::EstimateBackground(frames);
  EXPECT_FALSE(e.trusted) << e.Summary();
  EXPECT_GT(e.untrusted_pixels, 300);
  // The box is where the figure stood (x 150 +- 15, y 22..112).
  const cv::Rect stood(135, 22, 30, 90);
  EXPECT_GT((e.untrusted_box & stood).area(), stood.area() / 2) << e.untrusted_box;
  EXPECT_NE(e.Summary().find("NOT TRUSTED"), std::string::npos);
}

TEST(BackgroundEstimate, TooFewFramesIsAnError) {
  const cv::Mat frame(10, 10, CV_8UC3, cv::Scalar::all(50));
  EXPECT_THROW(seg::EstimateBackground(std::vector<cv::Mat>{frame, frame}), Error);
}

TEST(BackgroundEstimate, FrameSpecParsing) {
  const auto leading = seg::BackgroundSource::FromFrameSpec("25");
  EXPECT_EQ(leading.kind, seg::BackgroundSource::Kind::LeadingFrames);
  EXPECT_EQ(leading.frames, 25);
  const auto range = seg::BackgroundSource::FromFrameSpec("346:396");
  EXPECT_EQ(range.kind, seg::BackgroundSource::Kind::FrameRange);
  EXPECT_EQ(range.first, 346);
  EXPECT_EQ(range.last, 396);
  const auto open = seg::BackgroundSource::FromFrameSpec("12:");
  EXPECT_EQ(open.first, 12);
  EXPECT_EQ(open.last, -1);
  for (const char* bad : {"", "x", "1", "5:3", "5:5", "-2:4", "3:4:5", "a:9", "2.5"})
    EXPECT_THROW(seg::BackgroundSource::FromFrameSpec(bad), Error) << bad;
}

// A clip whose figure walks in frames 0..figure_frames-1 and is gone after; truth masks in DIR/truth.
std::string WriteClipEmptyAtTheEnd(const test::TempDir& dir, int frames, int figure_frames) {
  return test::WriteWalkClip(dir.path().string(), frames, 8, [&](int i) { return i < figure_frames; }, false);
}

double HorprasertF(const std::string& log_text) {
  std::istringstream lines(log_text);
  std::string line;
  double precision, recall, f = -1;
  while (std::getline(lines, line))
    if (std::sscanf(line.c_str(), "horprasert (cleaned) %lf %lf %lf", &precision, &recall, &f) == 3) return f;
  return -1;
}

TEST(BackgroundFrames, RangeOfFramesTrainsOnTheEmptyStretch) {
  test::TempDir dir;
  const std::string clip = WriteClipEmptyAtTheEnd(dir, 16, 10);
  const std::string truth = " --truth-masks '" + (dir / "truth") + "'";
  ASSERT_EQ(test::RunHdtrack("segment --video '" + clip + "' --bg-frames 10:15 --background-out '" + (dir / "bg.png") +
                                 "' --out '" + (dir / "range") + "'" + truth,
                             dir / "range.txt"),
            0)
      << test::ReadFile(dir / "range.txt");
  const double f_range = HorprasertF(test::ReadFile(dir / "range.txt"));
  EXPECT_GT(f_range, 0.85) << test::ReadFile(dir / "range.txt");
  // The written background is the empty scene's mean: like an empty frame of the clip as decoded
  // (MJPG blurs the fine texture), figure-free where the figure walked in frames 0-9.
  const cv::Mat written = cv::imread(dir / "bg.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(written.empty());
  VideoReader reader(clip);
  cv::Mat empty_frame;
  while (reader.FramesRead() < 13) ASSERT_TRUE(reader.Read(empty_frame));
  EXPECT_GT(ShareWithin(written, empty_frame, 10), 0.99);
  // The first frames show the figure: trained on them, the masks are much worse.
  ASSERT_EQ(test::RunHdtrack("segment --video '" + clip + "' --bg-frames 0:5 --out '" + (dir / "lead") + "'" + truth,
                             dir / "lead.txt"),
            0);
  EXPECT_LT(HorprasertF(test::ReadFile(dir / "lead.txt")), f_range - 0.1) << test::ReadFile(dir / "lead.txt");
  // Beyond the end, or backwards: errors naming the range.
  EXPECT_NE(test::RunHdtrack("segment --video '" + clip + "' --bg-frames 10:40 --out '" + (dir / "x") + "'",
                             dir / "end.txt"),
            0);
  EXPECT_NE(test::ReadFile(dir / "end.txt").find("10 to 40"), std::string::npos) << test::ReadFile(dir / "end.txt");
  EXPECT_NE(test::RunHdtrack("segment --video '" + clip + "' --bg-frames 9:3 --out '" + (dir / "x") + "'",
                             dir / "back.txt"),
            0);
  EXPECT_NE(test::ReadFile(dir / "back.txt").find("--bg-frames '9:3'"), std::string::npos) << test::ReadFile(dir / "back.txt");
}

// synth renders a walk with no empty frame and writes the true (clean) background; the
// estimate from the video must match it within 3 grey levels over 99 % of the pixels.
TEST(BackgroundAuto, SynthWalkWithoutAnEmptyFrame) {
  test::TempDir dir;
  const std::string bvh = test::WriteWalkingBvh(dir, 100);
  ASSERT_EQ(test::RunHdtrack("synth --mocap '" + bvh + "' --out '" + (dir / "walk.avi") + "' --truth '" +
                                 (dir / "truth.csv") + "' --view side --size 320x240 --noise 2 --background-out '" +
                                 (dir / "true.png") + "'",
                             dir / "synth.txt"),
            0)
      << test::ReadFile(dir / "synth.txt");
  std::string clip = dir / "walk.avi";
  ASSERT_EQ(test::RunHdtrack("segment --video '" + clip + "' --background auto --background-out '" +
                                 (dir / "auto.png") + "' --out '" + (dir / "masks") + "'",
                             dir / "segment.txt"),
            0)
      << test::ReadFile(dir / "segment.txt");
  const cv::Mat truth = cv::imread(dir / "true.png", cv::IMREAD_COLOR);
  const cv::Mat estimate = cv::imread(dir / "auto.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(truth.empty());
  ASSERT_EQ(estimate.size(), truth.size());
  // Every frame shows the figure (no empty frame to train on).
  for (const long frame : {0L, 50L, 99L}) {
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.png", static_cast<int>(frame));
    EXPECT_GT(cv::countNonZero(cv::imread(dir / "masks" + name, cv::IMREAD_GRAYSCALE)), 500) << name;
  }
  const double within3 = ShareWithin(estimate, truth, 3);
  std::printf("synth walk, no empty frame: %.2f %% of the pixels within 3 grey levels of the true background\n",
              100 * within3);
  EXPECT_GE(within3, 0.99);
  const nlohmann::json record = nlohmann::json::parse(test::ReadFile(dir / "auto.json"));
  EXPECT_TRUE(record.at("trusted").get<bool>()) << record.dump();
  EXPECT_GE(record.at("sample_frames").size(), 30u);
  EXPECT_EQ(record.at("sample_frames").back().get<long>() - record.at("sample_frames").front().get<long>() > 80, true);
}

TEST(BackgroundAuto, StandingStillWarnsAndIsRecorded) {
  test::TempDir dir;
  std::mt19937 rng(9);
  const cv::Size size(160, 120);
  const cv::Mat background = test::TexturedBackground(size, 4);
  VideoWriter writer(dir / "still.avi", 25, size);
  for (int i = 0; i < 30; ++i) {
    const int x = i < 18 ? 120 : 120 - 8 * (i - 17);
    writer.Write(test::MakeScene(background, rng, 2.0, true, false, {x, 112}, 90).frame);
  }
  writer.Close();
  ASSERT_EQ(test::RunHdtrack("segment --video '" + writer.FinalPath() + "' --background auto --background-out '" +
                                 (dir / "bg.png") + "' --out '" + (dir / "masks") + "'",
                             dir / "log.txt"),
            0);
  const std::string log = test::ReadFile(dir / "log.txt");
  EXPECT_NE(log.find("warning: "), std::string::npos) << log;
  EXPECT_NE(log.find("NOT TRUSTED"), std::string::npos) << log;
  const nlohmann::json record = nlohmann::json::parse(test::ReadFile(dir / "bg.json"));
  EXPECT_FALSE(record.at("trusted").get<bool>());
  EXPECT_GT(record.at("untrusted_pixels").get<long>(), 300);
}

// The sidewalk clip: the person is in frames 0-345 and stands near the left edge around
// frames 160-185; frames 346-396 are empty. The estimate from the whole clip against the
// median of the empty frames (docs/BENCHMARKS.md quotes the figures printed here).
TEST(BackgroundAuto, SidewalkClipAgainstItsEmptyFrames) {
  HDTRACK_REQUIRE_DATA("video/sidewalk/walk-side.mp4");
  const std::string clip = (test::SharedData() / "video/sidewalk/walk-side.mp4").string();
  const seg::BackgroundEstimate automatic = seg::EstimateBackground(clip);
  seg::BackgroundEstimateOptions empty_frames;
  empty_frames.first_frame = 346;
  empty_frames.last_frame = 396;
  empty_frames.iterations = 0;  // the plain median of the empty stretch
  const seg::BackgroundEstimate reference = seg::EstimateBackground(clip, empty_frames);
  const double within3 = ShareWithin(automatic.image, reference.image, 3);
  const double within6 = ShareWithin(automatic.image, reference.image, 6);
  const double within12 = ShareWithin(automatic.image, reference.image, 12);
  std::printf("sidewalk: %s\n  against the median of frames 346-396: %.2f %% within 3, %.2f %% within 6, %.2f %% "
              "within 12 grey levels\n",
              automatic.Summary().c_str(), 100 * within3, 100 * within6, 100 * within12);
  RecordProperty("within3_percent", std::to_string(100 * within3));
  // Compression noise and the tripod's drift (about 1.4 px) are left between the two; what the
  // person leaves behind would show as a cluster above 12 grey levels.
  EXPECT_GT(within12, 0.995);
  EXPECT_GT(within6, 0.98);
  EXPECT_TRUE(automatic.trusted) << automatic.Summary();
}

}  // namespace
}  // namespace hdtrack
