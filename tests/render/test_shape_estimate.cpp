// Each person's own shape (core/body/person_shape.h, core/tracking/shape_estimate.h) with
// the OSMesa scorer: the width scales reach every worker (threads or processes) with the
// same costs, kept observations are scored as if current, and the estimate recovers a
// synthetic person's proportions and widths from 60 frames of their walk.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <vector>

#include "hdtrack/core/body/person_shape.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/tracking/shape_estimate.h"
#include "hdtrack/core/tracking/tracker.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/render/body_model.h"
#include "hdtrack/render/silhouette.h"
#include "walk_poses.h"

namespace hdtrack::render {
namespace {

using Options = SilhouetteScorer::Options;

// A camera `distance_mm` from `target` (at 1 m height), looking horizontally along `yaw`
// (0: along +y, a side view of a walk along x), z up.
Camera LookingCamera(double yaw, double distance_mm, const Eigen::Vector3d& target, int width = 640, int height = 480) {
  const Eigen::Vector3d forward(std::sin(yaw), std::cos(yaw), 0), up(0, 0, 1);
  const Eigen::Vector3d right = forward.cross(up);
  Eigen::Matrix3d r;  // rows: camera x (right), y (down), z (forward) in world coordinates
  r.row(0) = right.transpose();
  r.row(1) = -up.transpose();
  r.row(2) = forward.transpose();
  const Eigen::Vector3d centre = Eigen::Vector3d(target.x(), target.y(), 1000) - distance_mm * forward;
  const double f = 800.0 * width / 640;
  return Camera::Pinhole(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0, r, -r * centre);
}

TEST(PersonShape, WidthScalesMultiplyEachPartsRadiiAndNotTheHead) {
  const Pose pose = test::WalkingPose(0.4);
  BodyShape plain, wide;
  wide.widths = WidthScales{.legs = 1.2, .arms = 0.8, .torso = 1.1};
  const BodyGeometry a = BuildBody(pose, plain), b = BuildBody(pose, wide);
  auto ratio = [&](BodyPiece piece) {
    return b.cones[static_cast<int>(piece)].r0 / a.cones[static_cast<int>(piece)].r0;
  };
  EXPECT_NEAR(ratio(BodyPiece::LThigh), 1.2, 1e-12);
  EXPECT_NEAR(ratio(BodyPiece::RFoot), 1.2, 1e-12);
  EXPECT_NEAR(ratio(BodyPiece::LForearm), 0.8, 1e-12);
  EXPECT_NEAR(ratio(BodyPiece::RHand), 0.8, 1e-12);
  EXPECT_NEAR(ratio(BodyPiece::Abdomen), 1.1, 1e-12);
  EXPECT_NEAR(ratio(BodyPiece::HipGirdle), 1.1, 1e-12);
  EXPECT_DOUBLE_EQ(b.head.radius, a.head.radius);
}

TEST(PersonShape, BoneLengthsFollowTheFactorsAndTheFeetStayOnTheGround) {
  const Pose pose = test::WalkingPose(0.3);
  const BoneLengths reference = MedianBoneLengths({pose});
  PersonShape shape;
  shape.thigh = 1.1;
  shape.forearm = 0.9;
  shape.hip_width = 1.05;
  const BoneLengths lengths = ShapeBoneLengths(reference, shape);
  EXPECT_NEAR(lengths[J(Joint::LKnee) - 1], 1.1 * reference[J(Joint::LKnee) - 1], 1e-9);
  EXPECT_NEAR(lengths[J(Joint::RWrist) - 1], 0.9 * reference[J(Joint::RWrist) - 1], 1e-9);
  EXPECT_NEAR(lengths[J(Joint::RHip) - 1], 1.05 * reference[J(Joint::RHip) - 1], 1e-9);
  EXPECT_NEAR(lengths[J(Joint::LToe) - 1], reference[J(Joint::LToe) - 1], 1e-9);
  const Pose moved = ApplyBoneLengths(pose, lengths, true);
  EXPECT_NEAR(moved.row(2).minCoeff(), pose.row(2).minCoeff(), 1e-9);  // the lowest foot kept
  EXPECT_GT(moved(2, J(Joint::Pelvis)), pose(2, J(Joint::Pelvis)) + 10);  // longer thighs lift the pelvis
  EXPECT_NEAR((moved.col(J(Joint::LKnee)) - moved.col(J(Joint::LHip))).norm(), lengths[J(Joint::LKnee) - 1], 1e-9);
}

TEST(PersonShape, FactorsOutsideTheirPlausibleRangesAreClampedOrRejected) {
  PersonShape shape;
  EXPECT_TRUE(ShapeIsPlausible(shape));
  shape.shank = 1.4;
  shape.widths.arms = 0.2;
  std::string why;
  EXPECT_FALSE(ShapeIsPlausible(shape, &why));
  EXPECT_NE(why.find("shank 1.4"), std::string::npos) << why;
  const PersonShape clamped = ClampShape(shape);
  EXPECT_DOUBLE_EQ(clamped.shank, 1.15);
  EXPECT_DOUBLE_EQ(clamped.widths.arms, 0.7);
  EXPECT_TRUE(ShapeIsPlausible(clamped));
}

// Exact equality: widths given per candidate on a kept observation, or for every candidate
// with SetWidthScales, cost what a scorer built with those widths costs on that observation,
// with threads or processes, any count; the current observation stays current.
TEST(PersonShape, KeptObservationsAndWidthsScoreTheSameWhateverTheWorkers) {
  const Camera camera = test::SideViewCamera();
  BodyShape shape;
  const Pose truth_a = test::WalkingPose(0.25, 0.1, 40, -30), truth_b = test::WalkingPose(0.7, -0.1, -60, 20);
  BodyShape wide = shape;
  wide.widths = WidthScales{.legs = 1.3, .arms = 0.85, .torso = 1.15};
  const cv::Mat mask_a = RenderSilhouette(camera, wide, truth_a), mask_b = RenderSilhouette(camera, shape, truth_b);
  const std::vector<Pose> candidates = test::CandidateBatch(150, 3);
  std::vector<WidthScales> widths(candidates.size());
  for (size_t i = 0; i < widths.size(); ++i)
    widths[i] = WidthScales{.legs = 0.8 + 0.004 * i, .arms = 1.3 - 0.003 * i, .torso = 0.9 + 0.002 * i};

  // Reference: one in-process thread, a scorer per candidate's widths.
  std::vector<double> kept_reference(candidates.size()), current_reference(candidates.size()),
      wide_reference(candidates.size());
  {
    SilhouetteScorer plain(camera, shape, 160, 120, Options{.threads = 1, .processes = false});
    plain.SetForeground(mask_b);
    plain.Score(candidates, current_reference);
    SilhouetteScorer widened(camera, wide, 160, 120, Options{.threads = 1, .processes = false});
    widened.SetForeground(mask_b);
    widened.Score(candidates, wide_reference);
    for (size_t i = 0; i < candidates.size(); ++i) {
      BodyShape own = shape;
      own.widths = widths[i];
      SilhouetteScorer one(camera, own, 160, 120, Options{.threads = 1, .processes = false});
      one.SetForeground(mask_a);
      double cost = 0;
      one.Score(std::span(&candidates[i], 1), std::span(&cost, 1));
      kept_reference[i] = cost;
    }
  }
  const Options configurations[] = {
      {.threads = 1, .processes = false}, {.threads = 2, .processes = false}, {.threads = 1}, {.threads = 2},
      {.threads = 3, .tiles_x = 3, .tiles_y = 5}};
  for (const Options& options : configurations) {
    SilhouetteScorer scorer(camera, shape, 160, 120, options);
    EXPECT_TRUE(scorer.ScoresShape());
    EXPECT_EQ(scorer.UsesProcesses(), options.processes);
    scorer.SetForeground(mask_a);
    scorer.KeepObservation(3);
    scorer.SetForeground(mask_b);
    std::vector<double> costs(candidates.size(), -1);
    scorer.ScoreKept(3, candidates, widths, costs);
    for (size_t i = 0; i < costs.size(); ++i)
      ASSERT_EQ(costs[i], kept_reference[i]) << "kept, candidate " << i << ", " << options.threads << " workers, processes "
                                             << options.processes;
    scorer.Score(candidates, costs);  // the current observation, the person's (default) widths
    EXPECT_EQ(costs, current_reference);
    scorer.SetWidthScales(wide.widths);
    scorer.Score(candidates, costs);
    EXPECT_EQ(costs, wide_reference);
    EXPECT_THROW(scorer.ScoreKept(0, candidates, widths, costs), Error);  // slot 0 was never kept
  }
}

// The tracker's poses of a person whose build is the model's (60 frames of a walk, 2 s at
// 30 fps), and the silhouettes of a person with other proportions and widths walking the
// same way: the estimate, from the model's build, finds the person's. Camera at 45 degrees
// to the walk, 640x480, scored at 160x120 as `track` does. (The masks are rendered at 640x480
// and downsampled, the candidates drawn at 160x120: the truth itself costs about 19 pixels a
// frame, so the estimate is only as exact as the scoring resolution.)
TEST(ShapeEstimate, RecoversASynthPersonsProportionsAndWidthsFrom60Frames) {
  const Camera camera = LookingCamera(std::numbers::pi / 4, 5500, Eigen::Vector3d(0, 0, 0));
  GaitParams gait;
  gait.stature_mm = 1700;
  gait.start_x_mm = -1200;
  const PoseSequence poses = SynthesizeWalk(gait, 60, 30);
  const BoneLengths reference = MedianBoneLengths(poses);
  PersonShape truth;
  truth.thigh = 1.06;
  truth.shank = 0.95;
  truth.torso = 1.04;
  truth.upper_arm = 0.94;
  truth.forearm = 1.06;
  truth.shoulder_width = 1.08;
  truth.hip_width = 0.93;
  truth.widths = WidthScales{.legs = 1.2, .arms = 0.88, .torso = 1.12};
  const BoneLengths person = ShapeBoneLengths(reference, truth);
  BodyShape drawn{.stature_mm = 1700};
  drawn.widths = truth.widths;
  SilhouetteScorer scorer(camera, BodyShape{.stature_mm = 1700}, 160, 120, Options{.threads = 2});
  SilhouetteRenderer renderer(camera, drawn);
  std::vector<int> slots;
  cv::Mat mask;
  for (int f = 0; f < static_cast<int>(poses.size()); ++f) {
    renderer.Render(ApplyBoneLengths(poses[f], person, true), mask);
    scorer.SetForeground(mask);
    scorer.KeepObservation(f);
    slots.push_back(f);
  }
  ShapeEstimateOptions options;
  options.iterations = TrackerOptions{}.shape_iterations;  // the tracker's first estimate
  const ShapeEstimateResult result = EstimateShape(reference, poses, slots, PersonShape{}, scorer, options);
  EXPECT_LT(result.cost, 0.5 * result.start_cost);
  EXPECT_EQ(result.frames_used, 48);  // the worst 20 % of frames left out
  const PersonShape& s = result.shape;
  for (int p = 0; p < kShapeParameters; ++p)
    std::printf("%-15s truth %.3f estimate %.3f\n", std::string(ShapeParameterName(p)).c_str(),
                ShapeParameter(truth, p), ShapeParameter(s, p));
  // Leg and torso lengths within 3 % (the thigh of 400 mm: 12 mm, 0.4 scoring pixels at this
  // range); the arm's within 4 % (forearm and upper arm 250-290 mm, 9-10 scoring pixels: 3 %
  // of them is under a third of a pixel, and the arm is in front of the torso in half the frames).
  EXPECT_NEAR(s.thigh, truth.thigh, 0.03);
  EXPECT_NEAR(s.shank, truth.shank, 0.03);
  EXPECT_NEAR(s.torso, truth.torso, 0.03);
  EXPECT_NEAR(s.upper_arm, truth.upper_arm, 0.04);
  EXPECT_NEAR(s.forearm, truth.forearm, 0.04);
  // Widths within 10 %, the arms' within 15 %: an arm is 2-3 scoring pixels wide here (10 %
  // of it is a quarter of a pixel) and in front of the torso in half the frames.
  EXPECT_NEAR(s.widths.legs, truth.widths.legs, 0.1);
  EXPECT_NEAR(s.widths.arms, truth.widths.arms, 0.15);
  EXPECT_NEAR(s.widths.torso, truth.widths.torso, 0.1);
  EXPECT_NEAR(s.shoulder_width, truth.shoulder_width, 0.1);
  EXPECT_NEAR(s.hip_width, truth.hip_width, 0.1);
}

}  // namespace
}  // namespace hdtrack::render
