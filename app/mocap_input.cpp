#include "mocap_input.h"

#include <set>

#include "hdtrack/core/body/body_build.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/io/mocap.h"
#include "progress.h"

namespace hdtrack::app {
namespace {

std::string Join(const std::set<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

}  // namespace

void AddMocapOptions(CLI::App* cli, MocapInputArgs& args) {
  cli->add_option("--mocap", args.paths, "BVH files or folders (searched recursively for .bvh)")
      ->required()
      ->expected(1, -1);
  cli->add_option("--fps", args.fps, "Resample the motion to this frame rate (0 keeps each file's rate)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--mocap-scale", args.mocap_scale,
                  "Millimetres per BVH unit (default: detected from the stature)")
      ->check(CLI::PositiveNumber);
  cli->add_option("--mapping", args.mapping,
                  "Joint-name mapping file (`canonical_name bvh_joint` per line) for skeletons of "
                  "other conventions than CMU, Bandai Namco, Mixamo and LAFAN1");
}

LoadedMocap LoadMocapClips(const MocapInputArgs& args) {
  const std::vector<std::string> files = FindMocapFiles(args.paths);
  MocapOptions options;
  options.mm_per_unit = args.mocap_scale;
  options.mapping_file = args.mapping;
  options.target_fps = args.fps;

  LoadedMocap loaded;
  std::set<std::string> conventions, units;
  Progress progress("loading mocap", static_cast<long>(files.size()), "files");
  for (std::size_t i = 0; i < files.size(); ++i) {
    const MocapClip clip = LoadBvhClip(files[i], options);
    if (clip.poses.empty()) throw Error(files[i] + ": no motion frames");
    LogVerbose(files[i] + ": " + std::to_string(clip.poses.size()) + " frames at " + Number(clip.fps) +
               " fps, " + clip.convention + ", unit " + clip.unit + ", stature " + Number(clip.stature_mm) + " mm");
    conventions.insert(clip.convention);
    units.insert(clip.unit + " (" + Number(clip.mm_per_unit) + " mm)");
    PoseSequence poses = NormalisePoses(clip.poses);
    for (Pose& pose : poses) pose *= kTrainingStatureMm / clip.stature_mm;  // proportions kept, size removed
    loaded.clips.push_back({files[i], std::move(poses)});
    loaded.statures_mm.push_back(kTrainingStatureMm);
    progress.Update(static_cast<long>(i + 1));
  }
  progress.Finish();
  loaded.bodies = AssignBodies(loaded.clips);
  loaded.settings["fps"] = args.fps > 0 ? Number(args.fps) : "file rate";
  loaded.settings["mocap_scale"] = args.mocap_scale > 0 ? Number(args.mocap_scale) : "detected";
  if (!args.mapping.empty()) loaded.settings["mapping"] = args.mapping;
  loaded.settings["conventions"] = Join(conventions);
  loaded.settings["units"] = Join(units);
  loaded.settings["stature_mm"] = Number(kTrainingStatureMm) + " (every clip scaled to it)";
  loaded.settings["bodies"] = std::to_string(loaded.bodies);
  return loaded;
}

}  // namespace hdtrack::app
