#include <gtest/gtest.h>

#include <set>

#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

TEST(Skeleton, NamesRoundTripInSpecOrder) {
  const char* expected[] = {"pelvis", "l_hip", "l_knee", "l_ankle", "l_toe", "r_hip", "r_knee", "r_ankle", "r_toe",
                            "thorax", "neck", "head", "l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow",
                            "r_wrist"};
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(JointName(j), expected[j]);
    EXPECT_EQ(JointFromName(expected[j]), j);
  }
  EXPECT_EQ(JointFromName("nose"), -1);
}

TEST(Skeleton, BonesFormATreeRootedAtThePelvis) {
  EXPECT_EQ(Bones().size(), static_cast<size_t>(kNumJoints - 1));
  for (int j = 1; j < kNumJoints; ++j) {
    int steps = 0, k = j;
    while (k != J(Joint::Pelvis) && steps < kNumJoints) k = JointParent(k), ++steps;
    EXPECT_EQ(k, J(Joint::Pelvis)) << JointName(j);
  }
  EXPECT_EQ(JointParent(J(Joint::LKnee)), J(Joint::LHip));
  EXPECT_EQ(JointParent(J(Joint::RWrist)), J(Joint::RElbow));
}

TEST(Skeleton, ChildPartsPartitionTheJoints) {
  std::multiset<int> seen;
  for (int p = 1; p < kNumParts; ++p)
    for (int j : PartJoints(static_cast<Part>(p))) seen.insert(j);
  EXPECT_EQ(seen.size(), static_cast<size_t>(kNumJoints));
  for (int j = 0; j < kNumJoints; ++j) EXPECT_EQ(seen.count(j), 1u) << JointName(j);
  EXPECT_EQ(PartJoints(Part::Root).size(), static_cast<size_t>(kNumJoints));
  EXPECT_EQ(PartName(Part::TorsoHead), "torso_head");
}

}  // namespace hdtrack
