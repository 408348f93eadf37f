#pragma once
// The volumetric body of paper section 5: a truncated cone (frustum with flat
// circular caps) on each limb segment and for the torso, and a sphere for the
// head, placed on the 18 canonical landmarks. Radii are fractions of stature.
#include <Eigen/Core>
#include <array>
#include <string_view>

#include "hdtrack/core/body/person_shape.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack::render {

// Radii and lengths as fractions of stature. Defaults follow adult anthropometry
// (Drillis & Contini 1966 segment proportions; circumferences of the NASA-STD-3000
// 50th-percentile male divided by 2 pi), rounded; every value can be changed.
// The torso is round in the cone model, so its radius is set by the torso's depth
// (about 0.13 stature) and the hip and shoulder girdles supply the width seen from the front.
struct BodyRatios {
  // Legs: hip -> knee -> ankle -> toe.
  double thigh_top = 0.048, knee = 0.032, ankle = 0.021, toe = 0.015;
  // Arms: shoulder -> elbow -> wrist, and a hand continuing the forearm.
  double upper_arm_top = 0.026, elbow = 0.021, wrist = 0.016, hand_tip = 0.012;
  double hand_length = 0.085;  // wrist to finger tips along the forearm direction
  // Torso: pelvis -> thorax (abdomen) -> neck (chest).
  double pelvis = 0.060, thorax = 0.064, chest_top = 0.056;
  double hip_girdle = 0.050;       // radius of the l_hip - r_hip cone (hip width ~ 0.19 stature)
  double shoulder_girdle = 0.034;  // radius of the l_shoulder - r_shoulder cone
  double neck = 0.028;
  // Head sphere centred on the `head` landmark, which core/io/mocap.h and core/model/gait.h
  // place at the head's centre (about 0.94 of stature), so the sphere reaches the stature.
  double head_radius = 0.06;
};

struct BodyShape {
  double stature_mm = 1750;
  BodyRatios ratios;
  // The person's own widths (core/body/person_shape.h): every radius of the legs, the arms
  // and the torso (girdles and neck included; not the head) multiplied by its part's scale.
  WidthScales widths;
};

struct Cone {  // frustum from p0 (radius r0) to p1 (radius r1), world mm
  Eigen::Vector3d p0, p1;
  double r0 = 0, r1 = 0;
};
struct Sphere {
  Eigen::Vector3d centre;
  double radius = 0;
};

enum class BodyPiece : int {
  LThigh, LShank, LFoot, RThigh, RShank, RFoot,
  Abdomen, Chest, HipGirdle, ShoulderGirdle, Neck,
  LUpperArm, LForearm, LHand, RUpperArm, RForearm, RHand,
};
inline constexpr int kNumCones = 17;

std::string_view BodyPieceName(BodyPiece piece);
// The part of the hierarchy a piece belongs to (girdles and neck: TorsoHead); for colours.
Part BodyPiecePart(BodyPiece piece);

struct BodyGeometry {
  std::array<Cone, kNumCones> cones;  // indexed by BodyPiece
  Sphere head;
};

// Places the cones and the head sphere on a world pose (mm). No allocation.
void BuildBody(const Pose& pose, const BodyShape& shape, BodyGeometry& body);
BodyGeometry BuildBody(const Pose& pose, const BodyShape& shape);

}  // namespace hdtrack::render
