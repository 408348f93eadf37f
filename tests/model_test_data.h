#pragma once
// Normalised training clips for model tests from the procedural walker
// (core/model/gait.h): each clip a different random person and style, walking along
// +x, re-centred on the pelvis (the convention of real training poses), with
// 2 mm measurement noise so no node's data is exactly low-rank.
#include <random>
#include <string>
#include <vector>

#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"

namespace hdtrack::test {

inline std::vector<TrainingClip> SyntheticWalks(int clips, int frames, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 2.0);
  std::vector<TrainingClip> out;
  for (int c = 0; c < clips; ++c) {
    GaitParams gait = RandomGait(seed * 1000 + static_cast<std::uint64_t>(c));
    gait.heading_rad = 0;
    TrainingClip clip;
    clip.source = "synthetic-walk-" + std::to_string(c);
    for (Pose p : SynthesizeWalk(gait, frames, 30.0)) {
      p = p.colwise() - Eigen::Vector3d(p.col(J(Joint::Pelvis)));
      for (int j = 1; j < kNumJoints; ++j)
        for (int r = 0; r < 3; ++r) p(r, j) += noise(rng);
      clip.poses.push_back(p);
    }
    out.push_back(std::move(clip));
  }
  return out;
}

}  // namespace hdtrack::test
