#pragma once
// The files gait labs read, written beside the track (`hdtrack track`): an OpenSim
// marker file (--trc) and the sagittal joint angles per frame as a CSV (--angles)
// and a plot over time (--angles-plot). Formats: core/io/trc_export.h, core/tracking/joint_angles.h;
// the writers are the pipeline's outputs (hdtrack/pipeline/track_outputs.h).
#include <CLI/CLI.hpp>
#include <string>

#include "hdtrack/pipeline/track_session.h"

namespace hdtrack::app {

struct GaitLabArgs {
  std::string trc, angles, angles_plot;
};

// Adds --trc, --angles and --angles-plot to `cli`, writing into `args` (which must outlive the parse).
void AddGaitLabOptions(CLI::App* cli, GaitLabArgs& args);

// The outputs the options name (none when all are empty).
void AddGaitLabOutputs(const GaitLabArgs& args, pipeline::TrackSession& session);

}  // namespace hdtrack::app
