#include "hdtrack/render/body_model.h"

#include <Eigen/Geometry>

namespace hdtrack::render {
namespace {

constexpr std::array<std::string_view, kNumCones> kPieceNames = {
    "l_thigh", "l_shank", "l_foot", "r_thigh", "r_shank", "r_foot", "abdomen", "chest", "hip_girdle",
    "shoulder_girdle", "neck", "l_upper_arm", "l_forearm", "l_hand", "r_upper_arm", "r_forearm", "r_hand"};

// Unit vector from a to b; straight up when the two coincide.
Eigen::Vector3d Direction(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double n = d.norm();
  return n > 1e-9 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
}

}  // namespace

std::string_view BodyPieceName(BodyPiece piece) { return kPieceNames.at(static_cast<int>(piece)); }

Part BodyPiecePart(BodyPiece piece) {
  switch (piece) {
    case BodyPiece::LThigh: case BodyPiece::LShank: case BodyPiece::LFoot: return Part::LeftLeg;
    case BodyPiece::RThigh: case BodyPiece::RShank: case BodyPiece::RFoot: return Part::RightLeg;
    case BodyPiece::LUpperArm: case BodyPiece::LForearm: case BodyPiece::LHand: return Part::LeftArm;
    case BodyPiece::RUpperArm: case BodyPiece::RForearm: case BodyPiece::RHand: return Part::RightArm;
    default: return Part::TorsoHead;
  }
}

void BuildBody(const Pose& pose, const BodyShape& shape, BodyGeometry& body) {
  const BodyRatios& k = shape.ratios;
  const double s = shape.stature_mm;
  auto at = [&](Joint j) -> Eigen::Vector3d { return pose.col(J(j)); };
  auto cone = [&](BodyPiece piece, const Eigen::Vector3d& p0, double ratio0, const Eigen::Vector3d& p1, double ratio1) {
    Cone& c = body.cones[static_cast<int>(piece)];
    c.p0 = p0;
    c.p1 = p1;
    const Part part = BodyPiecePart(piece);
    const double width = part == Part::LeftLeg || part == Part::RightLeg  ? shape.widths.legs
                         : part == Part::LeftArm || part == Part::RightArm ? shape.widths.arms
                                                                           : shape.widths.torso;
    c.r0 = ratio0 * s * width;
    c.r1 = ratio1 * s * width;
  };
  cone(BodyPiece::LThigh, at(Joint::LHip), k.thigh_top, at(Joint::LKnee), k.knee);
  cone(BodyPiece::LShank, at(Joint::LKnee), k.knee, at(Joint::LAnkle), k.ankle);
  cone(BodyPiece::LFoot, at(Joint::LAnkle), k.ankle, at(Joint::LToe), k.toe);
  cone(BodyPiece::RThigh, at(Joint::RHip), k.thigh_top, at(Joint::RKnee), k.knee);
  cone(BodyPiece::RShank, at(Joint::RKnee), k.knee, at(Joint::RAnkle), k.ankle);
  cone(BodyPiece::RFoot, at(Joint::RAnkle), k.ankle, at(Joint::RToe), k.toe);
  cone(BodyPiece::Abdomen, at(Joint::Pelvis), k.pelvis, at(Joint::Thorax), k.thorax);
  cone(BodyPiece::Chest, at(Joint::Thorax), k.thorax, at(Joint::Neck), k.chest_top);
  cone(BodyPiece::HipGirdle, at(Joint::LHip), k.hip_girdle, at(Joint::RHip), k.hip_girdle);
  cone(BodyPiece::ShoulderGirdle, at(Joint::LShoulder), k.shoulder_girdle, at(Joint::RShoulder), k.shoulder_girdle);

  body.head.centre = at(Joint::Head);
  body.head.radius = k.head_radius * s;
  cone(BodyPiece::Neck, at(Joint::Neck), k.neck, body.head.centre, k.neck);

  cone(BodyPiece::LUpperArm, at(Joint::LShoulder), k.upper_arm_top, at(Joint::LElbow), k.elbow);
  cone(BodyPiece::LForearm, at(Joint::LElbow), k.elbow, at(Joint::LWrist), k.wrist);
  cone(BodyPiece::LHand, at(Joint::LWrist), k.wrist,
       at(Joint::LWrist) + Direction(at(Joint::LElbow), at(Joint::LWrist)) * (k.hand_length * s), k.hand_tip);
  cone(BodyPiece::RUpperArm, at(Joint::RShoulder), k.upper_arm_top, at(Joint::RElbow), k.elbow);
  cone(BodyPiece::RForearm, at(Joint::RElbow), k.elbow, at(Joint::RWrist), k.wrist);
  cone(BodyPiece::RHand, at(Joint::RWrist), k.wrist,
       at(Joint::RWrist) + Direction(at(Joint::RElbow), at(Joint::RWrist)) * (k.hand_length * s), k.hand_tip);
}

BodyGeometry BuildBody(const Pose& pose, const BodyShape& shape) {
  BodyGeometry body;
  BuildBody(pose, shape, body);
  return body;
}

}  // namespace hdtrack::render
