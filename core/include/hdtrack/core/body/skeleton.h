#pragma once
// The canonical landmark set and part hierarchy of SPEC section 2, in one place
// that every module uses. Left and right are the person's own.
#include <Eigen/Core>
#include <array>
#include <span>
#include <string_view>
#include <vector>

namespace hdtrack {

enum class Joint : int {
  Pelvis, LHip, LKnee, LAnkle, LToe, RHip, RKnee, RAnkle, RToe,
  Thorax, Neck, Head, LShoulder, LElbow, LWrist, RShoulder, RElbow, RWrist,
};
inline constexpr int kNumJoints = 18;
inline constexpr int J(Joint j) { return static_cast<int>(j); }

// Names as used in every file (CSV headers, model files), in Joint order.
std::string_view JointName(int joint);
// -1 when the name is not canonical.
int JointFromName(std::string_view name);

// Kinematic parent of each joint (pelvis is the root: -1). Used for bones,
// drawing and BVH export; the model's hierarchy is the part-of tree below.
int JointParent(int joint);

// A bone is a (parent, child) pair; the 17 bones of the tree, in child order.
struct Bone { int parent; int child; };
std::span<const Bone> Bones();

// Part-of hierarchy: the root node covers the whole body, its five children
// the parts. Paper section 4.1 and SPEC section 2.
enum class Part : int { Root, LeftLeg, RightLeg, LeftArm, RightArm, TorsoHead };
inline constexpr int kNumParts = 6;           // including the root
inline constexpr int kNumChildParts = 5;
std::string_view PartName(Part part);
std::span<const int> PartJoints(Part part);   // joints in ascending Joint order

// A pose: one column per joint, x y z (or u v 0 for 2D data), world millimetres
// unless stated. Flattened (column-major) it is the 3N vector p of paper section 2.1.
using Pose = Eigen::Matrix<double, 3, kNumJoints>;
using PoseSequence = std::vector<Pose>;
// 2D landmarks in pixels, one column (u, v) per joint; NaN marks a missing landmark.
using Landmarks2d = Eigen::Matrix<double, 2, kNumJoints>;

// Where the pelvis landmark is (core/io/mocap.h): the midpoint of the hip joints.
inline Eigen::Vector3d HipMidpoint(const Pose& pose) {
  return 0.5 * (pose.col(J(Joint::LHip)) + pose.col(J(Joint::RHip)));
}
// The pelvis' height above the ground over stature, walking: Bandai Namco 0.536,
// CMU 07_01 0.523 (mean over each walk).
inline constexpr double kPelvisHeightPerStature = 0.53;

}  // namespace hdtrack
