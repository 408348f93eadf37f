#include "hdtrack/core/tracking/joint_angles.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"
#include "util/text_table.h"

namespace hdtrack {
namespace {

constexpr std::array<std::string_view, kNumGaitAngles> kAngleNames = {
    "l_hip_flexion", "l_knee_flexion", "l_ankle_dorsiflexion", "r_hip_flexion",
    "r_knee_flexion", "r_ankle_dorsiflexion", "trunk_lean"};
constexpr double kDegPerRad = 180 / M_PI;

// The sagittal plane's axes: forward (horizontal, perpendicular to the hip line) and up.
struct Sagittal {
  Eigen::Vector3d forward, up = Eigen::Vector3d::UnitZ();
  double Forward(const Eigen::Vector3d& v) const { return forward.dot(v); }
  double Up(const Eigen::Vector3d& v) const { return up.dot(v); }
  // Angle of v from straight down, positive with its end forward.
  double FromDown(const Eigen::Vector3d& v) const { return std::atan2(Forward(v), -Up(v)); }
};

std::string AnglesHeader() {
  std::string header =
      "# hdtrack joint angles in degrees, one row per frame; empty cells: no estimate.\n"
      "# Sagittal plane: up = world +z, forward = horizontal perpendicular to the hip line (left hip - right hip),\n"
      "# the way the person faces; segments are projected on it. thigh = hip->knee and shank = knee->ankle angles\n"
      "# from straight down (+ = distal end forward); trunk = pelvis->neck angle from straight up; foot = ankle->toe\n"
      "# angle above horizontal (+ = toe up).\n"
      "# trunk_lean = trunk angle, + = leaning forward.\n"
      "# <side>_hip_flexion = thigh + trunk_lean (thigh against the trunk's line continued down), + = flexion.\n"
      "# <side>_knee_flexion = thigh - shank, 0 = straight, + = flexion.\n"
      "# <side>_ankle_dorsiflexion = foot - shank, 0 = ankle->toe perpendicular to the shank, + = dorsiflexion,\n"
      "# - = plantarflexion (the toe landmark is below the ankle: standing reads about -15 to -20).\n"
      "frame,time_s,status";
  for (std::string_view name : kAngleNames) header += "," + std::string(name);
  return header;
}

}  // namespace

std::string_view GaitAngleName(int angle) { return kAngleNames.at(angle); }

GaitAngles ComputeGaitAngles(const Pose& p) {
  GaitAngles angles;
  angles.fill(NAN);
  Sagittal plane;
  const Eigen::Vector3d left = p.col(J(Joint::LHip)) - p.col(J(Joint::RHip));
  const Eigen::Vector3d forward = left.cross(plane.up);
  if (!forward.allFinite() || forward.norm() < 1e-9) return angles;  // hips one above the other
  plane.forward = forward.normalized();

  const Eigen::Vector3d trunk = p.col(J(Joint::Neck)) - HipMidpoint(p);
  const double lean = std::atan2(plane.Forward(trunk), plane.Up(trunk));
  angles[static_cast<int>(GaitAngle::TrunkLean)] = lean * kDegPerRad;
  auto side = [&](Joint hip, Joint knee, Joint ankle, Joint toe, GaitAngle hip_angle) {
    const double thigh = plane.FromDown(p.col(J(knee)) - p.col(J(hip)));
    const double shank = plane.FromDown(p.col(J(ankle)) - p.col(J(knee)));
    const Eigen::Vector3d foot_v = p.col(J(toe)) - p.col(J(ankle));
    const double foot = std::atan2(plane.Up(foot_v), plane.Forward(foot_v));
    const int first = static_cast<int>(hip_angle);
    angles[first] = std::remainder(thigh + lean, 2 * M_PI) * kDegPerRad;
    angles[first + 1] = std::remainder(thigh - shank, 2 * M_PI) * kDegPerRad;
    angles[first + 2] = std::remainder(foot - shank, 2 * M_PI) * kDegPerRad;
  };
  side(Joint::LHip, Joint::LKnee, Joint::LAnkle, Joint::LToe, GaitAngle::LHipFlexion);
  side(Joint::RHip, Joint::RKnee, Joint::RAnkle, Joint::RToe, GaitAngle::RHipFlexion);
  return angles;
}

GaitAngles ComputeGaitAngles(const TrackRow& row) {
  if (row.pose) return ComputeGaitAngles(*row.pose);
  GaitAngles none;
  none.fill(NAN);
  return none;
}

GaitAngleErrors CompareGaitAngles(const std::vector<TrackRow>& truth, const std::vector<TrackRow>& estimate) {
  GaitAngleErrors errors;
  errors.mean_abs_deg.fill(0);
  std::array<long, kNumGaitAngles> counts{};
  size_t e = 0;
  for (const TrackRow& t : truth) {
    while (e < estimate.size() && estimate[e].frame < t.frame) ++e;
    if (e == estimate.size() || estimate[e].frame != t.frame || !t.pose || !estimate[e].pose) continue;
    ++errors.frames;
    const GaitAngles a = ComputeGaitAngles(*t.pose), b = ComputeGaitAngles(*estimate[e].pose);
    for (int k = 0; k < kNumGaitAngles; ++k)
      if (std::isfinite(a[k]) && std::isfinite(b[k])) {
        errors.mean_abs_deg[k] += std::abs(std::remainder(a[k] - b[k], 360.0));
        ++counts[k];
      }
  }
  for (int k = 0; k < kNumGaitAngles; ++k) errors.mean_abs_deg[k] = counts[k] ? errors.mean_abs_deg[k] / counts[k] : NAN;
  return errors;
}

GaitAnglesCsvWriter::GaitAnglesCsvWriter(const std::string& path) : file_(path, AnglesHeader()) {}

void GaitAnglesCsvWriter::Write(const TrackRow& row, const GaitAngles& angles) {
  line_ = std::to_string(row.frame) + ",";
  text::AppendFixed(line_, row.time_s, 6);
  line_ += ",";
  line_ += TrackStatusName(row.status);
  for (double a : angles) {
    line_ += ',';
    if (std::isfinite(a)) text::AppendFixed(line_, a, 3);
  }
  file_.WriteLine(line_);
}

std::vector<GaitAnglesRow> ReadGaitAnglesCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the angles CSV");
  std::vector<GaitAnglesRow> rows;
  std::vector<std::string_view> cells;
  const std::string header = AnglesHeader();
  const std::string columns = header.substr(header.rfind('\n') + 1);
  bool seen_header = false;
  long line_number = 0;
  for (std::string buffer; std::getline(in, buffer);) {
    ++line_number;
    const std::string_view line = text::StripLineEnd(buffer);
    if (line.empty() || line.starts_with('#')) continue;
    if (!seen_header) {
      if (line != columns) throw ErrorAt(path, line_number, "expected the header '" + columns + "'");
      seen_header = true;
      continue;
    }
    text::Split(line, ',', cells);
    if (cells.size() != 3 + kNumGaitAngles)
      throw ErrorAt(path, line_number, "expected " + std::to_string(3 + kNumGaitAngles) + " cells, found " +
                                           std::to_string(cells.size()));
    GaitAnglesRow row;
    row.frame = static_cast<long>(text::ParseNumber(path, line_number, cells[0], "frame"));
    row.time_s = text::ParseNumber(path, line_number, cells[1], "time_s");
    for (int a = 0; a < kNumGaitAngles; ++a)
      row.angles[a] = text::ParseNumber(path, line_number, cells[3 + a], kAngleNames[a], true);
    rows.push_back(row);
  }
  if (!seen_header) throw Error(path + ": no header line '" + columns + "'");
  return rows;
}

namespace {

struct AnglePanel {
  const char* title;
  std::vector<int> angles;  // left first, then right
};

void DrawAnglePanel(cv::Mat& image, cv::Rect area, const std::vector<GaitAnglesRow>& rows, const AnglePanel& panel) {
  const cv::Scalar axis_colour(60, 60, 60), grid_colour(225, 225, 225);
  const std::array<cv::Scalar, 2> colours = {cv::Scalar(200, 90, 30), cv::Scalar(40, 40, 210)};  // left blue, right red
  double low = INFINITY, high = -INFINITY;
  for (const GaitAnglesRow& r : rows)
    for (int a : panel.angles)
      if (std::isfinite(r.angles[a])) low = std::min(low, r.angles[a]), high = std::max(high, r.angles[a]);
  if (!std::isfinite(low)) low = -10, high = 10;
  // The axis in steps of 10 degrees, zero included.
  low = std::min(0.0, std::floor(low / 10) * 10);
  high = std::max(0.0, std::ceil(high / 10) * 10);
  if (high - low < 20) high = low + 20;
  const double t0 = rows.front().time_s, t1 = std::max(rows.back().time_s, t0 + 1e-3);
  auto x_of = [&](double t) { return area.x + static_cast<int>(std::lround((t - t0) / (t1 - t0) * area.width)); };
  auto y_of = [&](double v) { return area.y + static_cast<int>(std::lround((high - v) / (high - low) * area.height)); };
  const double step = (high - low) > 80 ? 20 : 10;
  for (double v = low; v <= high + 1e-9; v += step) {
    cv::line(image, {area.x, y_of(v)}, {area.x + area.width, y_of(v)}, v == 0 ? axis_colour : grid_colour, 1);
    cv::putText(image, std::to_string(static_cast<int>(v)), {area.x - 40, y_of(v) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                axis_colour, 1, cv::LINE_AA);
  }
  cv::rectangle(image, area, axis_colour, 1);
  cv::putText(image, std::string(panel.title) + " (deg)", {area.x, area.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t k = 0; k < panel.angles.size(); ++k) {
    const int a = panel.angles[k];
    for (size_t i = 1; i < rows.size(); ++i)
      if (std::isfinite(rows[i - 1].angles[a]) && std::isfinite(rows[i].angles[a]))
        cv::line(image, {x_of(rows[i - 1].time_s), y_of(rows[i - 1].angles[a])},
                 {x_of(rows[i].time_s), y_of(rows[i].angles[a])}, colours[k], 2, cv::LINE_AA);
    const std::string label = panel.angles.size() == 1 ? "" : (k == 0 ? "left" : "right");
    if (label.empty()) continue;
    const int lx = area.x + area.width - 150 + 70 * static_cast<int>(k);
    cv::line(image, {lx, area.y - 12}, {lx + 20, area.y - 12}, colours[k], 2, cv::LINE_AA);
    cv::putText(image, label, {lx + 24, area.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis_colour, 1, cv::LINE_AA);
  }
}

}  // namespace

void WriteGaitAnglesPlot(const std::string& path, const std::vector<GaitAnglesRow>& rows) {
  if (rows.empty()) throw Error(path + ": no frames to plot");
  const std::vector<AnglePanel> panels = {
      {"hip flexion", {static_cast<int>(GaitAngle::LHipFlexion), static_cast<int>(GaitAngle::RHipFlexion)}},
      {"knee flexion", {static_cast<int>(GaitAngle::LKneeFlexion), static_cast<int>(GaitAngle::RKneeFlexion)}},
      {"ankle dorsiflexion", {static_cast<int>(GaitAngle::LAnkleDorsiflexion), static_cast<int>(GaitAngle::RAnkleDorsiflexion)}},
      {"trunk lean, + forward", {static_cast<int>(GaitAngle::TrunkLean)}}};
  const int width = 1000, panel_height = 180, margin_left = 60, margin_right = 20, gap = 50, top = 30;
  const int height = top + static_cast<int>(panels.size()) * (panel_height + gap) + 10;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t i = 0; i < panels.size(); ++i)
    DrawAnglePanel(image, cv::Rect(margin_left, top + gap / 2 + static_cast<int>(i) * (panel_height + gap),
                                   width - margin_left - margin_right, panel_height),
                   rows, panels[i]);
  char axis[96];
  std::snprintf(axis, sizeof axis, "time %.2f .. %.2f s", rows.front().time_s, rows.back().time_s);
  cv::putText(image, axis, {margin_left, height - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1,
              cv::LINE_AA);
  WriteImageAtomically(path, image);
}

}  // namespace hdtrack
