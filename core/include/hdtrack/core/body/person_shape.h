#pragma once
// Each person's own shape (beyond the paper; issue 12 item 2): the proportions of their
// skeleton and the volume of their body, relative to the tracking model's build at the
// person's stature. The tracker estimates it from the silhouettes over a window of frames
// (core/tracking/shape_estimate.h) and applies it: candidate poses are retargeted
// (body_build.h Retarget) to the person's bone lengths before they are scored and output,
// and the scorer renders the person's widths (pose_scorer.h SetWidthScales).
#include <array>
#include <string_view>

#include "hdtrack/core/body/body_build.h"

namespace hdtrack {

// Width scales per part of the volumetric body (1 = the renderer's default radii at this
// stature, render/body_model.h BodyRatios): every radius of the part is multiplied.
struct WidthScales {
  double legs = 1;   // thighs, shanks, feet
  double arms = 1;   // upper arms, forearms, hands
  double torso = 1;  // abdomen, chest, hip and shoulder girdles, neck
  bool operator==(const WidthScales&) const = default;
};

struct PersonShape {
  // Length factors on the model's median bones at the person's stature (1 = the model's).
  double thigh = 1, shank = 1;        // hip-knee, knee-ankle (both sides alike)
  double torso = 1;                   // pelvis-thorax-neck-head
  double upper_arm = 1, forearm = 1;  // shoulder-elbow, elbow-wrist
  double shoulder_width = 1;          // neck-shoulder (each side)
  double hip_width = 1;               // pelvis-hip (each side)
  WidthScales widths;
  bool operator==(const PersonShape&) const = default;
};

// The shape as a parameter vector (for the estimation), in this order.
inline constexpr int kShapeParameters = 10;
std::string_view ShapeParameterName(int index);  // "thigh", ..., "leg_width", "arm_width", "torso_width"
double& ShapeParameter(PersonShape& shape, int index);
double ShapeParameter(const PersonShape& shape, int index);
// Plausible adult ranges of each factor (checked when a shape is read or estimated): limb
// and torso lengths +-15 % of the model's build (adult segment lengths at one stature spread
// about +-5 %, two standard deviations +-10 %); shoulder and hip width 0.8 to 1.5 (where
// mocap places the shoulder and hip joints differs between capture set-ups by up to 50 %:
// CMU's hips are 100 mm from the pelvis, the models' about 66); widths 0.7 to 1.5 (lean to
// heavy, and clothes).
double ShapeParameterMin(int index);
double ShapeParameterMax(int index);
// How far from 1 each factor may typically be (the prior of the estimate, wider than the
// population's spread so that it only holds what the silhouettes barely see): limb and torso
// lengths 0.1, shoulder and hip width and the widths 0.2.
double ShapeParameterSigma(int index);
// Every factor clamped into its range.
PersonShape ClampShape(PersonShape shape);
// False with the first factor out of range (or not finite) named in `why`.
bool ShapeIsPlausible(const PersonShape& shape, std::string* why = nullptr);

// The person's bone lengths (Bones() order): `reference` (the model's at the person's
// stature) times the shape's factors; the feet keep the reference.
BoneLengths ShapeBoneLengths(const BoneLengths& reference, const PersonShape& shape);

// The pose with the shape's bone lengths (Retarget, the pelvis kept), moved vertically so
// that its lowest foot landmark stays where the original's was (the feet on the ground).
Pose ApplyBoneLengths(const Pose& pose, const BoneLengths& lengths, bool keep_feet);

}  // namespace hdtrack
