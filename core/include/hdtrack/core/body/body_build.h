#pragma once
// People in the training data (beyond the paper): each captured walk is of one body, a
// build that no walk changes (its bone lengths), and several walks may share one (the
// Bandai Namco actors were retargeted to a single skeleton; each CMU subject has their own).
// Training on many people needs to know which walks are which body: to say how much of the
// variance of each node lies between people, between walks of one person and within a walk,
// and to show every walk on other bodies (retargeting) so that the model learns the builds
// apart from the motions.
#include <array>
#include <string>
#include <vector>

#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

// Every pose is scaled to this stature before training: a person's size is the tracker's
// stature (given or estimated), what the model keeps is their proportions.
inline constexpr double kTrainingStatureMm = 1700.0;

// A build: the length of each of the 17 bones, in Bones() order, mm.
using BoneLengths = std::array<double, kNumJoints - 1>;

// Each bone's median length over the poses (throws hdtrack::Error when there are none).
BoneLengths MedianBoneLengths(const PoseSequence& poses);

// The pose with every bone set to `lengths` along its own direction, parents first (Bones()
// lists a parent before its children), the pelvis kept: the same movement by another build.
Pose Retarget(const Pose& pose, const BoneLengths& lengths);

// Body ids for builds: two builds are one body when each limb bone (thigh, shank, upper arm,
// forearm; the trunk's landmarks move with posture) agrees within `tolerance` (a share of
// the longer length); ids count from 0 in order of first appearance.
std::vector<int> GroupBodies(const std::vector<BoneLengths>& builds, double tolerance = 0.03);

// Sets each clip's body from its build (MedianBoneLengths, GroupBodies) and returns the
// number of bodies.
int AssignBodies(std::vector<TrainingClip>& clips);

// Where a node's variance lies, by the law of total variance over its vectors v (every
// frame of every clip, each frame weighing the same), with means over a walk (c), a body (b)
// and all frames (g):
//   total = sum |v - g|^2 / N = within_walk + between_walks + between_bodies,
//   within_walk    = sum_c sum_{v in c} |v - mean_c|^2 / N,
//   between_walks  = sum_c n_c |mean_c - mean_b(c)|^2 / N   (walks of one body),
//   between_bodies = sum_b n_b |mean_b - g|^2 / N.
// In the node's coordinates (mm^2 per vector, summed over its joints' coordinates).
struct NodeVariance {
  std::string name;
  double total = 0, within_walk = 0, between_walks = 0, between_bodies = 0;
};

// One entry per node (Part order), over the clips' normalised 3D poses projected to `view`;
// every clip must have a body id (AssignBodies).
std::vector<NodeVariance> DecomposeVariance(const std::vector<TrainingClip>& clips, ModelView view);

}  // namespace hdtrack
