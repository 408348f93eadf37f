#pragma once
// Training-data augmentation (beyond the paper): copies of each training walk with
// the body built or held otherwise, so that the eigenspaces span people unlike the
// capture actors. Each copy keeps one variation for the whole clip, as a person
// keeps theirs:
//   - shoulders and hips set wider apart (each arm, each leg moved out along the
//     shoulder or hip line; the pelvis stays at the hip midpoint);
//   - the trunk leaning forward or back about the pelvis (thorax, neck, head, arms);
//   - the upper back stooping forward about the thorax (neck, head, arms).
// Why: the Bandai Namco skeleton puts the shoulder joints 0.065 x stature from the
// midline and the hips 0.041 x stature; anthropometry (and CMU's subject, 0.118 and
// 0.064) puts them wider, and styles such as an old person's walk stoop further
// than the training walks do.
#include <cstdint>
#include <vector>

#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

struct BodyVariation {
  double shoulder_widening_mm = 0;  // added to each shoulder's distance from the midline
  double hip_widening_mm = 0;       // ... each hip's
  double lean_deg = 0;              // trunk about the pelvis; forward > 0
  double stoop_deg = 0;             // neck, head and arms about the thorax; forward > 0
};

// The variation applied to a normalised pose (pelvis at the origin, facing +x, z up).
Pose VaryBody(const Pose& normalised, const BodyVariation& variation);

// The mirror image of a normalised pose in its sagittal plane (y -> -y), left and
// right exchanged: the same walk by a person whose left is the actor's right.
Pose MirrorPose(const Pose& normalised);

struct AugmentOptions {
  bool mirror = false;  // add each clip's mirror image (training the root too), before the copies
  int copies = 0;  // varied copies per clip, beside the clip itself
  // Ranges, drawn uniformly; widths as shares of stature.
  double max_shoulder_widening = 0.06;
  double max_hip_widening = 0.025;
  double min_lean_deg = -5, max_lean_deg = 15;
  double max_stoop_deg = 20;
  bool root_too = false;  // the copies train the root and its HMM too, not only the part nodes
  // Each captured clip also retargeted (body_build.h Retarget) onto this many of the other
  // bodies among the clips (clip.body ids; drawn by the seed, all of them when fewer): the
  // same walk by another person's build. These copies train the root too: their motion is real.
  int other_bodies = 0;
  std::uint64_t seed = 1;
};

// clips with their mirror images appended when asked ("<source> (mirrored)"), then
// `copies` varied copies of each of these ("<source> (varied k)"), then each clip on
// `other_bodies` other builds ("<source> (on body k)"); statures_mm[i] is clip i's stature.
std::vector<TrainingClip> AugmentClips(const std::vector<TrainingClip>& clips, const std::vector<double>& statures_mm,
                                       const AugmentOptions& options);

}  // namespace hdtrack
