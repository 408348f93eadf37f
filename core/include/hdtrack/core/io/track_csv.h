#pragma once
// The track / truth CSV and the 2D landmarks CSV of SPEC section 4.
//
// Track / truth CSV: one row per frame,
//   frame,time_s,status,fitness,pelvis_x,pelvis_y,pelvis_z,...,r_wrist_z
// over the 18 joints in skeleton.h order, world millimetres. status is ok, lost
// or no_person; the coordinates (and the fitness) are empty when there is no
// estimate. `hdtrack track` writes it, `hdtrack synth --truth` writes the same
// columns, `hdtrack eval` reads both.
//
// 2D landmarks CSV: frame,pelvis_u,pelvis_v,...,r_wrist_v in pixels. The writer
// writes all 18 joints; the reader accepts any subset of joints in any order
// (hand-marked data often has only one side of the body) and marks the rest,
// and empty cells, as missing.
//
// Crash safety (SPEC section 6): writers append each row to `<out>.partial` and
// flush it at once, so every finished row is on disk whatever happens next.
// Close() renames `<out>.partial` to `<out>`: a file at the final name is
// complete. A writer destroyed without Close() (an exception, a fault) leaves
// `<out>.partial` in place with a warning; it is a parseable CSV of every
// finished row. Commands handling SIGINT finish the current row and call
// Close(), so an interrupted run keeps its rows under the final name.
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

enum class TrackStatus { Ok, Lost, NoPerson };
std::string_view TrackStatusName(TrackStatus status);  // "ok", "lost", "no_person"
// Empty when the text is not a status name.
std::optional<TrackStatus> TrackStatusFromName(std::string_view name);

struct TrackRow {
  long frame = 0;
  double time_s = 0;
  TrackStatus status = TrackStatus::Ok;
  std::optional<double> fitness;  // the tracker's confidence in [0, 1]; empty when unknown
  std::optional<Pose> pose;       // world mm; empty: no estimate (empty coordinates)
};

// "frame,time_s,status,fitness,pelvis_x,...,r_wrist_z" (no newline).
std::string TrackCsvHeader();
// "frame,pelvis_u,pelvis_v,...,r_wrist_v" (no newline).
std::string LandmarksCsvHeader();

// A CSV written line by line to PartialPath(path) (atomic_file.h), flushed per line, renamed on Close().
class FlushedCsvFile {
 public:
  FlushedCsvFile(const std::string& path, const std::string& header);
  ~FlushedCsvFile();
  FlushedCsvFile(const FlushedCsvFile&) = delete;
  FlushedCsvFile& operator=(const FlushedCsvFile&) = delete;
  void WriteLine(std::string_view line);  // appends '\n' and flushes
  void Close();                           // idempotent
  bool Closed() const { return file_ == nullptr; }
  const std::string& Path() const { return path_; }
  long RowsWritten() const { return rows_; }

 private:
  std::string path_, partial_path_;
  std::FILE* file_ = nullptr;
  long rows_ = 0;
};

class TrackCsvWriter {
 public:
  explicit TrackCsvWriter(const std::string& path);
  // Rows must come in strictly increasing frame order. A row is on disk when Write returns.
  void Write(const TrackRow& row);
  void Close() { file_.Close(); }
  const std::string& Path() const { return file_.Path(); }
  long RowsWritten() const { return file_.RowsWritten(); }

 private:
  FlushedCsvFile file_;
  std::string line_;  // reused formatting buffer
  long last_frame_ = -1;
};

// Reads a whole track / truth CSV. Errors name the file, the line and what was
// expected: wrong header, wrong column count, a malformed number, an unknown
// status, some coordinates of a row empty and others not, an ok row without
// coordinates, a no_person row with coordinates, frames not strictly increasing.
std::vector<TrackRow> ReadTrackCsv(const std::string& path);

// 2D landmarks of one frame: uv.col(j) in pixels, NaN where missing.
struct LandmarkRow {
  long frame = 0;
  Landmarks2d uv = Landmarks2d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool Has(int joint) const { return !std::isnan(uv(0, joint)); }
};

class LandmarksCsvWriter {
 public:
  explicit LandmarksCsvWriter(const std::string& path);
  void Write(const LandmarkRow& row);  // NaN cells are written empty
  void Close() { file_.Close(); }
  const std::string& Path() const { return file_.Path(); }

 private:
  FlushedCsvFile file_;
  std::string line_;
  long last_frame_ = -1;
};

// Reads a 2D landmarks CSV (any subset of the canonical joints as u,v pairs).
// Errors name the file and line: unknown joint column, a u without its v, a
// duplicated joint, a malformed number, half-empty pairs, frames not increasing.
std::vector<LandmarkRow> ReadLandmarksCsv(const std::string& path);

}  // namespace hdtrack
