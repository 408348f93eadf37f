// The tracking pipeline as a library (app/pipeline): each options struct's check names
// the field and the rule, every TrackerOptions field is settable by name, and a
// TrackSession gives the tracker's own rows, late by the smoothing lag, the read-ahead's
// frames all tracked, outputs written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/tracking/tracker_option_table.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/pipeline/track_outputs.h"
#include "hdtrack/pipeline/track_session.h"
#include "test_support.h"
#include "walk_poses.h"

namespace hdtrack {
namespace {

// The field named in IsValid's reason, for each bad value of each field.
struct BadValue {
  std::string field, text;
};

TEST(TrackerOptionsCheck, RejectsEachBadValueNamingTheField) {
  const std::vector<BadValue> bad = {
      {"particles", "1"},          {"part_samples", "0"},           {"part_local_scale", "-0.1"},
      {"refine_passes", "-1"},     {"c_spread", "0"},               {"c_target_ess", "0"},
      {"c_target_ess", "1.5"},     {"c_fixed", "-1"},               {"diffusion", "-0.1"},
      {"momentum", "-1"},          {"recovery_prior_floor", "1.1"}, {"start_iterations", "-1"},
      {"start_offset_sigma_mm", "-1"}, {"offset_sigma_mm", "-1"},   {"height_sigma_mm", "-1"},
      {"heading_sigma_rad", "-1"}, {"start_heading_sigma_rad", "-1"}, {"fixed_heading_rad", "inf"},
      {"heading_motion_min_mm", "-1"}, {"heading_window", "1"},     {"heading_reseed_rad", "-1"},
      {"heading_motion_pull", "2"}, {"placement_samples", "-1"},    {"polish_iterations", "-1"},
      {"polish_step", "0"},        {"stature_mm", "-5"},            {"stature_frames", "0"},
      {"default_stature_mm", "0"}, {"lost_confidence", "-0.5"},     {"lost_frames_to_restart", "0"},
      {"mode_kernel_sigmas", "0"},   {"facing_test_interval", "-1"}, {"facing_evidence_decay", "1.5"},
      {"facing_flip_evidence", "0"}, {"shape_frames", "-1"},        {"shape_frames", "1001"},
      {"shape_iterations", "0"},    {"shape_refine_iterations", "-1"},
  };
  for (const BadValue& value : bad) {
    TrackerOptions options;
    SetTrackerOption(options, value.field, value.text);
    std::string why;
    EXPECT_FALSE(options.IsValid(&why)) << value.field << "=" << value.text;
    EXPECT_NE(why.find("TrackerOptions::" + value.field + " "), std::string::npos) << why;
    EXPECT_NE(why.find("(got "), std::string::npos) << why;
    EXPECT_THROW(options.Check(), Error) << value.field;
  }
  std::string why;
  EXPECT_TRUE(TrackerOptions{}.IsValid(&why)) << why;
  EXPECT_TRUE(TrackerOptions{}.IsValid(nullptr));
}

TEST(TrackerOptionsCheck, TheTrackerRefusesBadOptionsNamingTheField) {
  ModelOptions model_options;
  model_options.clusters = 4;
  const HierarchicalModel model =
      HierarchicalModel::Train({{"walker", NormalisePoses(SynthesizeWalk(RandomGait(3), 60, 30))}}, model_options);
  TrackerOptions options;
  options.particles = 1;
  try {
    Tracker tracker(model, options);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "TrackerOptions::particles must be >= 2 (got 1)");
  }
}

TEST(TrackerOptionTable, EveryFieldRoundTripsByName) {
  TrackerOptions defaults;
  std::set<std::string_view> names;
  for (const TrackerOptionField& field : TrackerOptionFields()) {
    EXPECT_TRUE(names.insert(field.name).second) << field.name << " twice";
    TrackerOptions options;
    SetTrackerOption(options, field.name, TrackerOptionText(defaults, field));
    EXPECT_EQ(TrackerOptionText(options, field), TrackerOptionText(defaults, field)) << field.name;
  }
  // One entry per field of TrackerOptions (update the table with the struct).
  EXPECT_EQ(names.size(), 44u);
}

TEST(TrackerOptionTable, SetsValuesAndNamesTheFieldInErrors) {
  TrackerOptions options;
  SetTrackerOption(options, "particles", "120");
  SetTrackerOption(options, "levels", "root");
  SetTrackerOption(options, "ground_contact", "false");
  SetTrackerOption(options, "c_spread", "0.3");
  SetTrackerOption(options, "part_local", "1");
  SetTrackerOption(options, "seed", "7");
  EXPECT_EQ(options.particles, 120);
  EXPECT_EQ(options.levels, TrackLevels::Root);
  EXPECT_FALSE(options.ground_contact);
  EXPECT_DOUBLE_EQ(options.c_spread, 0.3);
  EXPECT_EQ(options.fitness_scale, FitnessScale::Spread);  // a scale's constant selects the scale
  EXPECT_EQ(options.part_sampling, PartSampling::AroundEstimate);
  EXPECT_EQ(options.seed, 7u);
  auto message = [&](const std::string& name, const std::string& text) {
    try {
      SetTrackerOption(options, name, text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("particles", "12.5"), "TrackerOptions::particles: expected an integer, got '12.5'");
  EXPECT_EQ(message("diffusion", "fast"), "TrackerOptions::diffusion: expected a number, got 'fast'");
  EXPECT_EQ(message("levels", "legs"), "TrackerOptions::levels: expected all|root, got 'legs'");
  EXPECT_EQ(message("hmm_drift", "yes"), "TrackerOptions::hmm_drift: expected 0, 1, false or true, got 'yes'");
  EXPECT_EQ(message("seed", "-1"), "TrackerOptions::seed: expected a non-negative integer, got '-1'");
  EXPECT_NE(message("particle", "1").find("TrackerOptions has no field 'particle' (fields: particles, levels"),
            std::string::npos);
}

TEST(PipelineOptionsCheck, RejectsEachBadValueNamingTheField) {
  auto reason = [](const auto& options) {
    std::string why;
    EXPECT_FALSE(options.IsValid(&why));
    return why;
  };
  auto session = [](auto change) {
    pipeline::SessionOptions options;
    change(options);
    return options;
  };
  EXPECT_EQ(reason(session([](auto& o) { o.smooth = -1; })), "SessionOptions::smooth must be in [0, kMaxSmoothLag = 10] (got -1)");
  EXPECT_EQ(reason(session([](auto& o) { o.smooth = 11; })), "SessionOptions::smooth must be in [0, kMaxSmoothLag = 10] (got 11)");
  EXPECT_EQ(reason(session([](auto& o) { o.fps = 0; })), "SessionOptions::fps must be finite and > 0 (got 0)");
  EXPECT_EQ(reason(session([](auto& o) { o.max_frames = -2; })), "SessionOptions::max_frames must be >= 0 (0 = all) (got -2)");
  EXPECT_EQ(reason(session([](auto& o) { o.tracker.particles = 0; })), "TrackerOptions::particles must be >= 2 (got 0)");
  EXPECT_EQ(reason(session([](auto& o) { o.read_ahead.heading_frames = 1; })),
            "ReadAheadOptions::heading_frames must be >= 2 (a direction needs two positions) (got 1)");
  EXPECT_EQ(reason(session([](auto& o) { o.read_ahead.stature_readings = 0; })),
            "ReadAheadOptions::stature_readings must be >= 1 (got 0)");
  EXPECT_EQ(reason(session([](auto& o) { o.read_ahead.max_frames = 0; })), "ReadAheadOptions::max_frames must be >= 1 (got 0)");
  EXPECT_EQ(reason(session([](auto& o) { o.read_ahead.heading_min_travel_mm = -1; })),
            "ReadAheadOptions::heading_min_travel_mm must be finite and >= 0 (got -1)");
  EXPECT_THROW(session([](auto& o) { o.fps = -1; }).Check(), Error);
  EXPECT_TRUE(pipeline::SessionOptions{}.IsValid(nullptr));

  auto silhouettes = [](auto change) {
    pipeline::SilhouetteOptions options;
    change(options);
    return options;
  };
  EXPECT_EQ(reason(silhouettes([](auto& o) { o.score_size = {4, 120}; })),
            "SilhouetteOptions::score_size must be at least 8x8 pixels (got 4x120)");
  EXPECT_EQ(reason(silhouettes([](auto& o) { o.threads = -1; })),
            "SilhouetteOptions::threads must be >= 0 (0 = one per hardware thread) (got -1)");
  EXPECT_EQ(reason(silhouettes([](auto& o) { o.colour_weight = -3; })),
            "SilhouetteOptions::colour_weight must be finite and >= 0 (got -3)");
  EXPECT_EQ(reason(silhouettes([](auto& o) { o.root_score_size = {80, 4}; })),
            "SilhouetteOptions::root_score_size must be 0x0 (= score_size) or at least 8x8 pixels (got 80x4)");
  EXPECT_EQ(reason(silhouettes([](auto& o) { o.chord_tolerance_px = 0; })),
            "SilhouetteOptions::chord_tolerance_px must be in (0, 2] scoring pixels (got 0)");
  EXPECT_EQ(reason(silhouettes([](auto& o) { o.chord_tolerance_px = 2.5; })),
            "SilhouetteOptions::chord_tolerance_px must be in (0, 2] scoring pixels (got 2.5)");
  EXPECT_TRUE(silhouettes([](auto& o) { o.root_score_size = {80, 60}; }).IsValid(nullptr));
  EXPECT_TRUE(pipeline::SilhouetteOptions{}.IsValid(nullptr));
}

// A walker the model never saw, as exact landmarks in a parallel side view.
class LandmarkSession : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<TrainingClip> clips;
    for (int person = 0; person < 4; ++person)
      clips.push_back({"walker " + std::to_string(person), NormalisePoses(SynthesizeWalk(RandomGait(100 + person), 60, 30))});
    ModelOptions model_options;
    model_options.clusters = 8;
    model_ = new HierarchicalModel(HierarchicalModel::Train(clips, model_options));
    GaitParams unseen = RandomGait(7);
    walk_ = SynthesizeWalk(unseen, 24, 30);
  }
  static void TearDownTestSuite() { delete model_; }

  static ImageProjection Side() { return ImageProjection::Parallel(ParallelView::Side, 0.1, {320, 400}); }
  static pipeline::FrameInput Frame(int f) {
    Landmarks2d uv;
    Side().ProjectPose(walk_[f], uv);
    return {.index = f, .time_s = f / 30.0, .image = cv::Mat(), .landmarks = uv};
  }
  static pipeline::SessionOptions Options() {
    pipeline::SessionOptions options;
    options.tracker.particles = 60;
    options.tracker.seed = 5;
    options.read_ahead.enabled = false;
    options.smooth = 0;
    return options;
  }
  static HierarchicalModel* model_;
  static PoseSequence walk_;
};
HierarchicalModel* LandmarkSession::model_ = nullptr;
PoseSequence LandmarkSession::walk_;

TEST_F(LandmarkSession, EachFrameReturnsTheTrackersOwnRow) {
  pipeline::TrackSession session(*model_, std::make_unique<pipeline::LandmarkObserver>(Side()), Options());
  Tracker tracker(*model_, Options().tracker);  // the same steps by hand
  LandmarkScorer scorer(Side());
  for (int f = 0; f < static_cast<int>(walk_.size()); ++f) {
    const pipeline::FrameInput frame = Frame(f);
    const auto rows = session.Push(frame);
    ASSERT_EQ(rows.size(), 1u) << f;
    scorer.SetLandmarks(*frame.landmarks);
    FrameObservation observation = LandmarkObservation(scorer, *frame.landmarks, tracker.StatureMm());
    observation.stature_mm = scorer.FigureHeightPx() / Side().PxPerMm() / tracker.LandmarkHeightPerStature();
    const TrackerFrame expected = tracker.Step(observation, scorer);
    EXPECT_EQ(rows[0].frame, f);
    EXPECT_DOUBLE_EQ(rows[0].time_s, f / 30.0);
    EXPECT_EQ(rows[0].status, expected.status) << f;
    ASSERT_EQ(rows[0].pose.has_value(), expected.pose.has_value()) << f;
    if (expected.pose) EXPECT_EQ(*rows[0].pose, *expected.pose) << f;
  }
  EXPECT_TRUE(session.Finish().empty());
  EXPECT_EQ(session.Counts().rows, static_cast<long>(walk_.size()));
  EXPECT_EQ(session.Counts().ok + session.Counts().lost + session.Counts().no_person, session.Counts().rows);
  EXPECT_FALSE(session.Stature());  // landmarks: the tracker estimates it
}

TEST_F(LandmarkSession, ReadAheadAndSmoothingHoldRowsAndFinishReturnsThem) {
  pipeline::SessionOptions options = Options();
  options.read_ahead.enabled = true;
  options.read_ahead.heading_frames = 10;
  options.smooth = 2;
  test::TempDir dir;
  pipeline::TrackSession session(*model_, std::make_unique<pipeline::LandmarkObserver>(Side()), options);
  session.AddOutput(std::make_unique<pipeline::CsvOutput>(dir / "track.csv"));
  std::vector<long> frames;
  for (int f = 0; f < static_cast<int>(walk_.size()); ++f) {
    const auto rows = session.Push(Frame(f));
    // Frames 0-9 are held by the read-ahead; the 11th ends it and 11 frames are tracked,
    // rows coming out 2 frames late.
    if (f < 10) EXPECT_TRUE(rows.empty()) << f;
    if (f == 10) EXPECT_EQ(rows.size(), 9u);
    if (f > 10) EXPECT_EQ(rows.size(), 1u) << f;
    for (const TrackRow& row : rows) frames.push_back(row.frame);
  }
  EXPECT_EQ(session.FramesReadAhead(), 11);
  for (const TrackRow& row : session.Finish()) frames.push_back(row.frame);
  ASSERT_EQ(frames.size(), walk_.size());
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i], static_cast<long>(i));
  EXPECT_EQ(ReadTrackCsv(dir / "track.csv").size(), walk_.size());
  EXPECT_FALSE(std::filesystem::exists(PartialPath(dir / "track.csv")));
}

TEST_F(LandmarkSession, TheReadAheadHoldsAtMostMaxHeldMbOfImages) {
  pipeline::SessionOptions options = Options();
  options.read_ahead.enabled = true;
  options.read_ahead.max_held_mb = 5;  // a frame of 1024x1024 BGR is 3 MB: the second passes the limit
  pipeline::TrackSession session(*model_, std::make_unique<pipeline::LandmarkObserver>(Side()), options);
  pipeline::FrameInput frame = Frame(0);
  frame.image = cv::Mat(1024, 1024, CV_8UC3, cv::Scalar(30, 30, 30));
  EXPECT_TRUE(session.Push(frame).empty());
  frame = Frame(1);
  frame.image = cv::Mat(1024, 1024, CV_8UC3, cv::Scalar(30, 30, 30));
  EXPECT_EQ(session.Push(frame).size(), 2u);  // 6 MB held: the read-ahead ends, both tracked
  EXPECT_EQ(session.FramesReadAhead(), 2);
  std::string why;
  options.read_ahead.max_held_mb = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "ReadAheadOptions::max_held_mb must be > 0 (got 0)");
}

TEST_F(LandmarkSession, MaxFramesStopsTrackingAndTheStopCheckEndsIt) {
  pipeline::SessionOptions options = Options();
  options.max_frames = 5;
  pipeline::TrackSession session(*model_, std::make_unique<pipeline::LandmarkObserver>(Side()), options);
  int pushed = 0;
  while (session.WantsFrames() && pushed < static_cast<int>(walk_.size())) session.Push(Frame(pushed++));
  EXPECT_EQ(pushed, 5);
  EXPECT_EQ(session.Counts().frames_in, 5);

  pipeline::TrackSession stopped(*model_, std::make_unique<pipeline::LandmarkObserver>(Side()), Options());
  int calls = 0;
  stopped.SetStopCheck([&] { return ++calls > 3; });
  for (int f = 0; f < 6; ++f) stopped.Push(Frame(f));
  EXPECT_EQ(stopped.Counts().frames_in, 3);
  EXPECT_TRUE(stopped.Stopped());
  EXPECT_FALSE(stopped.WantsFrames());
}

TEST_F(LandmarkSession, BadInputIsAnErrorNamingTheFrameOrTheField) {
  Camera camera;  // any perspective camera: the check comes before it is used
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 500;
  camera.cx = 320;
  camera.cy = 240;
  try {
    pipeline::TrackSession session(*model_,
                                   std::make_unique<pipeline::LandmarkObserver>(ImageProjection::Perspective(camera)),
                                   Options());
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("TrackerOptions::stature_mm"), std::string::npos) << e.what();
  }
  pipeline::TrackSession session(*model_, std::make_unique<pipeline::LandmarkObserver>(Side()), Options());
  pipeline::FrameInput frame = Frame(0);
  frame.landmarks.reset();
  try {
    session.Push(frame);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "frame 0: expected 2D landmarks, got none");
  }
}

// The overlay is drawn and encoded on its own thread: every frame comes out, in order,
// of the frame's size plus the side panel, and an error there comes back from Close.
TEST(OverlayOutput, WritesEveryFrameInOrderFromItsThread) {
  const test::TempDir dir;
  const std::string path = dir / "overlay.mp4";
  const ImageProjection side = ImageProjection::Parallel(ParallelView::Side, 0.1, {80, 110});
  constexpr int kFrames = 12;
  {
    pipeline::OverlayOutput overlay(path);
    overlay.Begin({.fps = 25, .stature_mm = 1700, .projection = &side, .camera = nullptr});
    for (int f = 0; f < kFrames; ++f) {
      TrackRow row;
      row.frame = f;
      row.status = f % 3 == 0 ? TrackStatus::NoPerson : TrackStatus::Ok;
      if (row.status == TrackStatus::Ok) row.pose = test::WalkingPose(f / 25.0);
      // Frame f is grey level 20 f (the label and skeleton stay in the top rows and the middle).
      overlay.Write(row, cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(20 * f)));
    }
    overlay.Close();
  }
  VideoReader video(path);
  cv::Mat frame;
  int frames = 0;
  while (video.Read(frame)) {
    EXPECT_EQ(frame.cols, 160 + 120 * 3 / 4);
    EXPECT_EQ(frame.rows, 120);
    const cv::Scalar corner = cv::mean(frame(cv::Rect(2, 100, 20, 18)));  // bottom left: the frame's own grey
    EXPECT_NEAR(corner[1], 20 * frames, 12) << "frame " << frames;
    ++frames;
  }
  EXPECT_EQ(frames, kFrames);
}

TEST(OverlayOutput, AnErrorOnItsThreadComesBackFromClose) {
  const ImageProjection side = ImageProjection::Parallel(ParallelView::Side, 0.1, {80, 110});
  const test::TempDir dir;
  pipeline::OverlayOutput overlay(dir / "no-such-folder/overlay.mp4");
  overlay.Begin({.fps = 25, .stature_mm = 1700, .projection = &side, .camera = nullptr});
  TrackRow row;
  row.status = TrackStatus::NoPerson;
  // The writer fails on the thread with the first frame; Write may see it already, Close must.
  bool thrown = false;
  try {
    for (int f = 0; f < 8; ++f) overlay.Write(row, cv::Mat(120, 160, CV_8UC3, cv::Scalar::all(90)));
  } catch (const Error&) {
    thrown = true;
  }
  if (!thrown) EXPECT_THROW(overlay.Close(), Error);
}

}  // namespace
}  // namespace hdtrack
