#pragma once
// Motion-capture input shared by the commands that read BVH files (train,
// model-eval): the --mocap/--fps/--mocap-scale/--mapping options, and loading
// every file into normalised training clips with progress.
#include <CLI/CLI.hpp>
#include <map>
#include <string>
#include <vector>

#include "hdtrack/core/model/hierarchical_model.h"

namespace hdtrack::app {

struct MocapInputArgs {
  std::vector<std::string> paths;  // files or folders
  double fps = 30;                 // resample to this rate; 0 keeps each file's rate
  double mocap_scale = 0;          // millimetres per BVH unit; 0 detects it from the stature
  std::string mapping;             // joint-name mapping file; empty detects the convention
};

void AddMocapOptions(CLI::App* cli, MocapInputArgs& args);

struct LoadedMocap {
  std::vector<TrainingClip> clips;  // body-centred, heading-normalised poses scaled to kTrainingStatureMm,
                                    // one clip per file, each with its body id (body_build.h)
  std::vector<double> statures_mm;  // one per clip (kTrainingStatureMm: the poses are scaled to it)
  int bodies = 0;                   // distinct builds among the clips
  std::map<std::string, std::string> settings;  // fps, scale, mapping, conventions and units seen
};

// Every BVH under the given paths (FindMocapFiles), loaded, resampled, normalised and
// scaled to kTrainingStatureMm. A missing, unreadable or malformed file is an hdtrack::Error naming it.
LoadedMocap LoadMocapClips(const MocapInputArgs& args);

}  // namespace hdtrack::app
