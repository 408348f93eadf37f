#include "hdtrack/core/model/gait.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace hdtrack {
namespace {

constexpr double kRadPerDeg = M_PI / 180;

// Smooth periodic bump centred at `centre` (fraction of the cycle), in [0, 1].
double Bump(double phase, double centre, double sharpness) {
  return std::exp(sharpness * (std::cos(phase - 2 * M_PI * centre) - 1));
}

// Direction in the body's sagittal plane at `angle` forward of straight down.
Eigen::Vector3d Down(double angle, double abduction = 0, double side = 0) {
  return Eigen::Vector3d(std::sin(angle), side * std::sin(abduction), -std::cos(angle) * std::cos(abduction))
      .normalized();
}

// Angles of one leg at its own phase (0 = heel strike).
WalkLegAngles Leg(const GaitParams& g, double phase) {
  WalkLegAngles a;
  a.hip = (7.5 + g.hip_swing_deg * std::cos(phase)) * kRadPerDeg;
  a.knee = (5 + 12 * Bump(phase, 0.12, 6) + g.knee_swing_deg * Bump(phase, 0.72, 5)) * kRadPerDeg;
  // Foot angle above horizontal: toe up at heel strike, roll-off at push-off.
  a.foot = (12 * Bump(phase, 0.0, 8) - 25 * Bump(phase, 0.58, 10)) * kRadPerDeg;
  return a;
}

}  // namespace

Pose WalkPose(const GaitParams& g, double t) {
  const double s = g.stature_mm;
  const double phase = g.phase + 2 * M_PI * g.cadence_hz * t;
  const double thigh = 0.245 * s, shank = 0.246 * s, ankle_h = 0.039 * s, foot = 0.13 * s;
  const double upper_arm = 0.186 * s, forearm = 0.146 * s;
  const double hip_half_width = 0.048 * s, shoulder_half_width = 0.125 * s;

  // Body frame: x forward, y left, z up; the hips 0.02 s below the origin.
  Pose p = Pose::Zero();
  const double yaw = 4 * kRadPerDeg * std::sin(phase);  // pelvis turns with the forward leg
  const Eigen::Matrix3d pelvis_turn = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d lean = Eigen::AngleAxisd(g.torso_lean_deg * kRadPerDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d shoulder_turn = Eigen::AngleAxisd(-1.5 * yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();

  auto leg = [&](int hip, int knee, int ankle, int toe, double side, double leg_phase) {
    const WalkLegAngles a = Leg(g, leg_phase);
    p.col(hip) = pelvis_turn * Eigen::Vector3d(0, side * hip_half_width, -0.02 * s);
    p.col(knee) = p.col(hip) + thigh * Down(a.hip);
    p.col(ankle) = p.col(knee) + shank * Down(a.hip - a.knee);
    // The flat foot reaches from the ankle forward and down to the ground; it rolls by a.foot.
    const Eigen::Vector3d flat(foot, side * 0.01 * s, -ankle_h);
    p.col(toe) = p.col(ankle) + Eigen::Vector3d(flat.x() * std::cos(a.foot) - flat.z() * std::sin(a.foot), flat.y(),
                                                flat.x() * std::sin(a.foot) + flat.z() * std::cos(a.foot));
  };
  leg(J(Joint::LHip), J(Joint::LKnee), J(Joint::LAnkle), J(Joint::LToe), +1, phase);
  leg(J(Joint::RHip), J(Joint::RKnee), J(Joint::RAnkle), J(Joint::RToe), -1, phase + M_PI);

  const Eigen::Matrix3d upper = lean * shoulder_turn;
  p.col(J(Joint::Thorax)) = upper * Eigen::Vector3d(0, 0, 0.19 * s);
  p.col(J(Joint::Neck)) = upper * Eigen::Vector3d(0, 0, 0.32 * s);
  p.col(J(Joint::Head)) = p.col(J(Joint::Neck)) + lean * Eigen::Vector3d(0.01 * s, 0, 0.06 * s);

  auto arm = [&](int shoulder, int elbow, int wrist, double side, double arm_phase) {
    // The arm swings against the same-side leg.
    const double flex = -g.arm_swing_deg * kRadPerDeg * std::cos(arm_phase);
    const double bend = (g.elbow_bend_deg + 8 * std::cos(arm_phase + M_PI)) * kRadPerDeg;
    p.col(shoulder) = upper * Eigen::Vector3d(0, side * shoulder_half_width, 0.3 * s);
    p.col(elbow) = p.col(shoulder) + upper_arm * Down(flex, g.arm_abduction_deg * kRadPerDeg, side);
    p.col(wrist) = p.col(elbow) + forearm * Down(flex + bend, g.arm_abduction_deg * kRadPerDeg, side);
  };
  arm(J(Joint::LShoulder), J(Joint::LElbow), J(Joint::LWrist), +1, phase);
  arm(J(Joint::RShoulder), J(Joint::RElbow), J(Joint::RWrist), -1, phase + M_PI);
  p.col(J(Joint::Pelvis)) = HipMidpoint(p);  // mocap.h's pelvis, 0.02 s below the body origin

  // Lateral sway over the stance leg; the lowest foot point stands on the ground.
  const Eigen::Vector3d sway(0, -0.012 * s * std::sin(phase), 0);
  double lowest = 0;
  for (int j : {J(Joint::LAnkle), J(Joint::RAnkle)}) lowest = std::min(lowest, p(2, j) - ankle_h);
  for (int j : {J(Joint::LToe), J(Joint::RToe)}) lowest = std::min(lowest, p(2, j));

  const double speed = 0.78 * s * g.stride_scale * g.cadence_hz;  // mm/s
  const Eigen::Matrix3d heading = Eigen::AngleAxisd(g.heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d origin(g.start_x_mm, g.start_y_mm, -lowest);
  const Eigen::Vector3d travel = heading * Eigen::Vector3d(speed * t, 0, 0);
  for (int j = 0; j < kNumJoints; ++j) p.col(j) = origin + travel + heading * (p.col(j) + sway);
  return p;
}

WalkLegAngles WalkLegAnglesAt(const GaitParams& g, double t, bool left) {
  const double phase = g.phase + 2 * M_PI * g.cadence_hz * t;
  return Leg(g, left ? phase : phase + M_PI);
}

PoseSequence SynthesizeWalk(const GaitParams& params, int frames, double fps) {
  PoseSequence poses;
  poses.reserve(frames);
  for (int f = 0; f < frames; ++f) poses.push_back(WalkPose(params, f / fps));
  return poses;
}

GaitParams RandomGait(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto around = [&](double mean, double spread) {
    return std::normal_distribution<double>(mean, spread)(rng);
  };
  GaitParams g;
  g.stature_mm = std::clamp(around(1720, 80), 1500.0, 1950.0);
  g.cadence_hz = std::clamp(around(0.9, 0.06), 0.75, 1.05);
  g.stride_scale = std::clamp(around(1.0, 0.07), 0.8, 1.2);
  g.hip_swing_deg = around(17.5, 2);
  g.knee_swing_deg = around(55, 5);
  g.arm_swing_deg = std::clamp(around(16, 5), 4.0, 30.0);
  g.elbow_bend_deg = std::clamp(around(18, 6), 5.0, 40.0);
  g.torso_lean_deg = around(4, 2);
  g.arm_abduction_deg = std::clamp(around(6, 2), 2.0, 12.0);
  g.phase = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
  return g;
}

}  // namespace hdtrack
