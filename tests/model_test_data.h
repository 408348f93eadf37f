#pragma once
// Synthetic normalised walks for model tests: a simple articulated gait (thigh
// swing, knee bend, counter-swinging arms, torso bob), each clip with its own
// stride amplitudes, cadence and phase, plus measurement noise. Pelvis at the
// origin, facing +x, z up, millimetres — the same convention as real training poses.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "hdtrack/core/hierarchical_model.h"

namespace hdtrack::test {

inline std::vector<TrainingClip> SyntheticWalks(int clips, int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> vary(0.75, 1.25);
  std::uniform_real_distribution<double> phase0(0, 2 * M_PI);
  std::normal_distribution<double> noise(0, 2.0);
  std::vector<TrainingClip> out;
  for (int c = 0; c < clips; ++c) {
    const double swing = 0.45 * vary(rng), bend = 0.9 * vary(rng), arm = 0.35 * vary(rng);
    const double cadence = 2 * M_PI / (30 * vary(rng));  // about a stride per second at 30 fps
    const double start = phase0(rng), elbow_bend = 0.4 * vary(rng), lean = 0.08 * vary(rng);
    TrainingClip clip;
    clip.source = "synthetic-walk-" + std::to_string(c);
    for (int f = 0; f < frames; ++f) {
      const double phi = start + cadence * f;
      Pose p = Pose::Zero();
      auto set = [&](Joint j, const Eigen::Vector3d& v) { p.col(J(j)) = v; };
      auto limb = [](const Eigen::Vector3d& from, double length, double angle) {
        return Eigen::Vector3d(from + length * Eigen::Vector3d(std::sin(angle), 0, -std::cos(angle)));
      };
      const double bob = 15 * std::cos(2 * phi);
      set(Joint::Pelvis, {0, 0, 0});
      set(Joint::Thorax, {250 * std::sin(lean), 0, 250 + bob * 0.2});
      set(Joint::Neck, {480 * std::sin(lean), 0, 480 + bob * 0.2});
      set(Joint::Head, {600 * std::sin(lean) + 20, 0, 600 + bob * 0.2});
      for (int side = 0; side < 2; ++side) {
        const double sign = side == 0 ? 1.0 : -1.0;  // left is +y
        const double leg_phase = phi + side * M_PI;
        const double thigh = swing * std::sin(leg_phase);
        const double knee = bend * std::max(0.0, std::sin(leg_phase + 1.2));
        const Eigen::Vector3d hip(0, 90 * sign, -40);
        const Eigen::Vector3d knee_p = limb(hip, 430, thigh);
        const Eigen::Vector3d ankle = limb(knee_p, 420, thigh - knee);
        const Eigen::Vector3d toe = ankle + Eigen::Vector3d(150 * std::cos(0.3 * knee), 0, -30 + 40 * knee);
        set(side == 0 ? Joint::LHip : Joint::RHip, hip);
        set(side == 0 ? Joint::LKnee : Joint::RKnee, knee_p);
        set(side == 0 ? Joint::LAnkle : Joint::RAnkle, ankle);
        set(side == 0 ? Joint::LToe : Joint::RToe, toe);
        const double shoulder_angle = -arm * std::sin(leg_phase);
        const Eigen::Vector3d shoulder(0, 180 * sign, 440 + bob * 0.2);
        const Eigen::Vector3d elbow = limb(shoulder, 290, shoulder_angle);
        const Eigen::Vector3d wrist = limb(elbow, 260, shoulder_angle + elbow_bend * (1 + std::sin(leg_phase + 0.5)));
        set(side == 0 ? Joint::LShoulder : Joint::RShoulder, shoulder);
        set(side == 0 ? Joint::LElbow : Joint::RElbow, elbow);
        set(side == 0 ? Joint::LWrist : Joint::RWrist, wrist);
      }
      for (int j = 1; j < kNumJoints; ++j)
        for (int r = 0; r < 3; ++r) p(r, j) += noise(rng);
      clip.poses.push_back(p);
    }
    out.push_back(std::move(clip));
  }
  return out;
}

}  // namespace hdtrack::test
