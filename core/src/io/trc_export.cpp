#include "hdtrack/core/io/trc_export.h"

#include <array>
#include <filesystem>
#include <fstream>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"
#include "util/text_table.h"

namespace hdtrack {
namespace {

// Joint order (skeleton.h).
constexpr std::array<std::string_view, kNumJoints> kTrcNames = {
    "Hip",    "LHip",      "LKnee",  "LAnkle", "LToe",      "RHip",   "RKnee",  "RAnkle", "RToe",
    "Thorax", "Neck",      "Head",   "LShoulder", "LElbow", "LWrist", "RShoulder", "RElbow", "RWrist",
};
constexpr std::array<std::string_view, 8> kRateFields = {
    "DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"};

std::string FormatRate(double fps) {
  std::string text;
  text::AppendFixed(text, fps, 6);
  while (text.back() == '0') text.pop_back();  // 30, 29.97
  if (text.back() == '.') text.pop_back();
  return text;
}

}  // namespace

std::string_view TrcMarkerName(int joint) { return kTrcNames.at(joint); }

Eigen::Vector3d WorldMmToTrc(const Eigen::Vector3d& world_mm) {
  return Eigen::Vector3d(world_mm.x(), world_mm.z(), -world_mm.y()) / 1000.0;
}

TrcWriter::TrcWriter(const std::string& path, double fps) : path_(path), fps_(fps) {
  if (!(fps > 0)) throw Error(path + ": TRC needs a positive frame rate");
  std::ofstream probe(PartialPath(path));  // fail now, not after the whole track
  if (!probe) throw Error(path + ": cannot write TRC file");
  probe.close();
  std::filesystem::remove(PartialPath(path));
}

void TrcWriter::Write(const TrackRow& row) {
  if (!rows_.empty() && row.frame <= rows_.back().frame)
    throw Error(path_ + ": row for frame " + std::to_string(row.frame) + " written after frame " +
                std::to_string(rows_.back().frame));
  rows_.push_back(row);
}

void TrcWriter::Close() {
  if (closed_) return;
  closed_ = true;
  const long frames = static_cast<long>(rows_.size());
  const long first = rows_.empty() ? 1 : rows_.front().frame + 1;
  const std::string rate = FormatRate(fps_);
  std::string out = "PathFileType\t4\t(X/Y/Z)\t" + std::filesystem::path(path_).filename().string() + "\n";
  for (size_t i = 0; i < kRateFields.size(); ++i) out += std::string(kRateFields[i]) + (i + 1 < kRateFields.size() ? "\t" : "\n");
  out += rate + "\t" + rate + "\t" + std::to_string(frames) + "\t" + std::to_string(kNumJoints) + "\tm\t" + rate + "\t" +
         std::to_string(first) + "\t" + std::to_string(frames) + "\n";
  out += "Frame#\tTime";
  for (int j = 0; j < kNumJoints; ++j) out += "\t" + std::string(kTrcNames[j]) + "\t\t";
  out += "\n\t";
  for (int j = 0; j < kNumJoints; ++j)
    for (const char* axis : {"X", "Y", "Z"}) out += "\t" + std::string(axis) + std::to_string(j + 1);
  out += "\n";
  for (const TrackRow& row : rows_) {
    out += std::to_string(row.frame + 1);
    out += '\t';
    text::AppendFixed(out, row.time_s, 6);
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector3d m = row.pose ? WorldMmToTrc(row.pose->col(j)) : Eigen::Vector3d::Constant(NAN);
      for (int axis = 0; axis < 3; ++axis) {
        out += '\t';
        if (std::isfinite(m(axis))) text::AppendFixed(out, m(axis), 6);  // micrometres
      }
    }
    out += '\n';
  }
  text::WriteFileReplacing(path_, out);
}

TrcFile ReadTrc(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open TRC file");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.emplace_back(text::StripLineEnd(line));
  while (!lines.empty() && lines.back().find_first_not_of("\t ") == std::string::npos) lines.pop_back();
  if (lines.size() < 5) throw Error(path + ": expected the 5 TRC header lines, found " + std::to_string(lines.size()) + " lines");
  if (!lines[0].starts_with("PathFileType\t4\t(X/Y/Z)"))
    throw ErrorAt(path, 1, "expected 'PathFileType<TAB>4<TAB>(X/Y/Z)'");
  std::vector<std::string_view> cells;
  text::Split(lines[1], '\t', cells);
  if (cells.size() != kRateFields.size()) throw ErrorAt(path, 2, "expected the 8 fields DataRate ... OrigNumFrames");
  for (size_t i = 0; i < kRateFields.size(); ++i)
    if (cells[i] != kRateFields[i])
      throw ErrorAt(path, 2, "field " + std::to_string(i + 1) + ": expected '" + std::string(kRateFields[i]) + "', found '" +
                                 std::string(cells[i]) + "'");
  std::vector<std::string_view> values;
  text::Split(lines[2], '\t', values);
  if (values.size() != kRateFields.size()) throw ErrorAt(path, 3, "expected 8 values under the header fields");
  TrcFile trc;
  auto number = [&](int i) { return text::ParseNumber(path, 3, values[i], kRateFields[i]); };
  trc.data_rate = number(0);
  trc.camera_rate = number(1);
  trc.num_frames = static_cast<long>(number(2));
  const long num_markers = static_cast<long>(number(3));
  trc.units = std::string(values[4]);
  trc.orig_data_rate = number(5);
  trc.orig_data_start_frame = static_cast<long>(number(6));
  trc.orig_num_frames = static_cast<long>(number(7));

  text::Split(lines[3], '\t', cells);
  if (cells.size() < 2 || cells[0] != "Frame#" || cells[1] != "Time") throw ErrorAt(path, 4, "expected 'Frame#<TAB>Time' first");
  for (size_t i = 2; i < cells.size(); i += 3) {
    if (cells[i].empty()) throw ErrorAt(path, 4, "expected a marker name in column " + std::to_string(i + 1));
    trc.markers.emplace_back(cells[i]);
  }
  if (static_cast<long>(trc.markers.size()) != num_markers)
    throw ErrorAt(path, 4, "NumMarkers is " + std::to_string(num_markers) + " but " + std::to_string(trc.markers.size()) +
                               " marker names follow");
  text::Split(lines[4], '\t', cells);
  const size_t columns = 2 + 3 * trc.markers.size();
  if (cells.size() != columns) throw ErrorAt(path, 5, "expected " + std::to_string(columns) + " cells (X1 Y1 Z1 ...)");
  for (size_t m = 0; m < trc.markers.size(); ++m)
    for (int axis = 0; axis < 3; ++axis)
      if (cells[2 + 3 * m + axis] != std::string(1, "XYZ"[axis]) + std::to_string(m + 1))
        throw ErrorAt(path, 5, "expected " + std::string(1, "XYZ"[axis]) + std::to_string(m + 1) + " in column " +
                                   std::to_string(3 + 3 * m + axis));

  for (size_t i = 5; i < lines.size(); ++i) {
    const long line = static_cast<long>(i) + 1;
    text::Split(lines[i], '\t', cells);
    if (cells.size() != columns)
      throw ErrorAt(path, line, "expected " + std::to_string(columns) + " cells, found " + std::to_string(cells.size()));
    TrcFile::Row row;
    row.frame = static_cast<long>(text::ParseNumber(path, line, cells[0], "Frame#"));
    row.time_s = text::ParseNumber(path, line, cells[1], "Time");
    row.xyz.resize(3, static_cast<long>(trc.markers.size()));
    for (size_t m = 0; m < trc.markers.size(); ++m)
      for (int axis = 0; axis < 3; ++axis)
        row.xyz(axis, static_cast<long>(m)) = text::ParseNumber(path, line, cells[2 + 3 * m + axis], trc.markers[m], true);
    trc.rows.push_back(std::move(row));
  }
  if (static_cast<long>(trc.rows.size()) != trc.num_frames)
    throw Error(path + ": NumFrames is " + std::to_string(trc.num_frames) + " but " + std::to_string(trc.rows.size()) +
                " rows follow");
  return trc;
}

}  // namespace hdtrack
