// hdtrack track in silhouette mode through the binary, on a synth video of a walk
// the model never saw: the model is trained on Bandai Namco dataset-2 walks, the
// video shows a dataset-1 walk in a style it never saw (happy).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/tracking/metrics.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/video.h"
#include "test_support.h"

namespace hdtrack {
namespace {

namespace fs = std::filesystem;

class TrackVideo : public ::testing::Test {
 protected:
  static constexpr const char* kDataset2 = "mocap/bandai-namco/dataset-2";
  static constexpr const char* kHeldOut = "mocap/bandai-namco/dataset-1/dataset-1_walk_happy_001.bvh";

  static void SetUpTestSuite() {
    const fs::path data = test::SharedData();
    if (!fs::exists(data / kDataset2) || !fs::exists(data / kHeldOut)) return;
    dir_ = new test::TempDir;
    std::string train = "-q train --out " + (*dir_ / "model.hdm") + " --mocap";
    for (const char* style : {"normal", "active", "feminine", "masculine", "youthful"})
      for (const char* take : {"001", "002"})
        train += " " + (data / kDataset2 / ("dataset-2_walk_" + std::string(style) + "_" + take + ".bvh")).string();
    ASSERT_EQ(test::RunHdtrack(train, *dir_ / "train.log"), 0) << test::ReadFile(*dir_ / "train.log");
    // 45 degrees between side and front, 2 s of the walk: the figure about 290 px tall.
    ASSERT_EQ(test::RunHdtrack("-q synth --mocap " + (data / kHeldOut).string() +
                                   " --view oblique:45 --size 640x480 --skip-frames 30 --frames 60 --noise 2 --clothes parts --out " +
                                   (*dir_ / "video.mp4") + " --truth " + (*dir_ / "truth.csv") + " --camera-out " +
                                   (*dir_ / "camera.yml") + " --background-out " + (*dir_ / "background.png"),
                               *dir_ / "synth.log"),
              0)
        << test::ReadFile(*dir_ / "synth.log");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    HDTRACK_REQUIRE_DATA(kDataset2);
    HDTRACK_REQUIRE_DATA(kHeldOut);
    ASSERT_NE(dir_, nullptr);
  }
  static std::string TrackArgs(const std::string& video, const std::string& out) {
    return "-q track --video " + video + " --camera " + (*dir_ / "camera.yml") + " --model " + (*dir_ / "model.hdm") +
           " --background " + (*dir_ / "background.png") + " --out " + out;
  }
  static test::TempDir* dir_;
};
test::TempDir* TrackVideo::dir_ = nullptr;

// The model's mean pose, scaled to the tracked figure's height and turned to its
// heading, at the tracked pelvis: what "tracking" without the observation gives.
std::vector<TrackRow> MeanPoseTrack(const HierarchicalModel& model, std::vector<TrackRow> rows) {
  const Pose mean = model.MeanPose();
  const double mean_height = mean.row(2).maxCoeff() - mean.row(2).minCoeff();
  for (TrackRow& row : rows) {
    if (!row.pose) continue;
    const double height = row.pose->row(2).maxCoeff() - row.pose->row(2).minCoeff();
    row.pose = PlacePose(mean * (height / mean_height), row.pose->col(J(Joint::Pelvis)), PoseHeading(*row.pose));
  }
  return rows;
}

// The track's record beside the CSV (track.csv -> track.json).
nlohmann::json TrackInfo(const std::string& csv) {
  return nlohmann::json::parse(test::ReadFile(fs::path(csv).replace_extension(".json").string()));
}

TEST_F(TrackVideo, HeldOutWalkBelowTheBoundWhichTheMeanPoseMisses) {
  const std::string out = *dir_ / "track.csv";
  ASSERT_EQ(test::RunHdtrack(TrackArgs(*dir_ / "video.mp4", out), *dir_ / "track.log"), 0) << test::ReadFile(*dir_ / "track.log");
  const std::vector<TrackRow> truth = ReadTrackCsv(*dir_ / "truth.csv"), estimate = ReadTrackCsv(out);
  ASSERT_EQ(estimate.size(), truth.size());
  const Evaluation tracked = Evaluate(truth, estimate, nullptr);
  EXPECT_GE(tracked.tracked_percent, 98);
  // Bound: this walk (model of 10 dataset-2 walks) measured 56-59 mm with binary
  // silhouettes, 52.8 mm with the colour-layout term; the 17 unseen oblique:45 segments
  // of scripts/style_accuracy.sh (full dataset-2 model) 28-104 mm, mean 52; the mean
  // pose gives 115 mm here. 70 mm leaves room for seed-to-seed spread.
  constexpr double kBoundMm = 70;
  std::printf("held-out walk, pelvis-aligned MPJPE: tracked %.1f mm\n", tracked.mpjpe_aligned_mm.mean);
  EXPECT_LT(tracked.mpjpe_aligned_mm.mean, kBoundMm);

  const Evaluation mean_pose = Evaluate(truth, MeanPoseTrack(LoadModel(*dir_ / "model.hdm"), estimate), nullptr);
  std::printf("held-out walk, pelvis-aligned MPJPE: mean pose %.1f mm\n", mean_pose.mpjpe_aligned_mm.mean);
  EXPECT_GT(mean_pose.mpjpe_aligned_mm.mean, kBoundMm);
  // A forward walk: never taken for walking backwards (the facing test, core/tracker.h).
  EXPECT_EQ(TrackInfo(out).at("frames_walking_backwards").get<long>(), 0);
}

// The held-out walk played backwards (its motion lines in reverse order): the person walks
// backwards, facing the other way from where they move, as on the real sidewalk clip. From
// the side, where the heading from the motion is 180 degrees off: the facing test turns the
// figure round early and the tracked heading stays the person's.
TEST_F(TrackVideo, ABackwardWalkIsTrackedFacingTheWayThePersonFaces) {
  const std::string text = test::ReadFile((test::SharedData() / kHeldOut).string());
  const auto frame_time = text.find("Frame Time:");
  ASSERT_NE(frame_time, std::string::npos);
  const auto motion_start = text.find('\n', frame_time) + 1;
  std::vector<std::string> lines;
  std::istringstream motion(text.substr(motion_start));
  for (std::string line; std::getline(motion, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  ASSERT_GT(lines.size(), 120u);
  std::ofstream backward(*dir_ / "backward.bvh");
  backward << text.substr(0, motion_start);
  for (auto line = lines.rbegin(); line != lines.rend(); ++line) backward << *line << "\n";
  backward.close();
  const std::string video = *dir_ / "backward.mp4", background = *dir_ / "backward.png";
  ASSERT_EQ(test::RunHdtrack("-q synth --mocap " + (*dir_ / "backward.bvh") +
                                 " --view side --size 640x480 --skip-frames 30 --frames 60 --noise 2 --out " + video +
                                 " --truth " + (*dir_ / "backward-truth.csv") + " --camera-out " +
                                 (*dir_ / "backward.yml") + " --background-out " + background,
                             *dir_ / "backward-synth.log"),
            0)
      << test::ReadFile(*dir_ / "backward-synth.log");
  const std::string out = *dir_ / "backward.csv", log = *dir_ / "backward.log";
  ASSERT_EQ(test::RunHdtrack("track --video " + video + " --camera " + (*dir_ / "backward.yml") + " --model " +
                                 (*dir_ / "model.hdm") + " --background " + background + " --out " + out,
                             log),
            0)
      << test::ReadFile(log);
  const std::vector<TrackRow> truth = ReadTrackCsv(*dir_ / "backward-truth.csv"), estimate = ReadTrackCsv(out);
  ASSERT_EQ(estimate.size(), truth.size());
  // The truth faces against its motion (a check of the test's own walk).
  const Eigen::Vector3d travel = truth.back().pose->col(J(Joint::Pelvis)) - truth.front().pose->col(J(Joint::Pelvis));
  const double motion_heading = std::atan2(travel.y(), travel.x());
  EXPECT_GT(std::abs(std::remainder(PoseHeading(*truth[30].pose) - motion_heading, 2 * std::numbers::pi)), std::numbers::pi / 2);
  int facing_right = 0, compared = 0;
  for (size_t f = 15; f < truth.size(); ++f) {
    if (!estimate[f].pose) continue;
    ++compared;
    facing_right += std::abs(std::remainder(PoseHeading(*estimate[f].pose) - PoseHeading(*truth[f].pose), 2 * std::numbers::pi)) <
                    std::numbers::pi / 2;
  }
  const long backwards = TrackInfo(out).at("frames_walking_backwards").get<long>();
  std::printf("backward walk: %d of %d frames from 15 on facing the person's way, %ld tracked as walking backwards\n",
              facing_right, compared, backwards);
  EXPECT_GE(compared, 40);
  EXPECT_GE(facing_right, compared - 2);
  EXPECT_GE(backwards, 40);
  EXPECT_NE(test::ReadFile(log).find("walks backwards"), std::string::npos) << test::ReadFile(log);
}

TEST_F(TrackVideo, SameSeedGivesAnIdenticalCsv) {
  const std::string args = " --max-frames 12 --particles 120 --seed 5";
  ASSERT_EQ(test::RunHdtrack(TrackArgs(*dir_ / "video.mp4", *dir_ / "a.csv") + args), 0);
  ASSERT_EQ(test::RunHdtrack(TrackArgs(*dir_ / "video.mp4", *dir_ / "b.csv") + args), 0);
  ASSERT_EQ(ReadTrackCsv(*dir_ / "a.csv").size(), 12u);
  EXPECT_EQ(test::ReadFile(*dir_ / "a.csv"), test::ReadFile(*dir_ / "b.csv"));
}

TEST_F(TrackVideo, TwentyEmptyFramesAreNoPersonRowsThenTrackingResumes) {
  // Frames 0-14 of the walk, 20 frames of the empty scene, then frames 15-44.
  const std::string gap_video = *dir_ / "gap.mp4";
  {
    VideoReader in(*dir_ / "video.mp4");
    const cv::Mat empty = cv::imread(*dir_ / "background.png");
    ASSERT_FALSE(empty.empty());
    VideoWriter out(gap_video, 30, empty.size());
    cv::Mat frame;
    for (int f = 0; f < 45 && in.Read(frame); ++f) {
      if (f == 15)
        for (int e = 0; e < 20; ++e) out.Write(empty);
      out.Write(frame);
    }
    out.Close();
  }
  const std::string out = *dir_ / "gap.csv";
  ASSERT_EQ(test::RunHdtrack(TrackArgs(gap_video, out), *dir_ / "gap.log"), 0) << test::ReadFile(*dir_ / "gap.log");
  const std::vector<TrackRow> rows = ReadTrackCsv(out);
  ASSERT_EQ(rows.size(), 65u);
  for (int f = 0; f < 15; ++f) EXPECT_EQ(rows[f].status, TrackStatus::Ok) << "frame " << f;
  for (int f = 15; f < 35; ++f) {
    EXPECT_EQ(rows[f].status, TrackStatus::NoPerson) << "frame " << f;
    EXPECT_FALSE(rows[f].pose.has_value()) << "frame " << f;
  }
  for (int f = 35; f < 65; ++f) EXPECT_EQ(rows[f].status, TrackStatus::Ok) << "frame " << f;
  // And the walk after the gap is tracked again
  const std::vector<TrackRow> truth = ReadTrackCsv(*dir_ / "truth.csv");
  std::vector<TrackRow> after_truth, after_estimate;
  for (int f = 35; f < 65; ++f) {
    after_truth.push_back(truth[f - 20]);
    after_estimate.push_back(rows[f]);
    after_estimate.back().frame = after_truth.back().frame;
  }
  // (better than the model's mean pose on the same frames: it starts afresh mid-walk)
  const double after = Evaluate(after_truth, after_estimate, nullptr).mpjpe_aligned_mm.mean;
  const double mean_pose =
      Evaluate(after_truth, MeanPoseTrack(LoadModel(*dir_ / "model.hdm"), after_estimate), nullptr).mpjpe_aligned_mm.mean;
  std::printf("after the gap: tracked %.1f mm, mean pose %.1f mm\n", after, mean_pose);
  EXPECT_LT(after, 0.9 * mean_pose);
}

// The walker enters after 1.5 s of the empty scene: the stature comes from the frames that
// show them, wherever they are. Bound: the readings of this walk (a stooping style reads
// low; docs/BENCHMARKS.md) came within 4 % of the capture's stature.
TEST_F(TrackVideo, AWalkerWhoEntersLateHasTheStatureEstimated) {
  const std::string late_video = *dir_ / "late.mp4";
  {
    VideoReader in(*dir_ / "video.mp4");
    const cv::Mat empty = cv::imread(*dir_ / "background.png");
    VideoWriter out(late_video, 30, empty.size());
    for (int e = 0; e < 45; ++e) out.Write(empty);
    cv::Mat frame;
    for (int f = 0; f < 30 && in.Read(frame); ++f) out.Write(frame);
    out.Close();
  }
  const std::string out = *dir_ / "late.csv";
  ASSERT_EQ(test::RunHdtrack(TrackArgs(late_video, out), *dir_ / "late.log"), 0) << test::ReadFile(*dir_ / "late.log");
  const std::vector<TrackRow> rows = ReadTrackCsv(out);
  ASSERT_EQ(rows.size(), 75u);
  for (int f = 45; f < 75; ++f) EXPECT_EQ(rows[f].status, TrackStatus::Ok) << "frame " << f;
  const nlohmann::json info = TrackInfo(out);
  EXPECT_EQ(info.at("stature_source"), "estimated");
  EXPECT_GE(info.at("stature_frames_used").get<int>(), 20);
  const double truth = LoadBvhClip((test::SharedData() / kHeldOut).string()).stature_mm;
  std::printf("late walker: stature %d mm from %d frames, capture %.0f mm\n", info.at("stature_mm").get<int>(),
              info.at("stature_frames_used").get<int>(), truth);
  EXPECT_NEAR(info.at("stature_mm").get<double>(), truth, 0.04 * truth);
}

// No frame shows the whole person (the head above the image): the run goes on with the
// default stature, says so, and records it.
TEST_F(TrackVideo, WithoutAFrameShowingTheWholePersonTheStatureFallsBack) {
  const std::string cut_video = *dir_ / "cut.mp4", cut_background = *dir_ / "cut.png";
  const cv::Mat empty = cv::imread(*dir_ / "background.png");
  const cv::Mat up = (cv::Mat_<double>(2, 3) << 1, 0, 0, 0, 1, -0.35 * empty.rows);  // shift every frame up
  auto shifted = [&](const cv::Mat& frame) {
    cv::Mat out;
    cv::warpAffine(frame, out, up, frame.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    return out;
  };
  cv::imwrite(cut_background, shifted(empty));
  {
    VideoReader in(*dir_ / "video.mp4");
    VideoWriter out(cut_video, 30, empty.size());
    cv::Mat frame;
    for (int f = 0; f < 20 && in.Read(frame); ++f) out.Write(shifted(frame));
    out.Close();
  }
  const std::string out = *dir_ / "cut.csv", log = *dir_ / "cut.log";
  const std::string args = "-q track --video " + cut_video + " --camera " + (*dir_ / "camera.yml") + " --model " +
                           (*dir_ / "model.hdm") + " --background " + cut_background + " --out " + out;
  ASSERT_EQ(test::RunHdtrack(args, log), 0) << test::ReadFile(log);
  EXPECT_NE(test::ReadFile(log).find("cannot estimate the stature"), std::string::npos) << test::ReadFile(log);
  EXPECT_EQ(ReadTrackCsv(out).size(), 20u);
  const nlohmann::json info = TrackInfo(out);
  EXPECT_EQ(info.at("stature_source"), "fallback");
  EXPECT_EQ(info.at("stature_mm"), 1700);
  EXPECT_TRUE(info.contains("stature_why_fallback"));
}

// From the side a walker and its mirror image (the other leg nearer) cast the same
// binary silhouette; which leg covers the other does differ, and the colour-layout
// term sees it when the legs differ in colour (`synth --clothes parts`).
// active_001 from frame 120 measured 96.6 mm with binary silhouettes (the wrong leg in
// front much of the time) and 33.2 mm with the colour term (this suite's ten-walk model;
// with the 30 walks of docs/BENCHMARKS.md 89.1 and 40.0); with the training poses scaled
// to one stature (body_build.h) 48.3 and 37.3 mm.
TEST_F(TrackVideo, FromTheSideTheColourLayoutTellsWhichLegIsNearer) {
  const fs::path walk = test::SharedData() / "mocap/bandai-namco/dataset-1/dataset-1_walk_active_001.bvh";
  if (!fs::exists(walk)) GTEST_SKIP() << walk << " not found";
  const std::string side = *dir_ / "side";
  ASSERT_EQ(test::RunHdtrack("-q synth --mocap " + walk.string() +
                                 " --view side --size 640x480 --skip-frames 120 --frames 60 --noise 2 --clothes parts --out " + side +
                                 ".mp4 --truth " + side + "-truth.csv --camera-out " + side + ".yml --background-out " +
                                 side + ".png",
                             side + "-synth.log"),
            0)
      << test::ReadFile(side + "-synth.log");
  auto track = [&](const std::string& extra) {
    const std::string out = side + "-track.csv";
    const std::string args = "-q track --video " + side + ".mp4 --camera " + side + ".yml --model " +
                             (*dir_ / "model.hdm") + " --background " + side + ".png --out " + out + " " + extra;
    EXPECT_EQ(test::RunHdtrack(args, side + "-track.log"), 0) << test::ReadFile(side + "-track.log");
    return Evaluate(ReadTrackCsv(side + "-truth.csv"), ReadTrackCsv(out), nullptr).mpjpe_aligned_mm.mean;
  };
  const double binary = track("--colour-weight 0"), coloured = track("");
  std::printf("side view, pelvis-aligned MPJPE: binary silhouettes %.1f mm, with the colour layout %.1f mm\n", binary,
              coloured);
  EXPECT_LT(coloured, 45);
  EXPECT_GT(binary, 1.2 * coloured);
}


// Each person's own shape (issue 12 item 2) on a person the model never saw: CMU 07_01 (a
// body and proportions of their own; this suite's model saw only Bandai Namco's one
// skeleton), drawn with `synth --body varied` (superquadrics, girth 1.11, not the scorer's
// cones) at 45 degrees, stature estimated. The shape is estimated from the read-ahead's 60
// frames, written beside the track, and reused with --shape.
TEST_F(TrackVideo, AnUnseenPersonsShapeIsEstimatedWrittenAndReused) {
  const fs::path walk = test::SharedData() / "mocap/cmu/07_01.bvh";
  if (!fs::exists(walk)) GTEST_SKIP() << walk << " not found";
  const std::string clip = *dir_ / "cmu07";
  ASSERT_EQ(test::RunHdtrack("-q synth --mocap " + walk.string() +
                                 " --view oblique:45 --size 640x480 --skip-frames 10 --frames 60 --noise 2 --body varied "
                                 "--seed 1 --out " + clip + ".mp4 --truth " + clip + "-truth.csv --camera-out " + clip +
                                 ".yml --background-out " + clip + ".png",
                             clip + "-synth.log"),
            0)
      << test::ReadFile(clip + "-synth.log");
  auto track = [&](const std::string& name, const std::string& extra) {
    const std::string out = clip + "-" + name + ".csv";
    const std::string args = "-q track --video " + clip + ".mp4 --camera " + clip + ".yml --model " +
                             (*dir_ / "model.hdm") + " --background " + clip + ".png --out " + out + " " + extra;
    EXPECT_EQ(test::RunHdtrack(args, clip + "-" + name + ".log"), 0) << test::ReadFile(clip + "-" + name + ".log");
    return out;
  };
  const std::vector<TrackRow> truth = ReadTrackCsv(clip + "-truth.csv");
  auto error = [&](const std::string& csv) { return Evaluate(truth, ReadTrackCsv(csv), nullptr).mpjpe_aligned_mm.mean; };

  const std::string estimated = track("shape", "--bvh " + clip + "-shape.bvh");
  const std::string off = track("off", "--shape-frames 0");
  const double with_shape = error(estimated), without = error(off);
  std::printf("CMU 07_01, varied body, oblique:45, pelvis-aligned MPJPE: shape estimated %.1f mm, off %.1f mm\n",
              with_shape, without);
  const nlohmann::json shape = nlohmann::json::parse(test::ReadFile(clip + "-shape.shape.json"));
  EXPECT_EQ(shape.at("source"), "estimated");
  EXPECT_GE(shape.at("frames_used").get<long>(), 40);
  // The varied body is heavier than the cones (girth 1.11, area 1.17 x the cones' at 45
  // degrees): the legs and the torso come out wider.
  EXPECT_GT(shape.at("factors").at("leg_width").get<double>(), 1.05);
  EXPECT_GT(shape.at("factors").at("torso_width").get<double>(), 1.0);
  EXPECT_EQ(nlohmann::json::parse(test::ReadFile(clip + "-off.shape.json")).at("source"), "model");
  // Bound (docs/BENCHMARKS.md, "Each person's own shape"): measured 60.8 mm with the shape
  // and 71.7 mm without on this clip (this suite's model; 59.1 and 82.2 mm with the
  // leave-one-subject-out model of the benchmark). 66 mm: the same clip tracked without the
  // shape estimate fails it.
  constexpr double kBoundMm = 66;
  EXPECT_LT(with_shape, kBoundMm);
  EXPECT_GT(without, kBoundMm);

  // The BVH has the person's bone lengths (centimetres): its thigh and forearm are the shape's.
  const Bvh bvh = ParseBvh(clip + "-shape.bvh");
  for (const char* joint : {"l_knee", "r_wrist", "l_ankle"}) {
    const int index = bvh.FindJoint(joint);
    ASSERT_GE(index, 0) << joint;
    EXPECT_NEAR(bvh.joints[index].offset.norm() * 10, shape.at("bones_mm").at(joint).get<double>(), 1.0) << joint;
  }

  // Reused: the rows' bones are the file's lengths (no smoothing), and the file says given.
  const std::string reused = track("reused", "--shape " + clip + "-shape.shape.json --smooth 0");
  const nlohmann::json again = nlohmann::json::parse(test::ReadFile(clip + "-reused.shape.json"));
  EXPECT_EQ(again.at("source"), "given");
  EXPECT_EQ(again.at("factors"), shape.at("factors"));
  const double thigh = again.at("bones_mm").at("l_knee").get<double>();
  for (const TrackRow& row : ReadTrackCsv(reused))
    if (row.pose) {
      ASSERT_NEAR((row.pose->col(J(Joint::LKnee)) - row.pose->col(J(Joint::LHip))).norm(), thigh, 0.1);
      ASSERT_NEAR((row.pose->col(J(Joint::RWrist)) - row.pose->col(J(Joint::RElbow))).norm(),
                  again.at("bones_mm").at("r_wrist").get<double>(), 0.1);
    }
}

}  // namespace
}  // namespace hdtrack
