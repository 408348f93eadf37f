// People in the training data (core/body/body_build.h): builds, bodies, retargeting onto another
// build, and where each node's variance lies; the robust stature (core/body/stature.h).
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "hdtrack/core/model/augment.h"
#include "hdtrack/core/body/body_build.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/body/stature.h"
#include "test_support.h"
#include "walk_poses.h"

namespace hdtrack {
namespace {

PoseSequence NormalisedWalk(int frames = 30) { return NormalisePoses(SynthesizeWalk(GaitParams{}, frames, 30)); }

double BoneLength(const Pose& pose, const Bone& bone) { return (pose.col(bone.child) - pose.col(bone.parent)).norm(); }

TEST(BodyBuild, RetargetSetsEveryBoneAndKeepsItsDirectionAndThePelvis) {
  const Pose pose = NormalisedWalk().at(7);
  BoneLengths target = MedianBoneLengths({pose});
  for (std::size_t b = 0; b < target.size(); ++b) target[b] *= 1.0 + 0.01 * static_cast<double>(b % 7);  // up to 6 % longer
  const Pose moved = Retarget(pose, target);
  const std::span<const Bone> bones = Bones();
  for (std::size_t b = 0; b < bones.size(); ++b) {
    EXPECT_NEAR(BoneLength(moved, bones[b]), target[b], 1e-9) << b;
    const Eigen::Vector3d before = pose.col(bones[b].child) - pose.col(bones[b].parent);
    const Eigen::Vector3d after = moved.col(bones[b].child) - moved.col(bones[b].parent);
    EXPECT_GT(before.normalized().dot(after.normalized()), 1 - 1e-12) << b;
  }
  EXPECT_LT((moved.col(J(Joint::Pelvis)) - pose.col(J(Joint::Pelvis))).norm(), 1e-12);
  // Onto its own build it is the identity.
  EXPECT_LT((Retarget(pose, MedianBoneLengths({pose})) - pose).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(BodyBuild, BuildsThatAgreeWithinTheToleranceAreOneBody) {
  const BoneLengths base = MedianBoneLengths(NormalisedWalk());
  BoneLengths close = base, far = base;
  close[1] *= 1.02;  // the left thigh (bone 1: LHip-LKnee), within 3 %
  far[1] *= 1.05;    // 5 % longer: another person
  BoneLengths other_chest = base;
  other_chest[8] *= 1.1;  // pelvis-thorax: moves with posture, not compared
  ASSERT_EQ(Bones()[1].child, J(Joint::LKnee));
  ASSERT_EQ(Bones()[8].child, J(Joint::Thorax));
  EXPECT_EQ(GroupBodies({base, far, close, base, far, other_chest}), (std::vector<int>{0, 1, 0, 0, 1, 0}));
  EXPECT_TRUE(GroupBodies({}).empty());
}

TEST(BodyBuild, VarianceSplitsIntoBodiesWalksAndFrames) {
  // Body 0: two walks, the second shifted by d; body 1: one walk shifted by e. Every frame
  // of a walk moves, so each term is positive, and they add up to the total about the mean.
  const PoseSequence walk = NormalisedWalk();
  auto shifted = [&](const Eigen::Vector3d& by) {
    PoseSequence out = walk;
    for (Pose& pose : out) pose.colwise() += by;
    return out;
  };
  std::vector<TrainingClip> clips = {{"a", walk, true, 0},
                                     {"b", shifted({30, 0, 0}), true, 0},
                                     {"c", shifted({0, 0, 200}), true, 1}};
  const std::vector<NodeVariance> nodes = DecomposeVariance(clips, ModelView::ThreeD);
  ASSERT_EQ(nodes.size(), static_cast<std::size_t>(kNumParts));
  for (const NodeVariance& n : nodes) {
    SCOPED_TRACE(n.name);
    EXPECT_GT(n.within_walk, 0);
    EXPECT_GT(n.between_walks, 0);
    EXPECT_GT(n.between_bodies, 0);
    EXPECT_NEAR(n.total, n.within_walk + n.between_walks + n.between_bodies, 1e-9 * n.total);
  }
  // The root's terms by hand: walk means differ by the shifts alone (18 joints each).
  // Body 0's mean is shifted by d/2; the grand mean by (2 (d/2) + e) / 3 over equal walks.
  const Eigen::Vector3d d(30, 0, 0), e(0, 0, 200);
  const double between_walks = 18 * (2 * (d / 2).squaredNorm()) / 3;
  const Eigen::Vector3d body0 = d / 2, grand = (d + e) / 3;
  const double between_bodies = 18 * (2 * (body0 - grand).squaredNorm() + (e - grand).squaredNorm()) / 3;
  EXPECT_NEAR(nodes[0].between_walks, between_walks, 1e-6);
  EXPECT_NEAR(nodes[0].between_bodies, between_bodies, 1e-6);

  clips[2].body = -1;
  EXPECT_THROW(DecomposeVariance(clips, ModelView::ThreeD), Error);
}

TEST(BodyBuild, EachWalkIsRetargetedOntoOtherBodies) {
  const PoseSequence walk = NormalisedWalk();
  PoseSequence other = walk;
  for (Pose& pose : other) pose = Retarget(pose, [&] {
                             BoneLengths b = MedianBoneLengths(walk);
                             for (double& l : b) l *= 1.08;
                             return b;
                           }());
  std::vector<TrainingClip> clips = {{"a", walk, true, -1}, {"b", other, true, -1}, {"c", walk, true, -1}};
  ASSERT_EQ(AssignBodies(clips), 2);
  EXPECT_EQ(clips[0].body, 0);
  EXPECT_EQ(clips[1].body, 1);
  EXPECT_EQ(clips[2].body, 0);
  const std::vector<TrainingClip> out = AugmentClips(clips, {1700, 1700, 1700}, {.other_bodies = 3});
  ASSERT_EQ(out.size(), 6u);  // each clip onto the one other body there is
  EXPECT_EQ(out[3].source, "a (on body 1)");
  EXPECT_EQ(out[3].body, 1);
  EXPECT_EQ(out[4].body, 0);
  EXPECT_TRUE(out[3].trains_root);
  const BoneLengths want = MedianBoneLengths(other), got = MedianBoneLengths(out[3].poses);
  for (std::size_t b = 0; b < want.size(); ++b) EXPECT_NEAR(got[b], want[b], 1e-6) << b;
  clips[0].body = -1;
  EXPECT_THROW(AugmentClips(clips, {1700, 1700, 1700}, {.other_bodies = 1}), Error);
}

// The data set's people: Bandai Namco's one retargeted skeleton and eight CMU subjects.
TEST(BodyBuildData, TheMocapFolderHoldsNineBodiesAndPeopleDifferMostInTheArmsAndTorso) {
  HDTRACK_REQUIRE_DATA("mocap/cmu");
  std::vector<TrainingClip> clips;
  for (const std::string& file : FindMocapFiles({(test::SharedData() / "mocap").string()})) {
    MocapOptions options;
    options.target_fps = 30;
    const MocapClip clip = LoadBvhClip(file, options);
    PoseSequence poses = NormalisePoses(clip.poses);
    for (Pose& pose : poses) pose *= kTrainingStatureMm / clip.stature_mm;
    clips.push_back({file, std::move(poses)});
  }
  ASSERT_EQ(AssignBodies(clips), 9);
  for (const TrainingClip& clip : clips)
    if (clip.source.find("/cmu/") == std::string::npos) {
      EXPECT_EQ(clip.body, clips.front().body) << clip.source;
    }
  // Measured (frames weigh alike, so Bandai's 60 walks dominate): between people 0.2-0.3 %
  // of the legs' variance, 3.3-3.5 % of the arms', 10.2 % of the torso's, 1.5 % of the root's.
  const std::vector<NodeVariance> nodes = DecomposeVariance(clips, ModelView::ThreeD);
  std::map<std::string, double> between;
  for (const NodeVariance& n : nodes) {
    std::printf("%-11s between people %5.1f %%, between walks %5.1f %%, within a walk %5.1f %%\n", n.name.c_str(),
                100 * n.between_bodies / n.total, 100 * n.between_walks / n.total, 100 * n.within_walk / n.total);
    between[n.name] = n.between_bodies / n.total;
    EXPECT_GT(n.between_bodies, 0) << n.name;
  }
  EXPECT_GT(between["torso_head"], 2 * between["left_arm"]);
  EXPECT_GT(between["left_arm"], 5 * between["left_leg"]);
  EXPECT_GT(between["right_arm"], 5 * between["right_leg"]);
  EXPECT_GT(nodes[1].within_walk, 0.8 * nodes[1].total);  // a leg moves most within a walk
}

TEST(Stature, TheMedianOfPlausibleReadingsWithOutliersRejected) {
  // Readings of a 1.70 m person (apparent height 0.9 x stature), one frame that lost the
  // legs (the blob ends at the waist: reads 3044 mm tall after the ground cue), one merged
  // with a shadow.
  std::vector<double> apparent;
  for (double s : {1690.0, 1702.0, 1698.0, 1710.0, 1705.0, 1695.0}) apparent.push_back(0.9 * s);
  apparent.push_back(0.9 * 3044);
  apparent.push_back(0.9 * 1950);
  const StatureEstimate e = EstimateStature(apparent, 0.9, kDefaultStatureMm);
  EXPECT_EQ(e.source, StatureSource::Estimated);
  EXPECT_NEAR(e.stature_mm, 1700, 6);
  EXPECT_EQ(e.frames_used, 6);
  EXPECT_EQ(e.frames_rejected, 2);
  EXPECT_TRUE(e.why_fallback.empty());
}

TEST(Stature, TooFewGoodFramesFallBackAndSayWhy) {
  const std::vector<double> apparent = {0.9 * 3044, 0.9 * 1700, 0.9 * 2900};
  const StatureEstimate e = EstimateStature(apparent, 0.9, 1650);
  EXPECT_EQ(e.source, StatureSource::Fallback);
  EXPECT_DOUBLE_EQ(e.stature_mm, 1650);
  EXPECT_EQ(e.frames_used, 1);
  EXPECT_NE(e.why_fallback.find("3 frames showed the whole person"), std::string::npos) << e.why_fallback;
  EXPECT_EQ(EstimateStature({}, 0.9, 1650).source, StatureSource::Fallback);
  EXPECT_EQ(StatureSourceName(StatureSource::Fallback), "fallback");
}

}  // namespace
}  // namespace hdtrack
