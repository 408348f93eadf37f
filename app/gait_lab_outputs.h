#pragma once
// The files gait labs read, written beside the track (`hdtrack track`): an OpenSim
// marker file (--trc) and the sagittal joint angles per frame as a CSV (--angles)
// and a plot over time (--angles-plot). Formats: core/trc_export.h, core/joint_angles.h.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "hdtrack/core/joint_angles.h"
#include "hdtrack/core/trc_export.h"

namespace hdtrack::app {

struct GaitLabArgs {
  std::string trc, angles, angles_plot;
};

// Adds --trc, --angles and --angles-plot to `cli`, writing into `args` (which must outlive the parse).
void AddGaitLabOptions(CLI::App* cli, GaitLabArgs& args);

class GaitLabOutputs {
 public:
  void Open(const GaitLabArgs& args, double fps);  // the files named in args; none when all are empty
  void Write(const TrackRow& row);                 // rows in frame order, as the track CSV gets them
  void Close();                                    // writes the TRC and the plot; closes the CSV

 private:
  std::unique_ptr<TrcWriter> trc_;
  std::unique_ptr<GaitAnglesCsvWriter> angles_;
  std::string plot_path_;
  std::vector<GaitAnglesRow> plot_rows_;
};

}  // namespace hdtrack::app
