#include "gait_lab_outputs.h"

#include "hdtrack/core/log.h"

namespace hdtrack::app {

void AddGaitLabOptions(CLI::App* cli, GaitLabArgs& args) {
  cli->add_option("--trc", args.trc, "OpenSim marker file of the track (Pose2Sim's TRC layout: metres, Y up)");
  cli->add_option("--angles", args.angles,
                  "Hip, knee and ankle flexion (both sides) and trunk lean per frame, degrees (CSV; its header "
                  "defines each angle)");
  cli->add_option("--angles-plot", args.angles_plot, "PNG plot of those angles over time");
}

void GaitLabOutputs::Open(const GaitLabArgs& args, double fps) {
  if (!args.trc.empty()) trc_ = std::make_unique<TrcWriter>(args.trc, fps);
  if (!args.angles.empty()) angles_ = std::make_unique<GaitAnglesCsvWriter>(args.angles);
  plot_path_ = args.angles_plot;
}

void GaitLabOutputs::Write(const TrackRow& row) {
  if (trc_) trc_->Write(row);
  if (!angles_ && plot_path_.empty()) return;
  const GaitAngles angles = ComputeGaitAngles(row);
  if (angles_) angles_->Write(row, angles);
  if (!plot_path_.empty()) plot_rows_.push_back({row.frame, row.time_s, angles});
}

void GaitLabOutputs::Close() {
  if (trc_) {
    trc_->Close();
    LogVerbose("OpenSim markers written to " + trc_->Path());
  }
  if (angles_) angles_->Close();
  if (!plot_path_.empty() && !plot_rows_.empty()) WriteGaitAnglesPlot(plot_path_, plot_rows_);
}

}  // namespace hdtrack::app
