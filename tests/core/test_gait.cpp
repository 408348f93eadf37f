#include <gtest/gtest.h>

#include "hdtrack/core/model/gait.h"

namespace hdtrack {
namespace {

double BoneLength(const Pose& p, int a, int b) { return (p.col(a) - p.col(b)).norm(); }

TEST(Gait, BonesKeepTheirLengthAndFeetTouchTheGround) {
  const GaitParams g;
  const PoseSequence walk = SynthesizeWalk(g, 90, 30);
  for (const Bone& bone : Bones()) {
    double lo = 1e9, hi = 0;
    for (const Pose& p : walk) {
      lo = std::min(lo, BoneLength(p, bone.parent, bone.child));
      hi = std::max(hi, BoneLength(p, bone.parent, bone.child));
    }
    EXPECT_LT(hi - lo, 1.0) << JointName(bone.child);
  }
  for (const Pose& p : walk) {
    const double lowest = std::min({p(2, J(Joint::LAnkle)) - 0.039 * g.stature_mm,
                                    p(2, J(Joint::RAnkle)) - 0.039 * g.stature_mm, p(2, J(Joint::LToe)),
                                    p(2, J(Joint::RToe))});
    EXPECT_NEAR(lowest, 0, 1e-6);
    EXPECT_GT(p(2, J(Joint::Head)), 0.85 * g.stature_mm);
    EXPECT_LT(p(2, J(Joint::Head)), 0.97 * g.stature_mm);
  }
}

TEST(Gait, WalksAlongItsHeadingAtTheStrideSpeed) {
  GaitParams g;
  g.heading_rad = M_PI / 2;  // along +y
  const Pose a = WalkPose(g, 0), b = WalkPose(g, 2.0);
  const Eigen::Vector3d moved = b.col(J(Joint::Pelvis)) - a.col(J(Joint::Pelvis));
  const double expected = 0.78 * g.stature_mm * g.cadence_hz * 2.0;
  EXPECT_NEAR(moved.y(), expected, 0.03 * expected);
  EXPECT_NEAR(moved.x(), 0, 40);
  // The person's left is to the left of the walking direction: -x when walking along +y.
  EXPECT_LT(a(0, J(Joint::LShoulder)), a(0, J(Joint::RShoulder)));
}

TEST(Gait, LegsAlternate) {
  const GaitParams g;
  const double half_cycle = 0.5 / g.cadence_hz;
  const Pose a = WalkPose(g, 0.3), b = WalkPose(g, 0.3 + half_cycle);
  const double lead_a = a(0, J(Joint::LAnkle)) - a(0, J(Joint::RAnkle));
  const double lead_b = b(0, J(Joint::LAnkle)) - b(0, J(Joint::RAnkle));
  EXPECT_LT(lead_a * lead_b, 0);  // the leading foot changes sides every step
}

TEST(Gait, RandomGaitsAreReproducibleAndDiffer) {
  const GaitParams a = RandomGait(7), b = RandomGait(7), c = RandomGait(8);
  EXPECT_EQ(a.stature_mm, b.stature_mm);
  EXPECT_NE(a.stature_mm, c.stature_mm);
}

}  // namespace
}  // namespace hdtrack
