#pragma once
// Tracking accuracy (`hdtrack eval`): a track CSV against a truth CSV, frames
// matched by frame index.
//
// 3D: MPJPE, the mean per-joint position error ||estimate_j - truth_j|| in mm,
// over all joints and per part (skeleton.h parts; "root" = all joints), both
// absolute (world frame) and pelvis-aligned (each pose's pelvis subtracted
// first, so only the articulation is judged).
// 2D (when a projection is given): the mean distance in pixels between the
// projected estimated and truth joints, and that error as a share of the figure
// height: mean error / mean truth figure height (the vertical extent of the
// projected truth joints), as the paper reports "3.8 px with a 160 px figure".
//
// Legs swapped: seen from the side a walker and its mirror image (the other leg nearer)
// cast nearly the same silhouette. A frame's legs are swapped when the estimate's knees,
// ankles and toes (pelvis-aligned) lie nearer the truth's with left and right exchanged
// than the truth's own.
//
// Counting: a truth frame "has a person" when its row has coordinates. Of those,
// "estimated" frames have estimate coordinates (any status) and are the frames
// errors are averaged over; "tracked" frames have status ok. tracked % =
// tracked / frames with a person. Truth frames without an estimate row count as
// not estimated. Estimate rows saying ok on a truth frame without a person are
// false positives.
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "hdtrack/core/body/projection.h"
#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/core/io/track_csv.h"

namespace hdtrack {

// Mean per-joint distance over the given joints (all when empty).
double MeanJointError(const Pose& estimate, const Pose& truth, std::span<const int> joints = {});
// Pose with its pelvis moved to the origin.
Pose PelvisAligned(const Pose& pose);

struct ErrorStats {
  double mean = 0, stddev = 0, median = 0, max = 0;
  long count = 0;
};
ErrorStats Summarise(const std::vector<double>& values);  // NaN entries are skipped

struct FrameEvaluation {
  long frame = 0;
  double time_s = 0;
  std::optional<TrackStatus> estimate_status;  // empty: no estimate row for this frame
  bool has_person = false;                     // truth has coordinates
  bool has_estimate = false;                   // both have coordinates: errors below are set
  double mpjpe_mm = NAN, mpjpe_aligned_mm = NAN;
  std::array<double, kNumParts> part_mm{}, part_aligned_mm{};
  std::array<double, kNumJoints> joint_mm{};   // absolute, per joint
  double error_px = NAN, figure_height_px = NAN;
  bool legs_swapped = false;
};

struct Evaluation {
  long truth_rows = 0, estimate_rows = 0;
  long frames_with_person = 0, frames_estimated = 0, frames_tracked = 0;
  long frames_lost = 0, frames_no_person_reported = 0;  // on frames with a person
  long false_positives = 0;          // estimate ok where truth has no person
  long frames_legs_swapped = 0;      // of the frames estimated
  long estimate_rows_unmatched = 0;  // estimate rows with no truth row
  double tracked_percent = 0;        // tracked / with person
  ErrorStats mpjpe_mm, mpjpe_aligned_mm;
  std::array<ErrorStats, kNumParts> part_mm{}, part_aligned_mm{};
  std::array<double, kNumJoints> joint_mean_mm{};
  bool has_2d = false;
  ErrorStats error_px, figure_height_px;
  double error_percent_of_height = NAN;
  std::vector<FrameEvaluation> frames;  // one per truth row, in truth order
};

// projection: optional, for the 2D figures.
Evaluation Evaluate(const std::vector<TrackRow>& truth, const std::vector<TrackRow>& estimate,
                    const ImageProjection* projection = nullptr);

}  // namespace hdtrack
