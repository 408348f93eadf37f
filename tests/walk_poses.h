#pragma once
// Procedural walking poses and a standard side camera for render tests and
// benchmarks (no mocap file needed): a parametric gait cycle (hip, knee, ankle,
// shoulder and elbow angles as smooth functions of the phase) on adult segment
// proportions (Drillis & Contini), placed anywhere on the ground with any heading.
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "hdtrack/core/camera.h"
#include "hdtrack/core/skeleton.h"

namespace hdtrack::test {

// Camera `distance_mm` in front of the walkway (world y = 0), 1 m high, looking along +y; z up.
inline Camera SideViewCamera(int width = 640, int height = 480, double distance_mm = 4900) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const double f = 800.0 * width / 640;
  const Eigen::Vector3d centre(0, -distance_mm, 1000);
  return Camera::Pinhole(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0, r, -r * centre);
}

// One walking pose: `phase` in radians (0 = left heel strike), heading (radians about z,
// 0 = walking along +x), pelvis ground position (x, y), stature in mm.
inline Pose WalkingPose(double phase, double heading, const Eigen::Vector2d& ground_xy, double stature = 1750,
                        double stride_scale = 1.0) {
  const double h = stature;
  const double deg = std::numbers::pi / 180;
  Pose p = Pose::Zero();  // body frame: x forward, y left, z up, pelvis above the origin
  auto set = [&](Joint j, const Eigen::Vector3d& v) { p.col(J(j)) = v; };
  auto at = [&](Joint j) -> Eigen::Vector3d { return p.col(J(j)); };
  // Sagittal direction at angle a from straight down, rotating forward.
  auto down = [](double a) { return Eigen::Vector3d(std::sin(a), 0, -std::cos(a)); };
  const double thigh = 0.245 * h, shank = 0.246 * h, foot = 0.11 * h, ankle_h = 0.039 * h;
  const double pelvis_z = thigh + shank + ankle_h + 0.012 * h * std::cos(2 * phase);
  set(Joint::Pelvis, {0, 0, pelvis_z});
  for (int side = 0; side < 2; ++side) {
    const double ph = phase + side * std::numbers::pi;  // right leg half a cycle later
    const double sign = side == 0 ? 1 : -1;             // left is +y
    const double hip_angle = stride_scale * (22 * deg * std::cos(ph) + 3 * deg);
    const double knee_flex = 8 * deg + 28 * deg * std::max(0.0, std::sin(ph - 0.6)) + 10 * deg * (1 + std::cos(ph + 0.4)) / 2;
    const double foot_pitch = 8 * deg * std::sin(ph + 0.3);
    const Joint hip = side == 0 ? Joint::LHip : Joint::RHip, knee = side == 0 ? Joint::LKnee : Joint::RKnee;
    const Joint ankle = side == 0 ? Joint::LAnkle : Joint::RAnkle, toe = side == 0 ? Joint::LToe : Joint::RToe;
    set(hip, at(Joint::Pelvis) + Eigen::Vector3d(0, sign * 0.05 * h, 0));
    set(knee, at(hip) + thigh * down(hip_angle));
    set(ankle, at(knee) + shank * down(hip_angle - knee_flex));
    set(toe, at(ankle) + foot * Eigen::Vector3d(std::cos(foot_pitch), 0, -0.3 - std::sin(foot_pitch)).normalized());
  }
  // Feet on the ground: the lower ankle at ankle height.
  const double lift = ankle_h - std::min(at(Joint::LAnkle).z(), at(Joint::RAnkle).z());
  p.row(2).array() += lift;
  set(Joint::Thorax, at(Joint::Pelvis) + Eigen::Vector3d(0.01 * h, 0, 0.15 * h));
  set(Joint::Neck, at(Joint::Pelvis) + Eigen::Vector3d(0.02 * h, 0, 0.29 * h));
  set(Joint::Head, at(Joint::Neck) + Eigen::Vector3d(0.01 * h, 0, 0.1 * h));
  for (int side = 0; side < 2; ++side) {
    const double ph = phase + side * std::numbers::pi;
    const double sign = side == 0 ? 1 : -1;
    const double swing = -stride_scale * 18 * deg * std::cos(ph);  // arms swing against the legs
    const double elbow_flex = 15 * deg + 15 * deg * (1 - std::cos(ph)) / 2;
    const Joint shoulder = side == 0 ? Joint::LShoulder : Joint::RShoulder;
    const Joint elbow = side == 0 ? Joint::LElbow : Joint::RElbow, wrist = side == 0 ? Joint::LWrist : Joint::RWrist;
    set(shoulder, at(Joint::Neck) + Eigen::Vector3d(0, sign * 0.1 * h, -0.015 * h));
    set(elbow, at(shoulder) + 0.186 * h * (down(swing) + Eigen::Vector3d(0, sign * 0.08, 0)).normalized());
    set(wrist, at(elbow) + 0.146 * h * down(swing + elbow_flex));
  }
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d offset(ground_xy.x(), ground_xy.y(), 0);
  for (int j = 0; j < kNumJoints; ++j) p.col(j) = rot * p.col(j) + offset;
  return p;
}

// Random walking poses: any phase, any heading, pelvis within `spread_mm` of the origin.
inline std::vector<Pose> RandomWalkingPoses(int count, unsigned seed, double spread_mm = 600, double stature = 1750) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), offset(-spread_mm, spread_mm);
  std::uniform_real_distribution<double> stride(0.6, 1.3);
  std::vector<Pose> poses;
  for (int i = 0; i < count; ++i)
    poses.push_back(WalkingPose(angle(rng), angle(rng), {offset(rng), offset(rng)}, stature, stride(rng)));
  return poses;
}

// A condensation-like batch: candidates around one walker (position within +-80 mm,
// heading within +-0.3 rad, any phase), as the tracker scores them in one frame.
inline std::vector<Pose> CandidateBatch(int count, unsigned seed, double stature = 1750) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi), heading(-0.3, 0.3), offset(-80, 80);
  std::uniform_real_distribution<double> stride(0.7, 1.2);
  std::vector<Pose> poses;
  for (int i = 0; i < count; ++i)
    poses.push_back(WalkingPose(phase(rng), heading(rng), {offset(rng), offset(rng)}, stature, stride(rng)));
  return poses;
}

}  // namespace hdtrack::test
