#include "annotation_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/tracking/metrics.h"

namespace hdtrack::annotate {
namespace {

// The track's pose with its left and right legs exchanged (a side view cannot tell them apart
// by outline alone).
Pose WithLegsExchanged(const Pose& pose) {
  Pose out = pose;
  const std::array<std::pair<Joint, Joint>, 4> pairs = {
      {{Joint::LHip, Joint::RHip}, {Joint::LKnee, Joint::RKnee}, {Joint::LAnkle, Joint::RAnkle},
       {Joint::LToe, Joint::RToe}}};
  for (const auto& [left, right] : pairs) {
    out.col(J(left)) = pose.col(J(right));
    out.col(J(right)) = pose.col(J(left));
  }
  return out;
}

bool IsLegJoint(int joint) {
  return joint != J(Joint::Pelvis) && (GroupOf(joint) == JointGroup::Legs || joint == J(Joint::LHip) ||
                                       joint == J(Joint::RHip));
}

double FigureHeight(const LandmarkRow& row) {
  double top = INFINITY, bottom = -INFINITY;
  for (int j = 0; j < kNumJoints; ++j)
    if (row.Has(j)) top = std::min(top, row.uv(1, j)), bottom = std::max(bottom, row.uv(1, j));
  return bottom > top ? bottom - top : 0;
}

struct LegErrors { double as_tracked = 0, exchanged = 0; };

LegErrors LegErrorsOf(const LandmarkRow& row, const Pose& pose, const Camera& camera) {
  const Pose exchanged = WithLegsExchanged(pose);
  LegErrors sums;
  int count = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (!row.Has(j) || !IsLegJoint(j)) continue;
    sums.as_tracked += (camera.Project(pose.col(j)) - row.uv.col(j)).norm();
    sums.exchanged += (camera.Project(exchanged.col(j)) - row.uv.col(j)).norm();
    ++count;
  }
  if (count) sums.as_tracked /= count, sums.exchanged /= count;
  return sums;
}

}  // namespace

const char* JointGroupName(JointGroup group) {
  static const char* names[] = {"head", "trunk", "arms", "legs"};
  return names[static_cast<int>(group)];
}

JointGroup GroupOf(int joint) {
  switch (static_cast<Joint>(joint)) {
    case Joint::Head: case Joint::Neck: return JointGroup::Head;
    case Joint::LElbow: case Joint::LWrist: case Joint::RElbow: case Joint::RWrist: return JointGroup::Arms;
    case Joint::LKnee: case Joint::LAnkle: case Joint::LToe: case Joint::RKnee: case Joint::RAnkle:
    case Joint::RToe: return JointGroup::Legs;
    default: return JointGroup::Trunk;  // pelvis, thorax, shoulders, hips
  }
}

AnnotationErrors CompareWithAnnotations(const std::vector<LandmarkRow>& annotations,
                                        const std::vector<TrackRow>& track, const Camera& camera) {
  std::map<long, const TrackRow*> by_frame;
  for (const auto& row : track) by_frame[row.frame] = &row;
  AnnotationErrors out;
  out.joint_offset_px.fill(Eigen::Vector2d::Zero());
  std::array<double, kNumJointGroups> group_sum{};
  std::array<long, kNumJointGroups> group_count{};
  double error_sum = 0, height_sum = 0;
  long joint_count = 0;
  std::vector<double> frame_percents;
  for (const auto& annotated : annotations) {
    FrameError frame;
    frame.frame = annotated.frame;
    frame.figure_height_px = FigureHeight(annotated);
    const auto found = by_frame.find(annotated.frame);
    frame.status = found == by_frame.end() ? "missing" : std::string(TrackStatusName(found->second->status));
    frame.tracked = found != by_frame.end() && found->second->pose.has_value();
    ++out.frames_annotated;
    if (frame.tracked) {
      const Pose& pose = *found->second->pose;
      int joints = 0;
      for (int j = 0; j < kNumJoints; ++j) {
        if (!annotated.Has(j)) continue;
        const Eigen::Vector2d offset = camera.Project(pose.col(j)) - annotated.uv.col(j);
        const double error = offset.norm();
        out.joint_offset_px[j] += offset;
        ++out.joint_count[j];
        frame.mean_error_px += error;
        group_sum[static_cast<int>(GroupOf(j))] += error;
        ++group_count[static_cast<int>(GroupOf(j))];
        ++joints;
      }
      error_sum += frame.mean_error_px;
      joint_count += joints;
      frame.mean_error_px /= std::max(joints, 1);
      const LegErrors legs = LegErrorsOf(annotated, pose, camera);
      frame.legs_error_px = legs.as_tracked;
      frame.swapped_legs_error_px = legs.exchanged;
      frame.legs_right_way_round = legs.as_tracked < legs.exchanged;
      height_sum += frame.figure_height_px;
      ++out.frames_tracked;
      out.frames_legs_right += frame.legs_right_way_round;
      frame_percents.push_back(100 * frame.mean_error_px / frame.figure_height_px);
    }
    out.frames.push_back(frame);
  }
  for (int j = 0; j < kNumJoints; ++j)
    if (out.joint_count[j]) out.joint_offset_px[j] /= static_cast<double>(out.joint_count[j]);
  if (out.frames_tracked == 0) return out;
  out.mean_figure_height_px = height_sum / out.frames_tracked;
  out.mean_error_px = error_sum / joint_count;
  out.percent_of_height = 100 * out.mean_error_px / out.mean_figure_height_px;
  for (int g = 0; g < kNumJointGroups; ++g)
    out.group_percent[g] = group_count[g] ? 100 * group_sum[g] / group_count[g] / out.mean_figure_height_px : NAN;
  const ErrorStats stats = Summarise(frame_percents);
  out.median_frame_percent = stats.median;
  out.max_frame_percent = stats.max;
  return out;
}

namespace {

// v = a + b u through the annotated frames' points (least squares); a constant with one frame.
struct Line {
  double a = 0, b = 0;
  double At(double u) const { return a + b * u; }
};

Line FitLine(const std::vector<cv::Point2d>& points) {
  double su = 0, sv = 0, suu = 0, suv = 0;
  for (const auto& p : points) su += p.x, sv += p.y, suu += p.x * p.x, suv += p.x * p.y;
  const double n = static_cast<double>(points.size());
  const double det = n * suu - su * su;
  if (points.size() < 2 || std::abs(det) < 1e-9) return {sv / std::max(n, 1.0), 0};
  const double b = (n * suv - su * sv) / det;
  return {(sv - b * su) / n, b};
}

// The head line (head centres) and the floor line (the lower toe: the stance foot's sole),
// fitted over the image column, and the mean figure height.
struct PersonLines {
  Line head, floor;
  double height_px = 0;
};

PersonLines FitPersonLines(const std::vector<LandmarkRow>& annotations) {
  std::vector<cv::Point2d> heads, floors;
  double height_sum = 0;
  for (const auto& row : annotations) {
    if (!row.Has(J(Joint::Head)) || !row.Has(J(Joint::LToe)) || !row.Has(J(Joint::RToe))) continue;
    const double u = row.uv(0, J(Joint::Pelvis));
    heads.emplace_back(u, row.uv(1, J(Joint::Head)));
    floors.emplace_back(u, std::max(row.uv(1, J(Joint::LToe)), row.uv(1, J(Joint::RToe))));
    height_sum += FigureHeight(row);
  }
  if (heads.empty()) throw Error("annotations: no frame has head, l_toe and r_toe (needed for the head and floor lines)");
  return {FitLine(heads), FitLine(floors), height_sum / static_cast<double>(heads.size())};
}

std::string MaskPath(const std::string& dir, long frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06ld.png", frame);
  return (std::filesystem::path(dir) / name).string();
}

cv::Mat LoadMask(const std::string& dir, long frame) {
  const std::string path = MaskPath(dir, frame);
  cv::Mat mask = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (mask.empty()) throw Error(path + ": mask of frame " + std::to_string(frame) + " missing or unreadable (expected "
                                "hdtrack segment --out DIR masks)");
  return mask;
}

bool NearMask(const cv::Mat& mask, const Eigen::Vector2d& uv, int radius) {
  const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
  for (int y = std::max(0, v - radius); y <= std::min(mask.rows - 1, v + radius); ++y)
    for (int x = std::max(0, u - radius); x <= std::min(mask.cols - 1, u + radius); ++x)
      if (mask.at<uint8_t>(y, x) > 127) return true;
  return false;
}

enum class Wholeness { Whole, NotWhole, AtBorder };

// The person: the largest component and whatever foreground lies in its columns (a shoe or
// the hair may come apart from the body). Whole: its top at least 0.05 x height above the head
// line (most of the head above its centre), its bottom within 0.02 x height of the floor line
// (the soles), and no band of rows more than 0.05 x height without foreground in between.
Wholeness JudgeWholeness(const cv::Mat& mask, const PersonLines& lines) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask > 127, labels, stats, centroids, 8);
  int largest = 0;
  for (int i = 1; i < count; ++i)
    if (largest == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = i;
  if (largest == 0) return Wholeness::NotWhole;
  const int margin = static_cast<int>(0.15 * lines.height_px);
  const int x0 = std::max(0, stats.at<int>(largest, cv::CC_STAT_LEFT) - margin);
  const int x1 = std::min(mask.cols - 1, stats.at<int>(largest, cv::CC_STAT_LEFT) +
                                             stats.at<int>(largest, cv::CC_STAT_WIDTH) - 1 + margin);
  int top = mask.rows, bottom = -1, left = mask.cols, right = -1;
  std::vector<uint8_t> row_has(mask.rows, 0);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = x0; x <= x1; ++x)
      if (mask.at<uint8_t>(y, x) > 127) {
        row_has[y] = 1;
        top = std::min(top, y), bottom = std::max(bottom, y), left = std::min(left, x), right = std::max(right, x);
      }
  if (left <= 1 || right >= mask.cols - 2) return Wholeness::AtBorder;
  const double u = centroids.at<double>(largest, 0);
  const bool head_in = top <= lines.head.At(u) - 0.05 * lines.height_px;
  const bool feet_in = bottom >= lines.floor.At(u) - 0.02 * lines.height_px;
  int gap = 0, longest_gap = 0;
  for (int y = top; y <= bottom; ++y) gap = row_has[y] ? 0 : gap + 1, longest_gap = std::max(longest_gap, gap);
  const bool in_one_piece = longest_gap <= 0.05 * lines.height_px;
  return head_in && feet_in && in_one_piece ? Wholeness::Whole : Wholeness::NotWhole;
}

}  // namespace

SegmentationCoverage MeasureSegmentation(const std::vector<LandmarkRow>& annotations, const std::string& masks_dir,
                                         long first_frame, long last_frame) {
  SegmentationCoverage out;
  for (const auto& row : annotations) {
    const cv::Mat mask = LoadMask(masks_dir, row.frame);
    for (int j = 0; j < kNumJoints; ++j) {
      if (!row.Has(j)) continue;
      ++out.joints_annotated;
      const bool inside = NearMask(mask, row.uv.col(j), 2);
      out.joints_in_mask += inside;
      out.joint_outside_mask[j] += !inside;
    }
  }
  const PersonLines lines = FitPersonLines(annotations);
  for (long frame = first_frame; frame <= last_frame; ++frame) {
    ++out.frames_checked;
    switch (JudgeWholeness(LoadMask(masks_dir, frame), lines)) {
      case Wholeness::Whole: ++out.frames_whole; break;
      case Wholeness::AtBorder: ++out.frames_at_border; break;
      case Wholeness::NotWhole: out.frames_not_whole.push_back(frame); break;
    }
  }
  return out;
}

std::string Summary(const AnnotationErrors& errors, const std::optional<SegmentationCoverage>& coverage) {
  std::ostringstream out;
  char line[256];
  out << "frame  status     height_px  error_px  error_%  legs_px  legs_exchanged_px  legs\n";
  for (const auto& f : errors.frames) {
    if (!f.tracked) {
      std::snprintf(line, sizeof line, "%5ld  %-9s  %9.1f  (no pose)\n", f.frame, f.status.c_str(), f.figure_height_px);
    } else {
      std::snprintf(line, sizeof line, "%5ld  %-9s  %9.1f  %8.1f  %7.2f  %7.1f  %17.1f  %s\n", f.frame,
                    f.status.c_str(), f.figure_height_px, f.mean_error_px,
                    100 * f.mean_error_px / f.figure_height_px, f.legs_error_px, f.swapped_legs_error_px,
                    f.legs_right_way_round ? "right way round" : "exchanged");
    }
    out << line;
  }
  std::snprintf(line, sizeof line,
                "2D error: %.2f %% of the figure height (%.1f px of %.1f px; per frame median %.2f %%, max %.2f %%) "
                "over %ld of %ld annotated frames with a pose\n",
                errors.percent_of_height, errors.mean_error_px, errors.mean_figure_height_px,
                errors.median_frame_percent, errors.max_frame_percent, errors.frames_tracked, errors.frames_annotated);
  out << line << "by joint group:";
  for (int g = 0; g < kNumJointGroups; ++g)
    std::snprintf(line, sizeof line, " %s %.2f %%", JointGroupName(static_cast<JointGroup>(g)), errors.group_percent[g]),
        out << line;
  std::snprintf(line, sizeof line, "\nlegs the right way round: %ld of %ld frames\n", errors.frames_legs_right,
                errors.frames_tracked);
  out << line << "mean offset tracked - annotated (u, v px):";
  for (int j = 0; j < kNumJoints; ++j)
    if (errors.joint_count[j])
      std::snprintf(line, sizeof line, " %s %+.0f,%+.0f", std::string(JointName(j)).c_str(),
                    errors.joint_offset_px[j].x(), errors.joint_offset_px[j].y()),
          out << line;
  out << "\n";
  if (coverage) {
    std::snprintf(line, sizeof line,
                  "annotated joints inside the mask (2 px): %ld of %ld (%.1f %%)\n"
                  "whole person segmented: %ld of %ld frames in view (%.1f %%); %ld more touch the image border\n",
                  coverage->joints_in_mask, coverage->joints_annotated, 100 * coverage->JointsInMaskShare(),
                  coverage->frames_whole, coverage->frames_checked - coverage->frames_at_border,
                  100 * coverage->WholeShare(), coverage->frames_at_border);
    out << line << "annotated joints outside the mask (frames):";
    for (int j = 0; j < kNumJoints; ++j)
      if (coverage->joint_outside_mask[j]) out << " " << JointName(j) << " " << coverage->joint_outside_mask[j];
    out << "\n";
  }
  return out.str();
}

std::string Json(const AnnotationErrors& errors, const std::optional<SegmentationCoverage>& coverage) {
  nlohmann::json json;
  json["percent_of_height"] = errors.percent_of_height;
  json["mean_error_px"] = errors.mean_error_px;
  json["mean_figure_height_px"] = errors.mean_figure_height_px;
  json["median_frame_percent"] = errors.median_frame_percent;
  json["max_frame_percent"] = errors.max_frame_percent;
  json["frames_annotated"] = errors.frames_annotated;
  json["frames_with_pose"] = errors.frames_tracked;
  json["frames_legs_right_way_round"] = errors.frames_legs_right;
  for (int g = 0; g < kNumJointGroups; ++g)
    json["group_percent"][JointGroupName(static_cast<JointGroup>(g))] = errors.group_percent[g];
  for (int j = 0; j < kNumJoints; ++j)
    if (errors.joint_count[j])
      json["joint_offset_px"][std::string(JointName(j))] = {errors.joint_offset_px[j].x(), errors.joint_offset_px[j].y()};
  for (const auto& f : errors.frames)
    json["frames"].push_back({{"frame", f.frame}, {"status", f.status}, {"figure_height_px", f.figure_height_px},
                              {"error_px", f.tracked ? f.mean_error_px : NAN},
                              {"legs_right_way_round", f.legs_right_way_round}});
  if (coverage) {
    json["joints_in_mask_share"] = coverage->JointsInMaskShare();
    json["whole_person_share"] = coverage->WholeShare();
    json["frames_in_view"] = coverage->frames_checked - coverage->frames_at_border;
    json["frames_at_border"] = coverage->frames_at_border;
    json["frames_whole"] = coverage->frames_whole;
    json["frames_not_whole"] = coverage->frames_not_whole;
  }
  return json.dump(2);
}

}  // namespace hdtrack::annotate
