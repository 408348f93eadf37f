#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {
namespace {

constexpr std::array<std::string_view, kNumJoints> kJointNames = {
    "pelvis", "l_hip", "l_knee", "l_ankle", "l_toe", "r_hip", "r_knee", "r_ankle", "r_toe",
    "thorax", "neck", "head", "l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist"};

// Shoulders hang from the neck so the shoulder girdle moves with the upper torso.
constexpr std::array<int, kNumJoints> kParents = {
    -1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 10, 10, 12, 13, 10, 15, 16};

constexpr std::array<Bone, kNumJoints - 1> MakeBones() {
  std::array<Bone, kNumJoints - 1> bones{};
  for (int c = 1; c < kNumJoints; ++c) bones[c - 1] = Bone{kParents[c], c};
  return bones;
}
constexpr std::array<Bone, kNumJoints - 1> kBones = MakeBones();

constexpr std::array<int, kNumJoints> kAll = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17};
constexpr std::array<int, 4> kLeftLeg = {1, 2, 3, 4};
constexpr std::array<int, 4> kRightLeg = {5, 6, 7, 8};
constexpr std::array<int, 3> kLeftArm = {12, 13, 14};
constexpr std::array<int, 3> kRightArm = {15, 16, 17};
constexpr std::array<int, 4> kTorsoHead = {0, 9, 10, 11};

constexpr std::array<std::string_view, kNumParts> kPartNames = {
    "root", "left_leg", "right_leg", "left_arm", "right_arm", "torso_head"};

}  // namespace

std::string_view JointName(int joint) { return kJointNames.at(joint); }

int JointFromName(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j)
    if (kJointNames[j] == name) return j;
  return -1;
}

int JointParent(int joint) { return kParents.at(joint); }

std::span<const Bone> Bones() { return kBones; }

std::string_view PartName(Part part) { return kPartNames.at(static_cast<int>(part)); }

std::span<const int> PartJoints(Part part) {
  switch (part) {
    case Part::Root: return kAll;
    case Part::LeftLeg: return kLeftLeg;
    case Part::RightLeg: return kRightLeg;
    case Part::LeftArm: return kLeftArm;
    case Part::RightArm: return kRightArm;
    case Part::TorsoHead: return kTorsoHead;
  }
  return {};
}

}  // namespace hdtrack
