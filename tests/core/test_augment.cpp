// Training-data augmentation (core/model/augment.h): what each variation moves, and that
// bones keep their lengths.
#include <gtest/gtest.h>

#include "hdtrack/core/model/augment.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"
#include "walk_poses.h"

namespace hdtrack {
namespace {

Pose NormalisedWalkingPose(double t) { return NormalisePoses({test::WalkingPose(t, 0.7, 300, -200)}).front(); }

double Distance(const Pose& pose, Joint a, Joint b) { return (pose.col(J(a)) - pose.col(J(b))).norm(); }

void ExpectBonesKept(const Pose& before, const Pose& after) {
  for (const Bone& bone : Bones())
    EXPECT_NEAR((after.col(bone.child) - after.col(bone.parent)).norm(),
                (before.col(bone.child) - before.col(bone.parent)).norm(), 1e-9)
        << JointName(bone.parent) << "-" << JointName(bone.child);
}

TEST(Augment, NoVariationIsTheIdentity) {
  const Pose pose = NormalisedWalkingPose(0.4);
  EXPECT_LT((VaryBody(pose, {}) - pose).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Augment, WiderShouldersAndHipsMoveWholeLimbsOutward) {
  const Pose pose = NormalisedWalkingPose(0.4);
  const Pose wide = VaryBody(pose, {.shoulder_widening_mm = 60, .hip_widening_mm = 25});
  EXPECT_NEAR(Distance(wide, Joint::LShoulder, Joint::RShoulder), Distance(pose, Joint::LShoulder, Joint::RShoulder) + 120, 1e-9);
  EXPECT_NEAR(Distance(wide, Joint::LHip, Joint::RHip), Distance(pose, Joint::LHip, Joint::RHip) + 50, 1e-9);
  // Each limb is moved as a whole: the wrist and the toe follow, by the same amount.
  EXPECT_NEAR((wide.col(J(Joint::LWrist)) - pose.col(J(Joint::LWrist))).norm(), 60, 1e-9);
  EXPECT_NEAR((wide.col(J(Joint::RToe)) - pose.col(J(Joint::RToe))).norm(), 25, 1e-9);
  EXPECT_GT(wide(1, J(Joint::LElbow)), pose(1, J(Joint::LElbow)) + 50);  // +y is the left
  EXPECT_LT(wide(1, J(Joint::RKnee)), pose(1, J(Joint::RKnee)) - 20);
  // The trunk and the pelvis (the hip midpoint) stay.
  for (Joint j : {Joint::Pelvis, Joint::Thorax, Joint::Neck, Joint::Head})
    EXPECT_LT((wide.col(J(j)) - pose.col(J(j))).norm(), 1e-9) << JointName(J(j));
}

TEST(Augment, LeanTipsTheTrunkAboutThePelvisAndStoopAboutTheThorax) {
  const Pose pose = NormalisedWalkingPose(0.9);
  const Pose lean = VaryBody(pose, {.lean_deg = 15});
  ExpectBonesKept(pose, lean);
  // The head moves forward (+x) by about its height above the pelvis times sin 15 degrees.
  const double head_height = pose(2, J(Joint::Head)) - pose(2, J(Joint::Pelvis));
  EXPECT_NEAR(lean(0, J(Joint::Head)) - pose(0, J(Joint::Head)), head_height * std::sin(15 * M_PI / 180), 0.1 * head_height);
  for (Joint j : {Joint::Pelvis, Joint::LHip, Joint::LAnkle, Joint::RToe})
    EXPECT_LT((lean.col(J(j)) - pose.col(J(j))).norm(), 1e-9) << JointName(J(j));
  EXPECT_LT(VaryBody(pose, {.lean_deg = -5})(0, J(Joint::Head)), pose(0, J(Joint::Head)));

  const Pose stoop = VaryBody(pose, {.stoop_deg = 20});
  ExpectBonesKept(pose, stoop);
  EXPECT_LT((stoop.col(J(Joint::Thorax)) - pose.col(J(Joint::Thorax))).norm(), 1e-9);
  EXPECT_GT(stoop(0, J(Joint::Neck)), pose(0, J(Joint::Neck)) + 20);
  EXPECT_GT(stoop(0, J(Joint::LShoulder)), pose(0, J(Joint::LShoulder)) + 20);
}

TEST(Augment, MirrorExchangesLeftAndRightAcrossTheSagittalPlane) {
  const Pose pose = NormalisedWalkingPose(0.3);
  const Pose mirrored = MirrorPose(pose);
  EXPECT_EQ(MirrorPose(mirrored), pose);
  ExpectBonesKept(pose, mirrored);
  EXPECT_EQ(mirrored.col(J(Joint::LHip)), Eigen::Vector3d(pose(0, J(Joint::RHip)), -pose(1, J(Joint::RHip)), pose(2, J(Joint::RHip))));
  EXPECT_EQ(mirrored.col(J(Joint::RWrist)),
            Eigen::Vector3d(pose(0, J(Joint::LWrist)), -pose(1, J(Joint::LWrist)), pose(2, J(Joint::LWrist))));
  EXPECT_EQ(mirrored(1, J(Joint::Head)), -pose(1, J(Joint::Head)));
  EXPECT_GT(mirrored(1, J(Joint::LShoulder)), 0);  // the left is still at +y
}

TEST(Augment, ClipsGetVariedCopiesDrawnFromTheSeed) {
  std::vector<TrainingClip> clips(2);
  for (int c = 0; c < 2; ++c) {
    clips[c].source = "walk" + std::to_string(c);
    for (int f = 0; f < 12; ++f) clips[c].poses.push_back(NormalisedWalkingPose(0.05 * f + c));
  }
  AugmentOptions options;
  options.copies = 3;
  const std::vector<TrainingClip> out = AugmentClips(clips, {1700, 1600}, options);
  ASSERT_EQ(out.size(), 8u);
  EXPECT_EQ(out[0].source, "walk0");
  EXPECT_EQ(out[3].source, "walk1 (varied 1)");
  for (std::size_t i = 0; i < out.size(); ++i) {
    const TrainingClip& original = clips[i % 2];
    ASSERT_EQ(out[i].poses.size(), original.poses.size());
    const double moved = (out[i].poses[5] - original.poses[5]).cwiseAbs().maxCoeff();
    if (i < 2) EXPECT_EQ(moved, 0);
    else EXPECT_GT(moved, 1.0) << out[i].source;
    // Within the ranges: shoulders at most 0.06 x stature wider on each side.
    const double widened = Distance(out[i].poses[5], Joint::LShoulder, Joint::RShoulder) -
                           Distance(original.poses[5], Joint::LShoulder, Joint::RShoulder);
    EXPECT_GE(widened, -1e-9);
    EXPECT_LE(widened, 2 * 0.06 * (i % 2 ? 1600 : 1700) + 1e-9);
    const double hips = Distance(out[i].poses[5], Joint::LHip, Joint::RHip) -
                        Distance(original.poses[5], Joint::LHip, Joint::RHip);
    EXPECT_GE(hips, -1e-9);
    EXPECT_LE(hips, 2 * 0.025 * (i % 2 ? 1600 : 1700) + 1e-9);
  }
  // One variation per copy: a copy's shoulders are widened alike in every frame.
  auto width_gain = [&](int frame) {
    return Distance(out[4].poses[frame], Joint::LShoulder, Joint::RShoulder) -
           Distance(clips[0].poses[frame], Joint::LShoulder, Joint::RShoulder);
  };
  EXPECT_GT(width_gain(0), 0);
  EXPECT_NEAR(width_gain(0), width_gain(11), 1e-9);  // lean and stoop turn both shoulders alike
  const std::vector<TrainingClip> again = AugmentClips(clips, {1700, 1600}, options);
  EXPECT_EQ(again[7].poses[3], out[7].poses[3]);
  options.seed = 2;
  EXPECT_NE(AugmentClips(clips, {1700, 1600}, options)[7].poses[3], out[7].poses[3]);
  EXPECT_THROW(AugmentClips(clips, {1700}, options), Error);
  EXPECT_FALSE(out[7].trains_root);  // varied copies train the part nodes only by default

  // Mirror images first (they train the root), then varied copies of originals and mirrors.
  options.mirror = true;
  options.copies = 1;
  const std::vector<TrainingClip> mirrored = AugmentClips(clips, {1700, 1600}, options);
  ASSERT_EQ(mirrored.size(), 8u);
  EXPECT_EQ(mirrored[3].source, "walk1 (mirrored)");
  EXPECT_TRUE(mirrored[3].trains_root);
  EXPECT_EQ(mirrored[3].poses[4], MirrorPose(clips[1].poses[4]));
  EXPECT_EQ(mirrored[7].source, "walk1 (mirrored) (varied 1)");
  // A clip kept from the root keeps its copies from it too, even with root_too.
  options.root_too = true;
  clips[0].trains_root = false;
  const std::vector<TrainingClip> kept = AugmentClips(clips, {1700, 1600}, options);
  EXPECT_FALSE(kept[2].trains_root);  // walk0's mirror image
  EXPECT_FALSE(kept[4].trains_root);  // walk0 varied
  EXPECT_TRUE(kept[5].trains_root);   // walk1 varied
}

}  // namespace
}  // namespace hdtrack
