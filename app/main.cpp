// hdtrack: one binary, one subcommand per file (cmd_*.cpp), wired here.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <vector>

#include "command.h"
#include "flag_names.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/util/version.h"

int main(int argc, char** argv) {
  using namespace hdtrack;
  CLI::App app{"hdtrack: markerless monocular 3D tracking of walking people\n"
               "(hierarchical model of dynamics, Karaulova, Hall & Marshall 2002)"};
  app.set_version_flag("--version", "hdtrack " HDTRACK_VERSION);
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print only errors and requested results");
  app.add_flag("-v,--verbose", verbose, "Print more detail, and progress lines when not on a terminal");
  app.require_subcommand(1);
  app.fallthrough();

  std::vector<app::Command> commands = {
      // One line per subcommand, e.g. app::RegisterTrain(app),
      app::RegisterTrain(app),
      app::RegisterModelEval(app),
      app::RegisterEval(app),
      app::RegisterTrack(app),
      app::RegisterSegment(app),
      app::RegisterSynth(app),
      app::RegisterCalibrate(app),
      app::RegisterDemo(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  SetLogLevel(quiet ? LogLevel::Quiet : verbose ? LogLevel::Verbose : LogLevel::Normal);

  for (const app::Command& command : commands) {
    if (!command.cli->parsed()) continue;
    try {
      return command.run();
    } catch (const Error& e) {
      std::fprintf(stderr, "hdtrack %s: error: %s\n", command.cli->get_name().c_str(), app::WithFlagNames(e.what()).c_str());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hdtrack %s: internal error: %s\n", command.cli->get_name().c_str(), e.what());
      return 2;
    }
  }
  return 0;
}
