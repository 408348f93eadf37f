#pragma once
// The person's own shape from a window of tracked frames (beyond the paper; issue 12
// item 2). The window's tracked poses are kept with their observations (the scorer keeps
// each frame's foreground, PoseScorer::KeepObservation); a candidate shape re-places every
// pose with the shape's bone lengths (Retarget, the lowest foot kept on the ground) and
// draws it with the shape's widths, and its cost is the silhouette mismatch summed over the
// window's frames (the worst `trim` share of frames at the start shape left out: a frame
// where the segmentation or the pose failed says nothing of the shape).
//
// The search is a diagonal trust-region Newton over 10 directions in the space of the
// factors of person_shape.h (the leg's length and its thigh/shank split, the torso, the
// arm's length and its split, shoulder and hip width, the three widths): each iteration
// weighs, frame by frame in one batch, the shape and the shape moved by +-step along each
// direction (21 candidates a frame); the shape moves along every direction to the minimum
// of the parabola through its three costs, clamped to +-step (a direction that neither
// probe improves halves its step); when the moved shape costs more than the best single
// probe, the best probe is taken and every step halves. The factors stay within their
// plausible ranges. The cost adds a prior (ShapeEstimateOptions::prior_px). About 2 frames'
// tracking work per iteration over 60 frames.
#include <span>

#include "hdtrack/core/body/person_shape.h"
#include "hdtrack/core/tracking/pose_scorer.h"

namespace hdtrack {

struct ShapeEstimateOptions {
  int iterations = 12;
  double length_step = 0.04;  // first step of the length factors
  double width_step = 0.08;   // first step of the width factors
  double trim = 0.2;          // share of the window's frames left out (the worst at the start shape)
  bool keep_feet = true;      // re-placed poses keep their lowest foot's height (ground contact)
  // A Gaussian prior around the average build (every factor 1): this many pixels of mismatch
  // per frame used at one ShapeParameterSigma from it, so that a factor the silhouettes
  // barely see (an arm's width, with the arm's pose a little off) stays near 1.
  double prior_px = 1;
};

struct ShapeEstimateResult {
  PersonShape shape;
  double start_cost = 0, cost = 0;  // summed over the frames used (and the prior), at the start and at the result
  int frames_used = 0;
};

// poses[f] was tracked on the observation kept in slots[f]; `reference` is the model's
// bone lengths at the person's stature (person_shape.h ShapeBoneLengths). Throws
// hdtrack::Error when the spans differ in size or are empty.
ShapeEstimateResult EstimateShape(const BoneLengths& reference, std::span<const Pose> poses,
                                  std::span<const int> slots, const PersonShape& start, PoseScorer& scorer,
                                  const ShapeEstimateOptions& options = {});

}  // namespace hdtrack
