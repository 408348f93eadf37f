#include "gait_lab_outputs.h"

namespace hdtrack::app {

void AddGaitLabOptions(CLI::App* cli, GaitLabArgs& args) {
  cli->add_option("--trc", args.trc, "OpenSim marker file of the track (Pose2Sim's TRC layout: metres, Y up)");
  cli->add_option("--angles", args.angles,
                  "Hip, knee and ankle flexion (both sides) and trunk lean per frame, degrees (CSV; its header "
                  "defines each angle)");
  cli->add_option("--angles-plot", args.angles_plot, "PNG plot of those angles over time");
}

void AddGaitLabOutputs(const GaitLabArgs& args, pipeline::TrackSession& session) {
  if (!args.trc.empty()) session.AddOutput(std::make_unique<pipeline::TrcOutput>(args.trc));
  if (!args.angles.empty() || !args.angles_plot.empty())
    session.AddOutput(std::make_unique<pipeline::GaitAnglesOutput>(args.angles, args.angles_plot));
}

}  // namespace hdtrack::app
