#pragma once
// A procedural walking person: the 18 canonical landmarks driven by periodic
// joint angles (hip and shoulder flexion, a two-hump knee curve, ankle roll-off,
// pelvis bob, sway and yaw). It gives `hdtrack demo` and the tests built-in data
// when no motion capture is at hand; varying GaitParams gives different "people".
#include <cstdint>

#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

struct GaitParams {
  double stature_mm = 1750;
  double cadence_hz = 0.9;        // full gait cycles (two steps) per second
  double stride_scale = 1.0;      // stride length = 0.78 * stature * stride_scale
  double hip_swing_deg = 17.5;    // half range of hip flexion
  double knee_swing_deg = 55;     // peak knee flexion in swing
  double arm_swing_deg = 16;      // half range of shoulder flexion
  double elbow_bend_deg = 18;     // mean elbow flexion
  double torso_lean_deg = 4;      // forward lean
  double arm_abduction_deg = 6;   // arms held away from the body
  double phase = 0;               // radians into the cycle at t = 0
  double heading_rad = 0;         // walking direction: 0 = +x, pi/2 = +y
  double start_x_mm = 0, start_y_mm = 0;
};

// The angles that drive one leg at time t (radians): the thigh forward of straight
// down, the knee's flexion (the shank is at hip - knee from straight down, in the
// body's sagittal plane), and the foot's roll above its flat position.
struct WalkLegAngles { double hip, knee, foot; };
WalkLegAngles WalkLegAnglesAt(const GaitParams& params, double t_seconds, bool left);

// Landmarks at time t seconds, world mm, z up, lowest foot point on z = 0.
Pose WalkPose(const GaitParams& params, double t_seconds);
// `frames` poses sampled at `fps`.
PoseSequence SynthesizeWalk(const GaitParams& params, int frames, double fps);
// A plausible random person and style around the defaults (seeded, reproducible).
GaitParams RandomGait(std::uint64_t seed);

}  // namespace hdtrack
