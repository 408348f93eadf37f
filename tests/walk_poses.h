#pragma once
// Walking poses (core/model/gait.h's procedural walker, no mocap file needed) and a
// standard side camera for the render tests and benchmarks.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack::test {

// Camera `distance_mm` in front of the walkway (world y = 0), 1 m high, looking along +y, z up.
// At 640x480 a 1.75 m person at y = 0 is about 60 % of the image height.
inline Camera SideViewCamera(int width = 640, int height = 480, double distance_mm = 4900) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const double f = 800.0 * width / 640;
  const Eigen::Vector3d centre(0, -distance_mm, 1000);
  return Camera::Pinhole(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0, r, -r * centre);
}

// One pose of the default walker: time into the walk, heading (0 = along +x) and where it starts.
inline Pose WalkingPose(double t_seconds, double heading = 0, double x_mm = 0, double y_mm = 0) {
  GaitParams g;
  g.heading_rad = heading;
  g.start_x_mm = x_mm;
  g.start_y_mm = y_mm;
  return WalkPose(g, t_seconds);
}

// Random people (RandomGait) at any point of their cycle and any heading, the pelvis
// within `spread_mm` of the world origin.
inline std::vector<Pose> RandomWalkingPoses(int count, unsigned seed, double spread_mm = 600) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), offset(-spread_mm, spread_mm);
  std::vector<Pose> poses;
  for (int i = 0; i < count; ++i) {
    GaitParams g = RandomGait(rng());
    g.heading_rad = angle(rng);
    g.start_x_mm = offset(rng);
    g.start_y_mm = offset(rng);
    poses.push_back(WalkPose(g, 0));
  }
  return poses;
}

// A condensation-like batch as the tracker scores it in one frame: candidates around
// one walker (position within +-80 mm, heading within +-0.3 rad of +x, any phase, varied people).
inline std::vector<Pose> CandidateBatch(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> heading(-0.3, 0.3), offset(-80, 80);
  std::vector<Pose> poses;
  for (int i = 0; i < count; ++i) {
    GaitParams g = RandomGait(rng());
    g.stature_mm = 1750;
    g.heading_rad = heading(rng);
    g.start_x_mm = offset(rng);
    g.start_y_mm = offset(rng);
    poses.push_back(WalkPose(g, 0));
  }
  return poses;
}

}  // namespace hdtrack::test
