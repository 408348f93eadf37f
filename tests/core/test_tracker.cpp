// The tracker in 2D-landmark mode (paper section 4): it needs no renderer, so
// the condensation, HMM guidance and hierarchical refinement are tested here.
#include <gtest/gtest.h>

#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/tracking/landmark_scorer.h"
#include "hdtrack/core/tracking/metrics.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/tracking/tracker.h"
#include "test_support.h"

namespace hdtrack {
namespace {

// The paper's section 4.1 set-up: a parallel side view, figure 160 px tall.
ImageProjection SideView160(const PoseSequence& poses) {
  double height = 0;
  for (const Pose& p : poses) height += p.row(2).maxCoeff() - p.row(2).minCoeff();
  height /= static_cast<double>(poses.size());
  return ImageProjection::Parallel(ParallelView::Side, 160.0 / height, {320, 400});
}

struct LandmarkRun {
  Evaluation evaluation;
  std::vector<TrackerFrame> frames;
};

// Tracks exact parallel-projected landmarks of `poses`; frames in [gap_begin,
// gap_end) have no landmarks at all.
LandmarkRun TrackLandmarks(const HierarchicalModel& model, const PoseSequence& poses, double stature_mm,
                           TrackerOptions options, int gap_begin = -1, int gap_end = -1) {
  const ImageProjection projection = SideView160(poses);
  LandmarkScorer scorer(projection);
  options.stature_mm = stature_mm;
  Tracker tracker(model, options);
  std::vector<TrackRow> truth, estimate;
  LandmarkRun run;
  for (int f = 0; f < static_cast<int>(poses.size()); ++f) {
    Landmarks2d landmarks;
    projection.ProjectPose(poses[f], landmarks);
    if (f >= gap_begin && f < gap_end) landmarks.setConstant(NAN);
    scorer.SetLandmarks(landmarks);
    const TrackerFrame frame = tracker.Step(LandmarkObservation(scorer, landmarks, stature_mm), scorer);
    run.frames.push_back(frame);
    const bool gap = f >= gap_begin && f < gap_end;
    truth.push_back({f, f / 30.0, gap ? TrackStatus::NoPerson : TrackStatus::Ok, 1.0,
                     gap ? std::nullopt : std::optional<Pose>(poses[f])});
    estimate.push_back({f, f / 30.0, frame.status, frame.confidence, frame.pose});
  }
  run.evaluation = Evaluate(truth, estimate, &projection);
  return run;
}

PoseSequence Head(const PoseSequence& poses, int frames) {
  return PoseSequence(poses.begin(), poses.begin() + std::min<size_t>(frames, poses.size()));
}

TEST(LandmarkScorer, SumsEuclideanDistancesOverGivenLandmarks) {
  const ImageProjection side = ImageProjection::Parallel(ParallelView::Side, 0.5, {100, 200});
  LandmarkScorer scorer(side);
  const Pose pose = WalkPose(GaitParams{}, 0.3);
  Landmarks2d landmarks;
  side.ProjectPose(pose, landmarks);
  landmarks(0, J(Joint::Head)) += 3;  // 3 px right
  landmarks(1, J(Joint::LKnee)) -= 4;  // 4 px up
  landmarks.col(J(Joint::RWrist)).setConstant(NAN);  // missing: not counted
  scorer.SetLandmarks(landmarks);
  EXPECT_EQ(scorer.LandmarkCount(), 17);
  Pose moved = pose;
  moved.col(J(Joint::RWrist)) += Eigen::Vector3d(500, 0, 0);
  std::vector<Pose> candidates = {pose, moved};
  std::vector<double> costs(2);
  scorer.Score(candidates, costs);
  EXPECT_NEAR(costs[0], 7.0, 1e-9);
  EXPECT_NEAR(costs[1], 7.0, 1e-9);
  // Moving the whole pose 10 mm up moves every landmark 5 px.
  candidates[0] = pose.colwise() + Eigen::Vector3d(0, 0, 10);
  scorer.Score(candidates, costs);
  EXPECT_GT(costs[0], 17 * 5.0 - 7.0 - 1e-9);

  const FrameObservation observation = LandmarkObservation(scorer, landmarks, 1750);
  ASSERT_TRUE(observation.origin_mm);
  EXPECT_NEAR(observation.origin_mm->x(), pose(0, J(Joint::Pelvis)), 1e-9);
  EXPECT_NEAR(observation.origin_mm->z(), pose(2, J(Joint::Pelvis)), 1e-9);
  EXPECT_FALSE(observation.origin_has_depth);
}

TEST(LandmarkScorer, PerspectiveOriginStandsOnTheGround) {
  Eigen::Matrix3d rotation;
  rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // looking along +y, z up
  const Camera camera = Camera::Pinhole(640, 480, 700, 700, 320, 240, rotation, Eigen::Vector3d(0, 900, 5000));
  const ImageProjection projection = ImageProjection::Perspective(camera);
  GaitParams gait;
  gait.start_x_mm = 300;
  const Pose pose = WalkPose(gait, 0.0);
  Landmarks2d landmarks;
  projection.ProjectPose(pose, landmarks);
  const auto origin = OriginFromLandmarks(landmarks, projection, gait.stature_mm);
  ASSERT_TRUE(origin);
  // Within a foot's length of the pelvis on the ground, at pelvis height.
  EXPECT_NEAR(origin->x(), pose(0, J(Joint::Pelvis)), 250);
  EXPECT_NEAR(origin->y(), pose(1, J(Joint::Pelvis)), 250);
  EXPECT_NEAR(origin->z(), 0.53 * gait.stature_mm, 1e-9);
}

// A model of procedural walkers (core/model/gait.h): runs without the shared data.
class ProceduralWalkers : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<TrainingClip> clips;
    for (int person = 0; person < 6; ++person) {
      GaitParams gait = RandomGait(100 + person);
      clips.push_back({"walker " + std::to_string(person), NormalisePoses(SynthesizeWalk(gait, 80, 30))});
    }
    ModelOptions options;
    options.clusters = 12;
    options.root_energy = 0.95;
    options.part_energy = 0.99;
    model_ = new HierarchicalModel(HierarchicalModel::Train(clips, options));
  }
  static void TearDownTestSuite() { delete model_; }
  static HierarchicalModel* model_;
};
HierarchicalModel* ProceduralWalkers::model_ = nullptr;

constexpr double kUnseenStatureMm = 1700;
// A procedural walker none of the training walkers is, 1.70 m tall.
PoseSequence UnseenWalk(int frames) {
  GaitParams gait = RandomGait(7);
  gait.stature_mm = kUnseenStatureMm;
  return SynthesizeWalk(gait, frames, 30);
}

TEST_F(ProceduralWalkers, TracksAnUnseenWalkerBetterThanTheMeanPose) {
  const PoseSequence walk = UnseenWalk(60);
  TrackerOptions options;
  options.particles = 120;
  const LandmarkRun run = TrackLandmarks(*model_, walk, kUnseenStatureMm, options);
  EXPECT_DOUBLE_EQ(run.evaluation.tracked_percent, 100);
  // The model's mean pose placed on the true pelvis is what tracking must beat.
  std::vector<TrackRow> truth, mean_pose;
  Pose mean = model_->MeanPose();
  for (int f = 0; f < 60; ++f) {
    truth.push_back({f, 0, TrackStatus::Ok, 1.0, walk[f]});
    const Pose placed = PlacePose(mean, walk[f].col(J(Joint::Pelvis)), PoseHeading(walk[f]));
    mean_pose.push_back({f, 0, TrackStatus::Ok, 1.0, placed});
  }
  const ImageProjection projection = SideView160(walk);
  const double mean_pose_px = Evaluate(truth, mean_pose, &projection).error_px.mean;
  std::printf("unseen procedural walker: %.2f px (%.2f %%), mean pose %.2f px\n", run.evaluation.error_px.mean,
              run.evaluation.error_percent_of_height, mean_pose_px);
  EXPECT_LT(run.evaluation.error_px.mean, 0.35 * mean_pose_px)
      << "tracked " << run.evaluation.error_px.mean << " px, mean pose " << mean_pose_px << " px";
  EXPECT_LT(run.evaluation.error_percent_of_height, 2.0);
}

// Fewer part samples than a part's pattern-search batch (2 dims + 1): the sample
// buffers are sized for the larger, and the refinement must weigh only its own samples
// (reading past them fails Eigen's size assertion in a debug build, checked; in release it
// mixed stale columns into the estimate, which this test does not see).
TEST_F(ProceduralWalkers, FewPartSamplesStillTrack) {
  const PoseSequence walk = UnseenWalk(40);
  TrackerOptions options;
  options.particles = 120;
  options.part_samples = 2;
  const LandmarkRun run = TrackLandmarks(*model_, walk, kUnseenStatureMm, options);
  EXPECT_DOUBLE_EQ(run.evaluation.tracked_percent, 100);
  for (const TrackerFrame& frame : run.frames) ASSERT_TRUE(frame.pose && frame.pose->allFinite());
  EXPECT_LT(run.evaluation.error_percent_of_height, 2.5);
}

TEST_F(ProceduralWalkers, SameSeedSameTrackOtherSeedOtherTrack) {
  const GaitParams gait = RandomGait(8);
  const PoseSequence walk = SynthesizeWalk(gait, 25, 30);
  TrackerOptions options;
  options.particles = 60;
  options.seed = 5;
  const LandmarkRun a = TrackLandmarks(*model_, walk, gait.stature_mm, options);
  const LandmarkRun b = TrackLandmarks(*model_, walk, gait.stature_mm, options);
  options.seed = 6;
  const LandmarkRun c = TrackLandmarks(*model_, walk, gait.stature_mm, options);
  double differs = 0;
  for (size_t f = 0; f < walk.size(); ++f) {
    ASSERT_TRUE(a.frames[f].pose && b.frames[f].pose && c.frames[f].pose);
    EXPECT_EQ(*a.frames[f].pose, *b.frames[f].pose) << "frame " << f;  // bit for bit
    differs = std::max(differs, (*a.frames[f].pose - *c.frames[f].pose).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(differs, 1e-6);
}

TEST_F(ProceduralWalkers, NoPersonFramesThenTrackingResumes) {
  const GaitParams gait = RandomGait(9);
  const PoseSequence walk = SynthesizeWalk(gait, 70, 30);
  TrackerOptions options;
  options.particles = 80;
  const LandmarkRun run = TrackLandmarks(*model_, walk, gait.stature_mm, options, 25, 45);
  for (int f = 0; f < 70; ++f) {
    const TrackerFrame& frame = run.frames[f];
    if (f >= 25 && f < 45) {
      EXPECT_EQ(frame.status, TrackStatus::NoPerson) << f;
      EXPECT_FALSE(frame.pose.has_value()) << f;
    } else {
      EXPECT_EQ(frame.status, TrackStatus::Ok) << f;
    }
  }
  EXPECT_TRUE(run.frames[45].info.started);  // re-initialised when the person is back
  // And tracked well again straight away.
  EXPECT_LT(run.evaluation.frames[46].error_px, 0.05 * run.evaluation.frames[46].figure_height_px);
}

TEST_F(ProceduralWalkers, HeadingFollowsTheWalkingDirectionInPerspective) {
  // A walker heading 40 degrees off the image plane, seen by a perspective camera:
  // the heading starts unknown and must be found (motion of the origin cue, particles).
  GaitParams gait = RandomGait(10);
  gait.heading_rad = 40 * M_PI / 180;
  gait.start_x_mm = -800;
  const PoseSequence walk = SynthesizeWalk(gait, 50, 30);
  Eigen::Matrix3d rotation;
  rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const Camera camera = Camera::Pinhole(640, 480, 600, 600, 320, 240, rotation, Eigen::Vector3d(0, 900, 6000));
  LandmarkScorer scorer(ImageProjection::Perspective(camera));
  TrackerOptions options;
  options.particles = 120;
  options.stature_mm = gait.stature_mm;
  Tracker tracker(*model_, options);
  double heading_error = 0;
  int counted = 0;
  for (int f = 0; f < 50; ++f) {
    Landmarks2d landmarks;
    scorer.Projection().ProjectPose(walk[f], landmarks);
    scorer.SetLandmarks(landmarks);
    const TrackerFrame frame = tracker.Step(LandmarkObservation(scorer, landmarks, gait.stature_mm), scorer);
    ASSERT_EQ(frame.status, TrackStatus::Ok) << f;
    if (f >= 20) {
      heading_error += std::abs(std::remainder(frame.heading - PoseHeading(walk[f]), 2 * M_PI));
      ++counted;
    }
  }
  // Measured 9.2 degrees (under 8 without the recovery samples' HMM prior, which slows
  // the correction of a wrong start but keeps silhouettes from swapping legs).
  EXPECT_LT(heading_error / counted, 11 * M_PI / 180) << heading_error / counted * 180 / M_PI << " degrees";
  EXPECT_TRUE(tracker.MotionHeading());
}

// Real motion capture: train on a few Bandai Namco dataset-2 walks.
class BandaiModel : public ::testing::Test {
 protected:
  static constexpr const char* kDataset2 = "mocap/bandai-namco/dataset-2";
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(test::SharedData() / kDataset2)) return;
    std::vector<TrainingClip> clips;
    MocapOptions import;
    import.target_fps = 30;
    for (const char* style : {"normal", "active", "feminine", "masculine"}) {
      const std::string file = (test::SharedData() / kDataset2 / ("dataset-2_walk_" + std::string(style) + "_001.bvh")).string();
      clips.push_back({file, NormalisePoses(LoadBvhClip(file, import).poses)});
    }
    ModelOptions options;
    options.clusters = 20;
    options.root_energy = 0.95;
    options.part_energy = 0.99;
    model_ = new HierarchicalModel(HierarchicalModel::Train(clips, options));
  }
  static void TearDownTestSuite() { delete model_; }
  static HierarchicalModel* model_;
};
HierarchicalModel* BandaiModel::model_ = nullptr;

TEST_F(BandaiModel, ExactLandmarksOfATrainingClipBelowOnePercent) {
  HDTRACK_REQUIRE_DATA(kDataset2);
  MocapOptions import;
  import.target_fps = 30;
  const MocapClip clip = LoadBvhClip((test::SharedData() / kDataset2 / "dataset-2_walk_normal_001.bvh").string(), import);
  TrackerOptions options;
  options.refine_passes = 3;
  const LandmarkRun run = TrackLandmarks(*model_, Head(clip.poses, 90), clip.stature_mm, options);
  EXPECT_DOUBLE_EQ(run.evaluation.tracked_percent, 100);
  std::printf("training clip: %.2f px = %.2f %% of figure height\n", run.evaluation.error_px.mean,
              run.evaluation.error_percent_of_height);
  EXPECT_LT(run.evaluation.error_percent_of_height, 1.0)
      << run.evaluation.error_px.mean << " px of " << run.evaluation.figure_height_px.mean << " px";
  // The hierarchy beats the root alone (paper section 4).
  options.levels = TrackLevels::Root;
  const LandmarkRun root = TrackLandmarks(*model_, Head(clip.poses, 90), clip.stature_mm, options);
  std::printf("root only: %.2f px\n", root.evaluation.error_px.mean);
  EXPECT_LT(run.evaluation.error_px.mean, 0.85 * root.evaluation.error_px.mean);
}

TEST_F(BandaiModel, HeldOutDataset1Walk) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco/dataset-1");
  MocapOptions import;
  import.target_fps = 30;
  const MocapClip clip = LoadBvhClip(
      (test::SharedData() / "mocap/bandai-namco/dataset-1/dataset-1_walk_normal_001.bvh").string(), import);
  const LandmarkRun run = TrackLandmarks(*model_, Head(clip.poses, 90), clip.stature_mm, TrackerOptions{});
  EXPECT_DOUBLE_EQ(run.evaluation.tracked_percent, 100);
  std::printf("held-out dataset-1 walk: %.2f %% of figure height\n", run.evaluation.error_percent_of_height);
  // Measured 1.2 % with this four-walk model (the paper: 3.2 % on people not trained on).
  EXPECT_LT(run.evaluation.error_percent_of_height, 1.8);
}

}  // namespace
}  // namespace hdtrack
