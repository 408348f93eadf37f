#pragma once
// Each subcommand lives in its own file (cmd_<name>.cpp) and exposes one
// Register<Name> function: it adds the subcommand and its options to the CLI
// and returns the function that runs it once the command line is parsed.
#include <CLI/CLI.hpp>
#include <functional>

namespace hdtrack::app {

struct Command {
  CLI::App* cli = nullptr;
  std::function<int()> run;  // returns the process exit code; throws hdtrack::Error on bad input
};

// Registered in main.cpp; add one line there per new subcommand.
// (none yet: each issue adds its own)
Command RegisterEval(CLI::App& app);
Command RegisterTrack(CLI::App& app);
Command RegisterTrain(CLI::App& app);
Command RegisterModelEval(CLI::App& app);
Command RegisterSegment(CLI::App& app);
Command RegisterSynth(CLI::App& app);
Command RegisterCalibrate(CLI::App& app);
Command RegisterDemo(CLI::App& app);

}  // namespace hdtrack::app
