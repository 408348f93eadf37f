#include "hdtrack/core/tracking/metrics.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "hdtrack/core/util/stats.h"

namespace hdtrack {

double MeanJointError(const Pose& estimate, const Pose& truth, std::span<const int> joints) {
  if (joints.empty()) return (estimate - truth).colwise().norm().mean();
  double sum = 0;
  for (int j : joints) sum += (estimate.col(j) - truth.col(j)).norm();
  return sum / static_cast<double>(joints.size());
}

Pose PelvisAligned(const Pose& pose) { return pose.colwise() - pose.col(J(Joint::Pelvis)); }

ErrorStats Summarise(const std::vector<double>& values) {
  std::vector<double> finite;
  finite.reserve(values.size());
  for (double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  ErrorStats stats;
  stats.count = static_cast<long>(finite.size());
  if (finite.empty()) {
    stats.mean = stats.stddev = stats.median = stats.max = NAN;
    return stats;
  }
  double sum = 0;
  for (double v : finite) sum += v;
  stats.mean = sum / finite.size();
  double squares = 0;
  for (double v : finite) squares += (v - stats.mean) * (v - stats.mean);
  stats.stddev = std::sqrt(squares / finite.size());
  stats.max = *std::max_element(finite.begin(), finite.end());
  stats.median = MidpointMedian(std::move(finite));
  return stats;
}

namespace {

// The leg joints below the hips, and each one's counterpart on the other side.
constexpr std::array<Joint, 6> kLowerLegJoints = {Joint::LKnee, Joint::LAnkle, Joint::LToe,
                                                  Joint::RKnee, Joint::RAnkle, Joint::RToe};
constexpr std::array<Joint, 6> kOtherSide = {Joint::RKnee, Joint::RAnkle, Joint::RToe,
                                             Joint::LKnee, Joint::LAnkle, Joint::LToe};

bool LegsSwapped(const Pose& estimate_aligned, const Pose& truth_aligned) {
  double own = 0, exchanged = 0;
  for (std::size_t i = 0; i < kLowerLegJoints.size(); ++i) {
    const auto e = estimate_aligned.col(J(kLowerLegJoints[i]));
    own += (e - truth_aligned.col(J(kLowerLegJoints[i]))).norm();
    exchanged += (e - truth_aligned.col(J(kOtherSide[i]))).norm();
  }
  return exchanged < own;
}

void EvaluateFrame(const Pose& estimate, const Pose& truth, const ImageProjection* projection,
                   FrameEvaluation& out) {
  out.has_estimate = true;
  const Pose estimate_aligned = PelvisAligned(estimate), truth_aligned = PelvisAligned(truth);
  out.mpjpe_mm = MeanJointError(estimate, truth);
  out.mpjpe_aligned_mm = MeanJointError(estimate_aligned, truth_aligned);
  out.legs_swapped = LegsSwapped(estimate_aligned, truth_aligned);
  for (int p = 0; p < kNumParts; ++p) {
    const auto joints = PartJoints(static_cast<Part>(p));
    out.part_mm[p] = MeanJointError(estimate, truth, joints);
    out.part_aligned_mm[p] = MeanJointError(estimate_aligned, truth_aligned, joints);
  }
  for (int j = 0; j < kNumJoints; ++j) out.joint_mm[j] = (estimate.col(j) - truth.col(j)).norm();
  if (projection) {
    Landmarks2d estimate_px, truth_px;
    projection->ProjectPose(estimate, estimate_px);
    projection->ProjectPose(truth, truth_px);
    out.error_px = (estimate_px - truth_px).colwise().norm().mean();
    out.figure_height_px = truth_px.row(1).maxCoeff() - truth_px.row(1).minCoeff();
  }
}

}  // namespace

Evaluation Evaluate(const std::vector<TrackRow>& truth, const std::vector<TrackRow>& estimate,
                    const ImageProjection* projection) {
  Evaluation result;
  result.truth_rows = static_cast<long>(truth.size());
  result.estimate_rows = static_cast<long>(estimate.size());
  result.has_2d = projection != nullptr;

  std::unordered_map<long, const TrackRow*> estimate_by_frame;
  for (const TrackRow& row : estimate) estimate_by_frame[row.frame] = &row;

  std::vector<double> mpjpe, aligned, error_px, height_px;
  std::array<std::vector<double>, kNumParts> part, part_aligned;
  std::array<double, kNumJoints> joint_sum{};
  long matched = 0;
  for (const TrackRow& truth_row : truth) {
    FrameEvaluation frame;
    frame.frame = truth_row.frame;
    frame.time_s = truth_row.time_s;
    frame.has_person = truth_row.pose.has_value();
    const auto found = estimate_by_frame.find(truth_row.frame);
    const TrackRow* estimate_row = found == estimate_by_frame.end() ? nullptr : found->second;
    if (estimate_row) {
      ++matched;
      frame.estimate_status = estimate_row->status;
    }
    if (frame.has_person) {
      ++result.frames_with_person;
      if (estimate_row && estimate_row->status == TrackStatus::Ok) ++result.frames_tracked;
      if (estimate_row && estimate_row->status == TrackStatus::Lost) ++result.frames_lost;
      if (estimate_row && estimate_row->status == TrackStatus::NoPerson) ++result.frames_no_person_reported;
      if (estimate_row && estimate_row->pose) {
        ++result.frames_estimated;
        EvaluateFrame(*estimate_row->pose, *truth_row.pose, projection, frame);
        if (frame.legs_swapped) ++result.frames_legs_swapped;
        mpjpe.push_back(frame.mpjpe_mm);
        aligned.push_back(frame.mpjpe_aligned_mm);
        for (int p = 0; p < kNumParts; ++p) {
          part[p].push_back(frame.part_mm[p]);
          part_aligned[p].push_back(frame.part_aligned_mm[p]);
        }
        for (int j = 0; j < kNumJoints; ++j) joint_sum[j] += frame.joint_mm[j];
        error_px.push_back(frame.error_px);
        height_px.push_back(frame.figure_height_px);
      }
    } else if (estimate_row && estimate_row->status == TrackStatus::Ok) {
      ++result.false_positives;
    }
    result.frames.push_back(frame);
  }
  result.estimate_rows_unmatched = result.estimate_rows - matched;
  result.tracked_percent =
      result.frames_with_person > 0 ? 100.0 * result.frames_tracked / result.frames_with_person : 0.0;
  result.mpjpe_mm = Summarise(mpjpe);
  result.mpjpe_aligned_mm = Summarise(aligned);
  for (int p = 0; p < kNumParts; ++p) {
    result.part_mm[p] = Summarise(part[p]);
    result.part_aligned_mm[p] = Summarise(part_aligned[p]);
  }
  for (int j = 0; j < kNumJoints; ++j)
    result.joint_mean_mm[j] = result.frames_estimated > 0 ? joint_sum[j] / result.frames_estimated : NAN;
  if (projection) {
    result.error_px = Summarise(error_px);
    result.figure_height_px = Summarise(height_px);
    result.error_percent_of_height = 100.0 * result.error_px.mean / result.figure_height_px.mean;
  }
  return result;
}

}  // namespace hdtrack
