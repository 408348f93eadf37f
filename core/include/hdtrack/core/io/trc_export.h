#pragma once
// OpenSim marker files (.trc) of a track, in the layout Pose2Sim and Sports2D write,
// so that OpenSim's scaling and inverse kinematics run on it (`hdtrack track --trc`).
//
//   PathFileType<TAB>4<TAB>(X/Y/Z)<TAB><file name>
//   DataRate CameraRate NumFrames NumMarkers Units OrigDataRate OrigDataStartFrame OrigNumFrames
//   <fps> <fps> <rows> 18 m <fps> <first Frame#> <rows>
//   Frame# Time <marker 1> "" "" <marker 2> ...
//   "" "" X1 Y1 Z1 X2 Y2 Z2 ...
//   one tab-separated row per track row: Frame# = frame + 1, Time = time_s, markers in metres
//
// Markers are the 18 landmarks, named as Pose2Sim names the same points (Hip is the
// hip midpoint; Thorax and the toes, which Pose2Sim's sets lack, keep hdtrack's
// meaning). Axes as OpenSim expects them: Y up, X = world x, Z = -world y (hdtrack's
// world is z up; a walk along world +x is along TRC +X with the person's right
// towards +Z). A row without an estimate has empty marker cells (OpenSim reads NaN).
// The file is written whole at Close() (the header counts the rows) through a
// temporary file renamed when complete.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/core/io/track_csv.h"

namespace hdtrack {

// The TRC marker name of a joint (Joint order).
std::string_view TrcMarkerName(int joint);
// World mm (z up) to TRC metres (Y up) and back.
Eigen::Vector3d WorldMmToTrc(const Eigen::Vector3d& world_mm);

class TrcWriter {
 public:
  TrcWriter(const std::string& path, double fps);
  void Write(const TrackRow& row);  // rows in increasing frame order
  void Close();                     // writes the file; idempotent
  const std::string& Path() const { return path_; }

 private:
  std::string path_;
  double fps_;
  std::vector<TrackRow> rows_;
  bool closed_ = false;
};

// A TRC file as read back (any marker set, X/Y/Z columns).
struct TrcFile {
  double data_rate = 0, camera_rate = 0, orig_data_rate = 0;
  long num_frames = 0, orig_data_start_frame = 0, orig_num_frames = 0;
  std::string units;
  std::vector<std::string> markers;
  struct Row {
    long frame = 0;
    double time_s = 0;
    Eigen::Matrix3Xd xyz;  // one column per marker; NaN where the cells are empty
  };
  std::vector<Row> rows;
};
// Errors name the file and line: a missing header line or field, a marker row that
// does not match the names, a row with the wrong number of cells, a malformed number,
// NumFrames not matching the rows.
TrcFile ReadTrc(const std::string& path);

}  // namespace hdtrack
