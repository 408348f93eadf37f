#include "hdtrack/core/io/track_csv.h"

#include <array>
#include <charconv>
#include <filesystem>
#include <fstream>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"

namespace hdtrack {
namespace {

namespace fs = std::filesystem;

constexpr std::array<std::string_view, 3> kStatusNames = {"ok", "lost", "no_person"};
constexpr int kTrackFixedColumns = 4;  // frame, time_s, status, fitness
constexpr int kTrackColumns = kTrackFixedColumns + 3 * kNumJoints;

void AppendNumber(std::string& out, double value, int decimals) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) {  // |value| beyond what fixed notation fits: general format
    end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  }
  // "-0.000" and "0.000" are the same number; write one spelling so equal runs give equal bytes.
  std::string_view text(buffer, end - buffer);
  if (text.starts_with('-') && text.find_first_not_of("-0.") == std::string_view::npos) text.remove_prefix(1);
  out.append(text);
}

void AppendInteger(std::string& out, long value) {
  char buffer[24];
  auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  out.append(buffer, end);
}

// Splits a line at commas into `cells` (views into `line`).
void SplitCells(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string_view TrimCell(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) text.remove_suffix(1);
  return text;
}

// Line-by-line reader that knows where it is, for error messages.
class CsvLines {
 public:
  explicit CsvLines(const std::string& path) : path_(path), in_(path) {
    if (!fs::exists(path)) throw Error(path + ": file not found");
    if (!in_) throw Error(path + ": cannot open for reading");
  }
  // Next non-empty line (BOM and CR stripped); false at the end.
  bool Next(std::string_view& line) {
    while (std::getline(in_, buffer_)) {
      ++line_number_;
      std::string_view view = buffer_;
      if (line_number_ == 1 && view.starts_with("\xEF\xBB\xBF")) view.remove_prefix(3);
      view = TrimCell(view);
      if (view.empty()) continue;
      line = view;
      return true;
    }
    return false;
  }
  Error ErrorHere(const std::string& what) const { return ErrorAt(path_, line_number_, what); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  std::string buffer_;
  long line_number_ = 0;
};

double ParseDouble(const CsvLines& lines, std::string_view cell, std::string_view column) {
  const std::string_view text = TrimCell(cell);
  double value = 0;
  const char* first = text.data();
  if (!text.empty() && text.front() == '+') ++first;
  auto [end, ec] = std::from_chars(first, text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value))
    throw lines.ErrorHere("column '" + std::string(column) + "': expected a number, found '" + std::string(text) + "'");
  return value;
}

long ParseFrame(const CsvLines& lines, std::string_view cell, long previous) {
  const std::string_view text = TrimCell(cell);
  long value = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || value < 0)
    throw lines.ErrorHere("column 'frame': expected a frame index (integer >= 0), found '" + std::string(text) + "'");
  if (value <= previous)
    throw lines.ErrorHere("frame " + std::to_string(value) + " does not follow frame " + std::to_string(previous) +
                          " (frames must be strictly increasing)");
  return value;
}

void CheckIncreasing(const std::string& path, long frame, long& last_frame) {
  if (frame <= last_frame)
    throw Error(path + ": row for frame " + std::to_string(frame) + " written after frame " +
                std::to_string(last_frame) + " (frames must be strictly increasing)");
  last_frame = frame;
}

std::vector<std::string> TrackColumnNames() {
  std::vector<std::string> names = {"frame", "time_s", "status", "fitness"};
  for (int j = 0; j < kNumJoints; ++j)
    for (const char* axis : {"_x", "_y", "_z"}) names.push_back(std::string(JointName(j)) + axis);
  return names;
}

std::string JoinColumns(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) {
    if (!out.empty()) out += ',';
    out += name;
  }
  return out;
}

}  // namespace

std::string_view TrackStatusName(TrackStatus status) { return kStatusNames.at(static_cast<int>(status)); }

std::optional<TrackStatus> TrackStatusFromName(std::string_view name) {
  for (size_t i = 0; i < kStatusNames.size(); ++i)
    if (kStatusNames[i] == name) return static_cast<TrackStatus>(i);
  return std::nullopt;
}

std::string TrackCsvHeader() { return JoinColumns(TrackColumnNames()); }

std::string LandmarksCsvHeader() {
  std::vector<std::string> names = {"frame"};
  for (int j = 0; j < kNumJoints; ++j) {
    names.push_back(std::string(JointName(j)) + "_u");
    names.push_back(std::string(JointName(j)) + "_v");
  }
  return JoinColumns(names);
}

// ---------------------------------------------------------------------------
// FlushedCsvFile

FlushedCsvFile::FlushedCsvFile(const std::string& path, const std::string& header)
    : path_(path), partial_path_(PartialPath(path)) {
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw Error(path + ": cannot write: folder " + parent.string() + " does not exist");
  file_ = std::fopen(partial_path_.c_str(), "wb");
  if (!file_) throw Error(partial_path_ + ": cannot open for writing");
  if (std::fputs(header.c_str(), file_) == EOF || std::fputc('\n', file_) == EOF || std::fflush(file_) != 0) {
    std::fclose(file_);
    throw Error(partial_path_ + ": write failed (disk full?)");
  }
}

FlushedCsvFile::~FlushedCsvFile() {
  if (!file_) return;
  std::fclose(file_);
  LogWarning(path_ + " was not completed: the " + std::to_string(rows_) + " finished rows are kept in " +
             partial_path_);
}

void FlushedCsvFile::WriteLine(std::string_view line) {
  if (!file_) throw Error(path_ + ": write after the file was closed");
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fputc('\n', file_) == EOF ||
      std::fflush(file_) != 0)
    throw Error(partial_path_ + ": write failed (disk full?)");
  ++rows_;
}

void FlushedCsvFile::Close() {
  if (!file_) return;
  const bool flushed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed) throw Error(partial_path_ + ": could not be written completely");
  CommitPartialFile(partial_path_, path_);
}

// ---------------------------------------------------------------------------
// Track CSV

TrackCsvWriter::TrackCsvWriter(const std::string& path) : file_(path, TrackCsvHeader()) {
  line_.reserve(1024);
}

void TrackCsvWriter::Write(const TrackRow& row) {
  CheckIncreasing(file_.Path(), row.frame, last_frame_);
  line_.clear();
  AppendInteger(line_, row.frame);
  line_ += ',';
  AppendNumber(line_, row.time_s, 6);
  line_ += ',';
  line_ += TrackStatusName(row.status);
  line_ += ',';
  if (row.fitness) AppendNumber(line_, *row.fitness, 6);
  for (int j = 0; j < kNumJoints; ++j) {
    for (int axis = 0; axis < 3; ++axis) {
      line_ += ',';
      if (row.pose) AppendNumber(line_, (*row.pose)(axis, j), 3);
    }
  }
  file_.WriteLine(line_);
}

std::vector<TrackRow> ReadTrackCsv(const std::string& path) {
  CsvLines lines(path);
  std::string_view line;
  if (!lines.Next(line)) throw Error(path + ": empty file; expected the header '" + TrackCsvHeader() + "'");
  std::vector<std::string_view> cells;
  SplitCells(line, cells);
  const std::vector<std::string> expected = TrackColumnNames();
  for (size_t c = 0; c < expected.size(); ++c) {
    if (c >= cells.size())
      throw lines.ErrorHere("header has " + std::to_string(cells.size()) + " columns, expected " +
                            std::to_string(expected.size()) + ": '" + TrackCsvHeader() + "'");
    if (TrimCell(cells[c]) != expected[c])
      throw lines.ErrorHere("header column " + std::to_string(c + 1) + " is '" + std::string(TrimCell(cells[c])) +
                            "', expected '" + expected[c] + "' (header: '" + TrackCsvHeader() + "')");
  }
  if (cells.size() != expected.size())
    throw lines.ErrorHere("header has " + std::to_string(cells.size()) + " columns, expected " +
                          std::to_string(expected.size()));

  std::vector<TrackRow> rows;
  long previous = -1;
  while (lines.Next(line)) {
    SplitCells(line, cells);
    if (static_cast<int>(cells.size()) != kTrackColumns)
      throw lines.ErrorHere("row has " + std::to_string(cells.size()) + " columns, expected " +
                            std::to_string(kTrackColumns));
    TrackRow row;
    row.frame = previous = ParseFrame(lines, cells[0], previous);
    row.time_s = ParseDouble(lines, cells[1], "time_s");
    const std::string_view status_text = TrimCell(cells[2]);
    const auto status = TrackStatusFromName(status_text);
    if (!status)
      throw lines.ErrorHere("column 'status': expected ok, lost or no_person, found '" + std::string(status_text) + "'");
    row.status = *status;
    if (!TrimCell(cells[3]).empty()) row.fitness = ParseDouble(lines, cells[3], "fitness");

    int empty = 0;
    for (int c = kTrackFixedColumns; c < kTrackColumns; ++c) empty += TrimCell(cells[c]).empty() ? 1 : 0;
    if (empty != 0 && empty != 3 * kNumJoints)
      throw lines.ErrorHere(std::to_string(empty) + " of the " + std::to_string(3 * kNumJoints) +
                            " coordinates are empty; expected all of them or none");
    if (empty == 0) {
      if (row.status == TrackStatus::NoPerson)
        throw lines.ErrorHere("a no_person row has coordinates; expected them empty");
      Pose pose;
      for (int j = 0; j < kNumJoints; ++j)
        for (int axis = 0; axis < 3; ++axis) {
          const int c = kTrackFixedColumns + 3 * j + axis;
          pose(axis, j) = ParseDouble(lines, cells[c], expected[c]);
        }
      row.pose = pose;
    } else if (row.status == TrackStatus::Ok) {
      throw lines.ErrorHere("an ok row without coordinates; expected 54 numbers (or status lost / no_person)");
    }
    rows.push_back(row);
  }
  return rows;
}

// ---------------------------------------------------------------------------
// 2D landmarks CSV

LandmarksCsvWriter::LandmarksCsvWriter(const std::string& path) : file_(path, LandmarksCsvHeader()) {
  line_.reserve(512);
}

void LandmarksCsvWriter::Write(const LandmarkRow& row) {
  CheckIncreasing(file_.Path(), row.frame, last_frame_);
  line_.clear();
  AppendInteger(line_, row.frame);
  for (int j = 0; j < kNumJoints; ++j) {
    for (int axis = 0; axis < 2; ++axis) {
      line_ += ',';
      if (row.Has(j)) AppendNumber(line_, row.uv(axis, j), 3);
    }
  }
  file_.WriteLine(line_);
}

std::vector<LandmarkRow> ReadLandmarksCsv(const std::string& path) {
  CsvLines lines(path);
  std::string_view line;
  if (!lines.Next(line)) throw Error(path + ": empty file; expected the header '" + LandmarksCsvHeader() + "'");
  std::vector<std::string_view> cells;
  SplitCells(line, cells);
  if (TrimCell(cells[0]) != "frame")
    throw lines.ErrorHere("header column 1 is '" + std::string(TrimCell(cells[0])) + "', expected 'frame'");
  if (cells.size() < 3 || cells.size() % 2 != 1)
    throw lines.ErrorHere("header: expected 'frame' followed by <joint>_u,<joint>_v pairs, e.g. '" +
                          LandmarksCsvHeader() + "'");
  // column_joint[k] = joint of the k-th (u, v) pair.
  std::vector<int> column_joint;
  std::array<bool, kNumJoints> seen{};
  for (size_t c = 1; c < cells.size(); c += 2) {
    const std::string_view u = TrimCell(cells[c]), v = TrimCell(cells[c + 1]);
    if (!u.ends_with("_u") || !v.ends_with("_v") || u.substr(0, u.size() - 2) != v.substr(0, v.size() - 2))
      throw lines.ErrorHere("header columns " + std::to_string(c + 1) + "-" + std::to_string(c + 2) + " are '" +
                            std::string(u) + "," + std::string(v) + "', expected a pair <joint>_u,<joint>_v");
    const std::string_view name = u.substr(0, u.size() - 2);
    const int joint = JointFromName(name);
    if (joint < 0)
      throw lines.ErrorHere("header: unknown joint '" + std::string(name) + "'; expected one of pelvis, l_hip, ..., r_wrist");
    if (seen[joint]) throw lines.ErrorHere("header: joint '" + std::string(name) + "' appears twice");
    seen[joint] = true;
    column_joint.push_back(joint);
  }
  const std::vector<std::string> names(cells.begin(), cells.end());  // cells is reused below

  std::vector<LandmarkRow> rows;
  long previous = -1;
  while (lines.Next(line)) {
    SplitCells(line, cells);
    if (cells.size() != names.size())
      throw lines.ErrorHere("row has " + std::to_string(cells.size()) + " columns, expected " +
                            std::to_string(names.size()) + " as in the header");
    LandmarkRow row;
    row.frame = previous = ParseFrame(lines, cells[0], previous);
    for (size_t k = 0; k < column_joint.size(); ++k) {
      const size_t c = 1 + 2 * k;
      const bool u_empty = TrimCell(cells[c]).empty(), v_empty = TrimCell(cells[c + 1]).empty();
      if (u_empty != v_empty)
        throw lines.ErrorHere("joint '" + std::string(JointName(column_joint[k])) +
                              "': one of u, v is empty; expected both or neither");
      if (u_empty) continue;
      row.uv(0, column_joint[k]) = ParseDouble(lines, cells[c], names[c]);
      row.uv(1, column_joint[k]) = ParseDouble(lines, cells[c + 1], names[c + 1]);
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace hdtrack
