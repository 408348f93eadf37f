#include <gtest/gtest.h>

#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/tracking/metrics.h"
#include "hdtrack/core/io/track_csv.h"
#include "test_support.h"

namespace hdtrack {
namespace {

std::vector<TrackRow> WalkRows(int frames) {
  GaitParams params;
  const PoseSequence poses = SynthesizeWalk(params, frames, 30);
  std::vector<TrackRow> rows;
  for (int i = 0; i < frames; ++i) rows.push_back({i, i / 30.0, TrackStatus::Ok, 1.0, poses[i]});
  return rows;
}

TEST(Metrics, MeanJointErrorOverAllAndSomeJoints) {
  Pose a = Pose::Zero(), b = Pose::Zero();
  b.col(J(Joint::LKnee)) = Eigen::Vector3d(3, 4, 0);  // 5 mm off
  EXPECT_DOUBLE_EQ(MeanJointError(b, a), 5.0 / kNumJoints);
  EXPECT_DOUBLE_EQ(MeanJointError(b, a, PartJoints(Part::LeftLeg)), 5.0 / 4);
  EXPECT_DOUBLE_EQ(MeanJointError(b, a, PartJoints(Part::RightArm)), 0.0);
}

TEST(Metrics, SummaryStatistics) {
  const ErrorStats s = Summarise({1, 2, 3, 10, NAN});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 4);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.max, 10);
  EXPECT_NEAR(s.stddev, std::sqrt((9 + 4 + 1 + 36) / 4.0), 1e-12);
}

TEST(Metrics, TranslationOnlyErrorVanishesWhenPelvisAligned) {
  const auto truth = WalkRows(20);
  auto estimate = truth;
  for (auto& row : estimate) *row.pose = row.pose->colwise() + Eigen::Vector3d(30, -40, 0);  // 50 mm shift
  const Evaluation e = Evaluate(truth, estimate);
  EXPECT_NEAR(e.mpjpe_mm.mean, 50, 1e-9);
  EXPECT_NEAR(e.mpjpe_aligned_mm.mean, 0, 1e-9);
  EXPECT_NEAR(e.part_mm[static_cast<int>(Part::LeftArm)].mean, 50, 1e-9);
  EXPECT_DOUBLE_EQ(e.tracked_percent, 100);
  EXPECT_FALSE(e.has_2d);
}

// The sagittal mirror image of a walking pose (left and right legs exchanged): what a side
// view cannot tell from the walk itself.
TEST(Metrics, FramesWithTheLegsExchangedAreCountedSwapped) {
  const auto truth = WalkRows(20);
  auto estimate = truth;
  for (int f = 0; f < 20; f += 4) {  // frames 0, 4, 8, 12, 16
    Pose& pose = *estimate[f].pose;
    for (auto [l, r] : {std::pair{Joint::LKnee, Joint::RKnee}, {Joint::LAnkle, Joint::RAnkle}, {Joint::LToe, Joint::RToe}}) {
      const Eigen::Vector3d left = pose.col(J(l)) - pose.col(J(Joint::LHip)), right = pose.col(J(r)) - pose.col(J(Joint::RHip));
      pose.col(J(l)) = pose.col(J(Joint::LHip)) + right;
      pose.col(J(r)) = pose.col(J(Joint::RHip)) + left;
    }
  }
  const Evaluation e = Evaluate(truth, estimate);
  EXPECT_EQ(e.frames_legs_swapped, 5);
  for (int f = 0; f < 20; ++f)
    if (f % 4 != 0) EXPECT_FALSE(e.frames[f].legs_swapped) << f;
  EXPECT_EQ(Evaluate(truth, truth).frames_legs_swapped, 0);
}

TEST(Metrics, CountsMissingLostAndFalsePositiveFrames) {
  auto truth = WalkRows(10);
  truth[9].pose.reset();
  truth[9].status = TrackStatus::NoPerson;
  std::vector<TrackRow> estimate;
  for (const TrackRow& row : truth) {
    if (row.frame == 3) continue;  // no row at all
    TrackRow est = row;
    est.pose = *WalkRows(10)[row.frame].pose;
    est.status = TrackStatus::Ok;
    if (row.frame == 5) est.status = TrackStatus::Lost;                             // lost, with a pose
    if (row.frame == 6) est = {6, row.time_s, TrackStatus::NoPerson, std::nullopt, std::nullopt};
    if (row.frame == 7) est.pose = est.pose->colwise() + Eigen::Vector3d(0, 0, 90);  // 90 mm off
    estimate.push_back(est);
  }
  estimate.push_back({12, 0.4, TrackStatus::Ok, 1.0, *truth[0].pose});  // beyond the truth
  const Evaluation e = Evaluate(truth, estimate);
  EXPECT_EQ(e.frames_with_person, 9);
  EXPECT_EQ(e.frames_estimated, 7);     // all but 3 (no row) and 6 (no_person)
  EXPECT_EQ(e.frames_tracked, 6);       // and 5 is lost
  EXPECT_EQ(e.frames_lost, 1);
  EXPECT_EQ(e.frames_no_person_reported, 1);
  EXPECT_EQ(e.false_positives, 1);      // frame 9: ok where there is nobody
  EXPECT_EQ(e.estimate_rows_unmatched, 1);
  EXPECT_NEAR(e.tracked_percent, 100.0 * 6 / 9, 1e-9);
  EXPECT_NEAR(e.mpjpe_mm.mean, 90.0 / 7, 1e-9);
  EXPECT_NEAR(e.mpjpe_mm.max, 90, 1e-9);
  ASSERT_EQ(e.frames.size(), 10u);
  EXPECT_FALSE(e.frames[3].estimate_status.has_value());
  EXPECT_TRUE(std::isnan(e.frames[3].mpjpe_mm));
  EXPECT_NEAR(e.frames[7].mpjpe_mm, 90, 1e-9);
}

TEST(Metrics, TwoDimensionalErrorInPixelsAndPercentOfFigureHeight) {
  const auto truth = WalkRows(10);
  auto estimate = truth;
  for (auto& row : estimate) *row.pose = row.pose->colwise() + Eigen::Vector3d(10, 500, 0);  // 10 mm along x
  // Side view, 0.1 px/mm: x shifts by 1 px, y (depth) is invisible.
  const ImageProjection side = ImageProjection::Parallel(ParallelView::Side, 0.1, {320, 400});
  const Evaluation e = Evaluate(truth, estimate, &side);
  ASSERT_TRUE(e.has_2d);
  EXPECT_NEAR(e.error_px.mean, 1.0, 1e-9);
  double height_mm = 0;
  for (const auto& row : truth) height_mm += row.pose->row(2).maxCoeff() - row.pose->row(2).minCoeff();
  height_mm /= truth.size();
  EXPECT_NEAR(e.figure_height_px.mean, 0.1 * height_mm, 1e-9);
  EXPECT_NEAR(e.error_percent_of_height, 100.0 / (0.1 * height_mm), 1e-9);
  // The front view sees the y shift: 50 px.
  const ImageProjection front = ImageProjection::Parallel(ParallelView::Front, 0.1, {320, 400});
  EXPECT_NEAR(Evaluate(truth, estimate, &front).error_px.mean, 50.0, 1e-9);
}

TEST(Metrics, PerspectiveErrorMatchesTheCameraProjection) {
  const auto truth = WalkRows(5);
  auto estimate = truth;
  for (auto& row : estimate) *row.pose = row.pose->colwise() + Eigen::Vector3d(20, 0, 0);
  // Camera 5 m away on -y looking along +y at the walk, 800 px focal length.
  Eigen::Matrix3d rotation;
  rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // camera x = world x, camera y = -z, camera z = +y
  const Camera camera = Camera::Pinhole(640, 480, 800, 800, 320, 240, rotation, Eigen::Vector3d(0, 900, 5000));
  const ImageProjection projection = ImageProjection::Perspective(camera);
  const Evaluation e = Evaluate(truth, estimate, &projection);
  // Depth varies by the body's thickness around 5 m: 20 mm is about 800 * 20 / 5000 = 3.2 px.
  EXPECT_NEAR(e.error_px.mean, 3.2, 0.15);
  EXPECT_GT(e.figure_height_px.mean, 250);
}

}  // namespace
}  // namespace hdtrack
