// hdtrack train: the hierarchical model from motion capture (SPEC sections 1 and 3).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "command.h"
#include "hdtrack/core/model/augment.h"
#include "hdtrack/core/body/body_build.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/util/log.h"
#include "mocap_input.h"

namespace hdtrack::app {
namespace {

struct TrainArgs {
  MocapInputArgs mocap;
  ModelOptions model;
  AugmentOptions augment;
  std::string view = "side";
  std::string out;
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void PrintTrainReport(const ModelTrainReport& report, std::size_t clips) {
  std::printf("%-11s %6s %5s %8s %11s %9s %14s\n", "node", "input", "dims", "energy", "components", "EM iters",
              "log-lik/frame");
  for (const NodeTrainReport& n : report.nodes) {
    const int dropped = n.mixture.requested_components - n.components;
    std::string components = std::to_string(n.components);
    if (dropped > 0) components += " (" + std::to_string(dropped) + " fewer)";
    std::printf("%-11s %6d %5d %7.2f%% %11s %9d %14.3f%s\n", n.name.c_str(), n.input_dims, n.dims,
                100 * n.energy_kept, components.c_str(), n.mixture.iterations, n.log_likelihood_per_sample,
                n.mixture.converged ? "" : "  (EM stopped at its iteration limit)");
  }
  const HmmTrainReport& h = report.hmm;
  std::printf("root HMM: %d states, %zu sequences, %ld frames; Baum-Welch log-likelihood per iteration:\n",
              report.nodes.empty() ? 0 : report.nodes.front().components, clips, h.frames);
  for (std::size_t i = 0; i < h.log_likelihood.size(); ++i)
    std::printf("  %3zu %s %16.3f  (%.4f per frame)\n", i, i == 0 ? "(uniform A)" : "           ",
                h.log_likelihood[i], h.log_likelihood[i] / static_cast<double>(std::max(h.frames, 1L)));
  std::printf("  %s after %d re-estimations\n", h.converged ? "converged" : "stopped at the iteration limit",
              h.iterations);
}

// Where each node's variance lies among the captured clips (body_build.h DecomposeVariance).
void PrintVariance(const std::vector<NodeVariance>& nodes, int bodies, std::size_t clips) {
  std::printf("variance of the %zu captured clips (%d bodies), share of each node's total:\n", clips, bodies);
  std::printf("%-11s %14s %16s %14s %13s\n", "node", "between people", "between walks", "within a walk", "total mm^2");
  for (const NodeVariance& n : nodes) {
    const double total = std::max(n.total, 1e-12);
    std::printf("%-11s %13.1f%% %15.1f%% %13.1f%% %13.0f\n", n.name.c_str(), 100 * n.between_bodies / total,
                100 * n.between_walks / total, 100 * n.within_walk / total, n.total);
  }
}

int RunTrain(TrainArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  if (args.model.dims == 2) args.model.view = ParseModelView(args.view);
  if (args.model.dims == 2 && args.model.view == ModelView::ThreeD)
    throw Error("--view: a 2D model needs side or front");

  LoadedMocap mocap = LoadMocapClips(args.mocap);
  long frames = 0;
  for (const TrainingClip& c : mocap.clips) frames += static_cast<long>(c.poses.size());
  LogInfo("loaded " + std::to_string(mocap.clips.size()) + " files, " + std::to_string(frames) + " frames (" +
          std::to_string(SecondsSince(start)).substr(0, 4) + " s); training " +
          (args.model.dims == 3 ? std::string("3D") : "2D " + args.view + " view") + " model");

  PrintVariance(DecomposeVariance(mocap.clips, args.model.dims == 3 ? ModelView::ThreeD : args.model.view),
                mocap.bodies, mocap.clips.size());
  if (args.augment.copies > 0 || args.augment.mirror || args.augment.other_bodies > 0) {
    const std::size_t captured = mocap.clips.size();
    mocap.clips = AugmentClips(mocap.clips, mocap.statures_mm, args.augment);
    std::string augment = args.augment.mirror ? "mirrored" : "";
    if (args.augment.copies > 0)
      augment += (augment.empty() ? "" : ", ") + std::to_string(args.augment.copies) + " varied copies per clip" +
                 (args.augment.root_too ? " (root too)" : " (part nodes only)");
    if (args.augment.other_bodies > 0)
      augment += (augment.empty() ? "" : ", ") + std::string("each clip on ") +
                 std::to_string(args.augment.other_bodies) + " other bodies";
    mocap.settings["augment"] = augment;
    LogInfo("augmented: " + std::to_string(mocap.clips.size() - captured) + " mirrored, varied or retargeted copies of " +
            std::to_string(captured) + " clips");
  }
  const auto train_start = std::chrono::steady_clock::now();
  ModelTrainReport report;
  HierarchicalModel model = HierarchicalModel::Train(mocap.clips, args.model, &report);
  const double train_seconds = SecondsSince(train_start);
  model.SetImportSettings(mocap.settings);

  PrintTrainReport(report, static_cast<std::size_t>(std::count_if(mocap.clips.begin(), mocap.clips.end(),
                                                             [](const TrainingClip& c) { return c.trains_root; })));
  SaveModel(model, args.out);
  std::printf("model written to %s (training %.1f s, total %.1f s)\n", args.out.c_str(), train_seconds,
              SecondsSince(start));
  return 0;
}

}  // namespace

Command RegisterTrain(CLI::App& app) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* cli = app.add_subcommand(
      "train", "Train the hierarchical model (per-node PCA eigenspaces and Gaussian mixtures, root HMM) from motion "
               "capture");
  AddMocapOptions(cli, args->mocap);
  cli->add_option("--root-energy", args->model.root_energy, "Share of eigen-energy kept at the root node")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1.0));
  cli->add_option("--part-energy", args->model.part_energy, "Share of eigen-energy kept in the part nodes")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1.0));
  cli->add_option("--clusters", args->model.clusters, "Gaussian mixture components per node")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cli->add_option("--em-iters", args->model.em_iterations, "Maximum EM iterations per node")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cli->add_option("--hmm-iters", args->model.hmm_iterations, "Maximum Baum-Welch iterations")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cli->add_option("--dims", args->model.dims, "3: train on 3D poses; 2: on their parallel projection (--view)")
      ->capture_default_str()
      ->check(CLI::IsMember({2, 3}));
  cli->add_option("--view", args->view,
                  "Projection of a 2D model: side (u = forward, v = up) or front (u = the person's left, v = up)")
      ->capture_default_str()
      ->check(CLI::IsMember({"side", "front"}));
  cli->add_option("--augment", args->augment.copies,
                  "Varied copies of each clip to train on besides it: shoulders and hips wider, the trunk "
                  "leaning, the upper back stooping (core/include/hdtrack/core/model/augment.h)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli->add_flag("--mirror", args->augment.mirror,
                "Train on each clip's mirror image too (left and right exchanged), root node included");
  cli->add_option("--other-bodies", args->augment.other_bodies,
                  "Each captured walk also retargeted onto this many other people's builds found among the "
                  "clips (bone lengths; core/include/hdtrack/core/body/body_build.h), root node included")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli->add_flag("--augment-root", args->augment.root_too,
                "The varied copies train the root node and its HMM too (by default only the part nodes)");
  cli->add_option("--seed", args->model.seed, "Seed of the k-means++ initialisation")->capture_default_str();
  cli->add_option("--out", args->out, "Model file to write (.hdm)")->required();
  return {cli, [args] { return RunTrain(*args); }};
}

}  // namespace hdtrack::app
