// hdtrack demo: the whole chain on built-in data, no arguments needed.
//
// Built-in data are procedural walkers (core/model/gait.h), exported as BVH so that
// every step runs through the same public commands a user runs:
//   1. write training walks (several people and styles) and one held-out walker
//   2. hdtrack train   on the training walks (or on --mocap files when given)
//   3. hdtrack synth   a video of the held-out walker, its truth and camera
//   4. hdtrack track   the video with the model
//   5. hdtrack eval    the track against the truth
// Each step is this same binary run as a child process with the arguments it
// prints, so a user can re-run or vary any step by hand.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "command.h"
#include "hdtrack/core/io/bvh_export.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/util/log.h"

namespace hdtrack::app {
namespace {
namespace fs = std::filesystem;

struct DemoOptions {
  std::string out_dir = "hdtrack-demo";
  std::vector<std::string> mocap;  // train on these instead of the built-in walkers
  int training_walkers = 8;
  int frames = 90;
  int particles = 250;
  std::string view = "side";
  std::uint64_t seed = 1;
};

std::string Quote(const std::string& arg) {
  if (arg.find_first_of(" \t'\"$*?") == std::string::npos) return arg;
  std::string q = "'";
  for (char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs `hdtrack <args>` (this executable) and throws when it fails.
void RunStep(const std::string& title, const std::vector<std::string>& args) {
  std::string shown = "hdtrack";
  for (const std::string& a : args) shown += " " + Quote(a);
  LogInfo("\n== " + title + "\n$ " + shown);
  std::vector<std::string> full = {"hdtrack"};
  if (GetLogLevel() == LogLevel::Quiet) full.push_back("--quiet");
  if (GetLogLevel() == LogLevel::Verbose) full.push_back("--verbose");
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw Error("demo: cannot start step '" + title + "'");
  if (pid == 0) {
    execv("/proc/self/exe", argv.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error("demo: step '" + title + "' failed (exit status " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "); command: " + shown);
}

// Built-in walkers: varied statures, cadences, strides and arm swings, 10 s each.
void WriteBuiltInWalks(const DemoOptions& o, const fs::path& train_dir, const fs::path& test_bvh) {
  constexpr double kFps = 30;
  fs::create_directories(train_dir);
  for (int i = 0; i < o.training_walkers; ++i) {
    const GaitParams gait = RandomGait(o.seed * 1000 + i);
    WriteBvh((train_dir / ("walker_" + std::to_string(i) + ".bvh")).string(), SynthesizeWalk(gait, 300, kFps), kFps);
  }
  // The held-out walker: a person the model never saw, walking across the view.
  GaitParams test = RandomGait(o.seed * 1000 + 999);
  test.start_x_mm = -1800;
  WriteBvh(test_bvh.string(), SynthesizeWalk(test, o.frames, kFps), kFps);
}

int RunDemo(const DemoOptions& o) {
  const fs::path dir = o.out_dir;
  fs::create_directories(dir);
  const fs::path train_dir = dir / "training-walks", test_bvh = dir / "held-out-walk.bvh";
  const std::string model = (dir / "model.hdm").string(), video = (dir / "video.mp4").string(),
                    truth = (dir / "truth.csv").string(), camera = (dir / "camera.yml").string(),
                    background = (dir / "background.png").string(), track = (dir / "track.csv").string(),
                    overlay = (dir / "overlay.mp4").string();

  LogInfo("hdtrack demo: writing built-in walkers to " + dir.string());
  WriteBuiltInWalks(o, train_dir, test_bvh);

  std::vector<std::string> train = {"train", "--out", model, "--seed", std::to_string(o.seed), "--mocap"};
  if (o.mocap.empty()) train.push_back(train_dir.string());
  train.insert(train.end(), o.mocap.begin(), o.mocap.end());
  RunStep("train the hierarchical model", train);

  RunStep("render a video of the held-out walker",
          {"synth", "--mocap", test_bvh.string(), "--view", o.view, "--size", "640x480", "--noise", "2", "--seed",
           std::to_string(o.seed), "--out", video, "--truth", truth, "--camera-out", camera, "--background-out",
           background});

  RunStep("track the video",
          {"track", "--video", video, "--camera", camera, "--model", model, "--background", background,
           "--particles", std::to_string(o.particles), "--seed", std::to_string(o.seed), "--out", track,
           "--overlay", overlay, "--bvh", (dir / "track.bvh").string()});

  RunStep("compare the track with the truth",
          {"eval", "--truth", truth, "--estimate", track, "--camera", camera, "--plot", (dir / "error.png").string()});

  LogInfo("\nhdtrack demo: done. In " + dir.string() + ": video.mp4 (input), overlay.mp4 (the fit, with a side view), " +
          "track.csv and track.bvh (the motion), truth.csv, error.png.");
  return 0;
}

}  // namespace

Command RegisterDemo(CLI::App& app) {
  auto options = std::make_shared<DemoOptions>();
  CLI::App* cli = app.add_subcommand(
      "demo", "Run the whole chain on built-in data: train on procedural walkers, render a held-out walker, track, eval");
  cli->add_option("--out", options->out_dir, "Folder for every file the demo writes")->capture_default_str();
  cli->add_option("--mocap", options->mocap, "Train on these BVH files or folders instead of the built-in walkers");
  cli->add_option("--walkers", options->training_walkers, "Built-in training walkers")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  cli->add_option("--frames", options->frames, "Frames of the held-out walk (30 fps)")
      ->check(CLI::Range(10, 3000))
      ->capture_default_str();
  cli->add_option("--particles", options->particles, "Tracker particles")->check(CLI::Range(10, 5000))->capture_default_str();
  cli->add_option("--view", options->view, "Camera: side, front or oblique:DEG")->capture_default_str();
  cli->add_option("--seed", options->seed, "Seed for the walkers, training and tracking")->capture_default_str();
  return {cli, [options] { return RunDemo(*options); }};
}

}  // namespace hdtrack::app
