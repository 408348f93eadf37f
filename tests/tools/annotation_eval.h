#pragma once
// A track against hand annotations of a real clip (tests/data/README.md): the 2D error of the
// tracked joints projected by the camera the track used, in % of the figure's height, per joint
// group; whether the legs are the right way round; and how much of the person the
// segmentation kept. Used by `hdtrack_annotate eval` (scripts/real_footage.sh) and
// test_real_clip.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/io/track_csv.h"

namespace hdtrack::annotate {

// Groups the error is reported by (the 17 annotatable joints: every canonical one but thorax).
enum class JointGroup { Head, Trunk, Arms, Legs };  // head+neck; pelvis, shoulders, hips; elbows, wrists; knees, ankles, toes
inline constexpr int kNumJointGroups = 4;
const char* JointGroupName(JointGroup group);
JointGroup GroupOf(int joint);

struct FrameError {
  long frame = 0;
  bool tracked = false;            // the track has a pose for this frame (any status)
  std::string status;              // the track row's status, "missing" without a row
  double figure_height_px = 0;     // vertical extent of the frame's annotated joints
  double mean_error_px = 0;        // over the frame's annotated joints
  double swapped_legs_error_px = 0;  // leg joints with the track's left and right legs exchanged
  double legs_error_px = 0;          // leg joints as tracked (same joints as above)
  bool legs_right_way_round = false;
};

struct AnnotationErrors {
  std::vector<FrameError> frames;  // one per annotated frame
  long frames_annotated = 0, frames_tracked = 0, frames_legs_right = 0;
  // Mean error / mean figure height (as `hdtrack eval`), in %, over the frames tracked.
  double percent_of_height = 0, median_frame_percent = 0, max_frame_percent = 0;
  std::array<double, kNumJointGroups> group_percent{};
  // Per joint, the mean of (tracked - annotated) in pixels (u right, v down) and how many frames:
  // a systematic offset (a figure whose hips sit too high) shows here, not in the mean error.
  std::array<Eigen::Vector2d, kNumJoints> joint_offset_px{};
  std::array<long, kNumJoints> joint_count{};
  double mean_figure_height_px = 0, mean_error_px = 0;
};

// Frames of `annotations` matched by frame number to `track`; joints projected with `camera`.
AnnotationErrors CompareWithAnnotations(const std::vector<LandmarkRow>& annotations,
                                        const std::vector<TrackRow>& track, const Camera& camera);

// How much of the person the masks (`hdtrack segment --out DIR`: DIR/000123.png) hold.
struct SegmentationCoverage {
  long joints_annotated = 0, joints_in_mask = 0;  // annotated joints within 2 px of a mask pixel
  std::array<long, kNumJoints> joint_outside_mask{};  // per joint, the annotated frames it is outside
  // Whole person: frames from `first` to `last` where the person's mask reaches from the head
  // line to the floor line (both fitted to the annotations over the image column, see .cpp).
  long frames_checked = 0, frames_at_border = 0, frames_whole = 0;
  std::vector<long> frames_not_whole;  // of those checked, not at the border
  double JointsInMaskShare() const { return joints_annotated ? double(joints_in_mask) / joints_annotated : 0; }
  double WholeShare() const {
    const long inside = frames_checked - frames_at_border;
    return inside > 0 ? double(frames_whole) / inside : 0;
  }
};

SegmentationCoverage MeasureSegmentation(const std::vector<LandmarkRow>& annotations, const std::string& masks_dir,
                                         long first_frame, long last_frame);

// Human-readable summary and JSON of both (for the script and the docs).
std::string Summary(const AnnotationErrors& errors, const std::optional<SegmentationCoverage>& coverage);
std::string Json(const AnnotationErrors& errors, const std::optional<SegmentationCoverage>& coverage);

}  // namespace hdtrack::annotate
