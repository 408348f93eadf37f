// The measure against hand annotations (tests/tools/annotation_eval.h), on made-up data, and the
// real sidewalk clip tracked end to end against tests/data/sidewalk_annotations.csv.
#include <gtest/gtest.h>

#include <fstream>
#include <iostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <nlohmann/json.hpp>

#include "annotation_eval.h"
#include "hdtrack/segmentation/background_model.h"
#include "seg_scene.h"
#include "test_support.h"

namespace hdtrack {
namespace {

// A level camera 4 m in front of the walk (looking along +y), 1000 px focal length.
Camera SideCamera() {
  Eigen::Matrix3d rotation;
  rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // world z up -> image down, world y -> depth
  return Camera::Pinhole(1280, 720, 1000, 1000, 640, 360, rotation, Eigen::Vector3d(0, 900, 4000));
}

// A standing figure, left leg in front (+x) of the right, every joint at its own place.
Pose StandingPose() {
  Pose pose = Pose::Zero();
  const auto set = [&](Joint joint, double x, double z) { pose.col(J(joint)) = Eigen::Vector3d(x, 0, z); };
  set(Joint::Head, 0, 1590), set(Joint::Neck, 0, 1450), set(Joint::Thorax, 0, 1250), set(Joint::Pelvis, 0, 900);
  set(Joint::LShoulder, 10, 1400), set(Joint::RShoulder, -10, 1400), set(Joint::LElbow, 60, 1120);
  set(Joint::RElbow, -60, 1120), set(Joint::LWrist, 90, 880), set(Joint::RWrist, -90, 880);
  set(Joint::LHip, 20, 900), set(Joint::RHip, -20, 900), set(Joint::LKnee, 180, 480), set(Joint::RKnee, -120, 480);
  set(Joint::LAnkle, 260, 80), set(Joint::RAnkle, -260, 80), set(Joint::LToe, 400, 0), set(Joint::RToe, -100, 0);
  return pose;
}

LandmarkRow Annotate(const Pose& pose, const Camera& camera, long frame) {
  LandmarkRow row;
  row.frame = frame;
  for (int j = 0; j < kNumJoints; ++j)
    if (j != J(Joint::Thorax)) row.uv.col(j) = camera.Project(pose.col(j));
  return row;
}

TrackRow Tracked(const Pose& pose, long frame) {
  TrackRow row;
  row.frame = frame;
  row.pose = pose;
  return row;
}

TEST(AnnotationEval, ExactTrackHasNoErrorAndItsLegsTheRightWayRound) {
  const Camera camera = SideCamera();
  const Pose pose = StandingPose();
  const auto errors = annotate::CompareWithAnnotations({Annotate(pose, camera, 3)}, {Tracked(pose, 3)}, camera);
  ASSERT_EQ(errors.frames_tracked, 1);
  EXPECT_NEAR(errors.percent_of_height, 0, 1e-9);
  EXPECT_EQ(errors.frames_legs_right, 1);
  // Head centre (1590 mm) to toes (0 mm) at 4 m with f = 1000 px: 397.5 px.
  EXPECT_NEAR(errors.mean_figure_height_px, 397.5, 0.5);
}

TEST(AnnotationEval, ExchangedLegsAndAnOffsetAreMeasured) {
  const Camera camera = SideCamera();
  const Pose pose = StandingPose();
  Pose exchanged = pose;
  for (auto [left, right] : {std::pair{Joint::LKnee, Joint::RKnee}, {Joint::LAnkle, Joint::RAnkle},
                             {Joint::LToe, Joint::RToe}, {Joint::LHip, Joint::RHip}})
    exchanged.col(J(left)) = pose.col(J(right)), exchanged.col(J(right)) = pose.col(J(left));
  Pose shifted = pose;
  shifted.row(2).array() += 40;  // 40 mm up at 4 m: 10 px on every joint
  const auto errors = annotate::CompareWithAnnotations(
      {Annotate(pose, camera, 1), Annotate(pose, camera, 2), Annotate(pose, camera, 5)},
      {Tracked(exchanged, 1), Tracked(shifted, 2)}, camera);
  EXPECT_EQ(errors.frames_annotated, 3);
  EXPECT_EQ(errors.frames_tracked, 2);  // frame 5 has no row
  EXPECT_EQ(errors.frames[2].status, "missing");
  EXPECT_FALSE(errors.frames[0].legs_right_way_round);
  EXPECT_TRUE(errors.frames[1].legs_right_way_round);
  EXPECT_NEAR(errors.frames[1].mean_error_px, 10, 1e-6);
  // Offsets average frames 1 (legs exchanged: the knees' offsets cancel in pairs) and 2 (10 px up).
  EXPECT_NEAR(errors.joint_offset_px[J(Joint::Head)].y(), -5, 1e-6);
  EXPECT_NEAR(errors.joint_offset_px[J(Joint::LKnee)].y() + errors.joint_offset_px[J(Joint::RKnee)].y(), -10, 1e-6);
  EXPECT_NEAR(errors.group_percent[static_cast<int>(annotate::JointGroup::Head)], 100 * 5 / 397.5, 0.01);
  EXPECT_GT(errors.group_percent[static_cast<int>(annotate::JointGroup::Legs)],
            errors.group_percent[static_cast<int>(annotate::JointGroup::Head)]);
}

// Masks drawn from the figure: a full one, one without the feet, one cut in two, one at the border.
TEST(AnnotationEval, WholePersonNeedsHeadToFloorInOnePiece) {
  const Camera camera = SideCamera();
  const Pose pose = StandingPose();
  const LandmarkRow row = Annotate(pose, camera, 0);
  const test::TempDir dir;
  const auto draw = [&](long frame, int top, int bottom, int cut_from, int cut_to, int shift_u) {
    cv::Mat mask(720, 1280, CV_8U, cv::Scalar(0));
    cv::rectangle(mask, cv::Rect(580 + shift_u, top, 120, bottom - top), cv::Scalar(255), cv::FILLED);
    if (cut_to > cut_from) mask(cv::Range(cut_from, cut_to), cv::Range::all()) = 0;
    char name[32];
    std::snprintf(name, sizeof name, "%06ld.png", frame);
    cv::imwrite(dir / name, mask);
  };
  const int head_v = static_cast<int>(row.uv(1, J(Joint::Head))), floor_v = static_cast<int>(row.uv(1, J(Joint::LToe)));
  draw(0, head_v - 40, floor_v + 2, 0, 0, 0);      // whole
  draw(1, head_v - 40, floor_v - 60, 0, 0, 0);     // feet missing
  draw(2, head_v - 40, floor_v + 2, 400, 450, 0);  // a 50 px gap (over 0.05 x 397 px)
  draw(3, head_v - 40, floor_v + 2, 0, 0, -600);   // at the left border
  const auto coverage = annotate::MeasureSegmentation({row}, dir.path().string(), 0, 3);
  EXPECT_EQ(coverage.frames_checked, 4);
  EXPECT_EQ(coverage.frames_at_border, 1);
  EXPECT_EQ(coverage.frames_whole, 1);
  EXPECT_EQ(coverage.frames_not_whole, (std::vector<long>{1, 2}));
  // The box spans x = -240..240 mm: both ankles (+-260 mm) and the left toe (400 mm) lie outside.
  EXPECT_EQ(coverage.joints_annotated, 17);
  EXPECT_EQ(coverage.joints_in_mask, 14);
  EXPECT_EQ(coverage.joint_outside_mask[J(Joint::LToe)], 1);
  EXPECT_EQ(coverage.joint_outside_mask[J(Joint::Head)], 0);
}

// The two segmentation rules the sidewalk clip needed, on a dark textured floor: a faint
// shadow candidate without the floor's grain (as H.264 leaves a soft shadow) stays shadow
// untested, and a surface 1.8 times the floor's brightness (white soles) is foreground.
TEST(SegRealFootageRules, FaintCandidatesStayShadowAndVeryBrightOnesAreForeground) {
  const cv::Size size(320, 240);
  std::mt19937 rng(5);
  const cv::Mat floor = test::DarkTexturedFloor(size);
  const std::vector<cv::Mat> training = test::NoisyFrames(floor, 20, 2.0, rng);
  const cv::Rect faint(40, 80, 80, 80), bright(200, 80, 80, 80);
  cv::Mat frame = floor.clone();
  const cv::Scalar floor_mean = cv::mean(floor(faint));
  frame(faint).setTo(floor_mean * 0.9);  // flat: the grain gone, 0.9 of the brightness
  floor(bright).convertTo(frame(bright), -1, 1.8);
  const auto share_foreground = [&](const seg::BackgroundModel& model, const cv::Rect& rect) {
    cv::Mat mask;
    model.Classify(frame, mask);
    return cv::countNonZero(mask(rect)) / static_cast<double>(rect.area());
  };
  seg::BackgroundModel model = seg::TrainBackground(training);
  EXPECT_LT(share_foreground(model, faint), 0.05);
  EXPECT_GT(share_foreground(model, bright), 0.95);
  seg::TextureTest every_candidate;
  every_candidate.max_tested_gain = 1;
  model.SetTextureTest(every_candidate);
  // Tested, the flat patch fails the texture test (measured 0.74; the rest falls in the background band).
  EXPECT_GT(share_foreground(model, faint), 0.6) << "tested, the flat patch fails the texture test";
  seg::ModelOptions no_bright_rule;
  no_bright_rule.max_highlight_brightness = std::numeric_limits<double>::infinity();
  EXPECT_LT(share_foreground(seg::TrainBackground(training, no_bright_rule), bright), 0.05)
      << "without the rule the bright patch is a highlight";
}

// The sidewalk clip (data README: one woman in black, white wall, dark floor, no calibration,
// the empty scene only at the end) tracked as a new user would: `track --camera auto
// --background auto` with the default model, against the hand annotations of 11 frames.
// Bounds (docs/BENCHMARKS.md, "The real sidewalk clip"): with the facing test, measured
// 8.3 % of the figure height with this seed (7.2-8.3 % over seeds 1-3; 8.2-8.5 % without the
// test); the bound leaves 1.7 points for run-to-run variation of the tracker and small
// changes of the segmentation and the camera estimate. The arms, 6.0-7.3 % (9.9-13.4 % when the
// figure turned round with her backward motion), and the frames tracked as walking backwards
// (she does from about frame 185 to 345; measured 155) fail if the figure faces the wrong way.
TEST(SidewalkClip, TrackedWithAnEstimatedCameraAndBackgroundAgainstHandAnnotations) {
  HDTRACK_REQUIRE_DATA("video/sidewalk/walk-side.mp4");
  HDTRACK_REQUIRE_DATA("mocap");
  const test::TempDir dir;
  const std::string clip = "'" + (test::SharedData() / "video/sidewalk/walk-side.mp4").string() + "'";
  ASSERT_EQ(test::RunHdtrack("-q train --mocap '" + (test::SharedData() / "mocap").string() + "' --out '" +
                                 (dir / "model.hdm") + "'", dir / "train.txt"), 0);
  // The camera `track --camera auto` estimates, written out to project the track with.
  ASSERT_EQ(test::RunHdtrack("track --video " + clip + " --camera auto --background auto --camera-out '" +
                                 (dir / "camera.yml") + "' --model '" + (dir / "model.hdm") + "' --out '" +
                                 (dir / "track.csv") + "'", dir / "track.txt"), 0);
  ASSERT_EQ(test::RunHdtrack("-q segment --video " + clip + " --background auto --out '" + (dir / "masks") + "'",
                             dir / "segment.txt"), 0);
  const auto annotations = ReadLandmarksCsv(HDTRACK_SIDEWALK_ANNOTATIONS);
  ASSERT_EQ(annotations.size(), 11u);
  const auto errors = annotate::CompareWithAnnotations(annotations, ReadTrackCsv(dir / "track.csv"),
                                                       LoadCamera(dir / "camera.yml"));
  const auto coverage = annotate::MeasureSegmentation(annotations, (dir / "masks"), 0, 345);
  std::cout << annotate::Summary(errors, coverage);
  for (const auto& frame : errors.frames) EXPECT_EQ(frame.status, "ok") << "frame " << frame.frame;
  EXPECT_LT(errors.percent_of_height, 10.0);
  EXPECT_LT(errors.group_percent[static_cast<int>(annotate::JointGroup::Head)], 4.0);  // measured 2.2-2.6
  EXPECT_LT(errors.group_percent[static_cast<int>(annotate::JointGroup::Arms)], 9.0);
  const auto info = nlohmann::json::parse(test::ReadFile(dir / "track.json"));
  const long backwards = info.at("frames_walking_backwards").get<long>();
  EXPECT_GE(backwards, 120);
  EXPECT_LE(backwards, 175);
  // Measured 92.3 % of the annotated joints in the mask and every frame she is wholly in view
  // segmented whole: bounds under them by what the annotations' own precision allows.
  EXPECT_GE(coverage.JointsInMaskShare(), 0.88);
  EXPECT_GE(coverage.WholeShare(), 0.95);  // the goal
  EXPECT_GE(coverage.frames_checked - coverage.frames_at_border, 200);
}

}  // namespace
}  // namespace hdtrack
