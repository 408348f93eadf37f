// hdtrack model-eval: how well a trained model represents poses it never saw
// (paper section 2.1): each held-out normalised pose through the root eigenspace
// and back, against each part through its own node's eigenspace and back,
// composed into one pose (the refinement the hierarchy adds).
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/util/log.h"
#include "mocap_input.h"

namespace hdtrack::app {
namespace {

struct ModelEvalArgs {
  std::string model;
  MocapInputArgs mocap;
  bool json = false;
};

// Sums of per-joint Euclidean errors, overall and per part.
struct ErrorSums {
  double all = 0;
  std::array<double, kNumParts> part{};
  void Add(const Pose& estimate, const Pose& truth) {
    const Eigen::Matrix<double, 1, kNumJoints> error = (estimate - truth).colwise().norm();
    all += error.sum();
    for (int p = 1; p < kNumParts; ++p)
      for (int j : PartJoints(static_cast<Part>(p))) part[p] += error[j];
  }
};

int RunModelEval(const ModelEvalArgs& args) {
  const HierarchicalModel model = LoadModel(args.model);
  const LoadedMocap mocap = LoadMocapClips(args.mocap);

  ErrorSums root_only, by_parts;
  long frames = 0;
  double hmm_log_likelihood = 0;
  std::array<double, kNumParts> node_log_likelihood{};
  std::vector<ModelVector> coords;
  for (int i = 0; i < model.NodeCount(); ++i) coords.emplace_back(model.Node(i).Dims());
  for (const TrainingClip& clip : mocap.clips) {
    Eigen::MatrixXd root_sequence(model.Root().Dims(), static_cast<Eigen::Index>(clip.poses.size()));
    for (std::size_t f = 0; f < clip.poses.size(); ++f) {
      const Pose pose = model.ToModelCoordinates(clip.poses[f]);
      root_only.Add(model.ReconstructRootOnly(pose), pose);
      by_parts.Add(model.ReconstructByParts(pose), pose);
      for (int i = 0; i < model.NodeCount(); ++i) {
        model.Node(i).ProjectPose(pose, coords[i]);
        node_log_likelihood[i] += model.Node(i).Mixture().LogDensity(coords[i]);
      }
      root_sequence.col(static_cast<Eigen::Index>(f)) = coords[0];
      ++frames;
    }
    hmm_log_likelihood += model.RootHmm().LogLikelihood(LogObservations(model.Root().Mixture(), root_sequence));
  }
  if (frames == 0) throw Error("no held-out frames to evaluate");

  auto joints_of = [](int p) { return static_cast<double>(PartJoints(static_cast<Part>(p)).size()); };
  const double n = static_cast<double>(frames);
  if (args.json) {
    nlohmann::json out;
    out["model"] = args.model;
    out["files"] = mocap.clips.size();
    out["frames"] = frames;
    out["view"] = std::string(ModelViewName(model.View()));
    out["mean_joint_error_mm"] = {{"root_only", root_only.all / (n * kNumJoints)},
                                  {"hierarchy", by_parts.all / (n * kNumJoints)}};
    for (int p = 1; p < kNumParts; ++p)
      out["parts"][std::string(PartName(static_cast<Part>(p)))] = {
          {"root_only", root_only.part[p] / (n * joints_of(p))}, {"hierarchy", by_parts.part[p] / (n * joints_of(p))}};
    for (int i = 0; i < model.NodeCount(); ++i)
      out["nodes"][std::string(model.Node(i).Name())] = {{"dims", model.Node(i).Dims()},
                                                         {"log_likelihood_per_frame", node_log_likelihood[i] / n}};
    out["hmm_log_likelihood_per_frame"] = hmm_log_likelihood / n;
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("model %s (%s), held out: %zu files, %ld frames\n", args.model.c_str(),
              std::string(ModelViewName(model.View())).c_str(), mocap.clips.size(), frames);
  std::printf("mean per-joint reconstruction error (mm): root eigenspace only vs. each part in its own eigenspace\n");
  std::printf("%-12s %12s %12s\n", "joints", "root only", "hierarchy");
  std::printf("%-12s %12.2f %12.2f\n", "all", root_only.all / (n * kNumJoints), by_parts.all / (n * kNumJoints));
  for (int p = 1; p < kNumParts; ++p)
    std::printf("%-12s %12.2f %12.2f\n", std::string(PartName(static_cast<Part>(p))).c_str(),
                root_only.part[p] / (n * joints_of(p)), by_parts.part[p] / (n * joints_of(p)));
  std::printf("held-out log-likelihood per frame:");
  for (int i = 0; i < model.NodeCount(); ++i)
    std::printf(" %s %.2f (%d dims)%s", std::string(model.Node(i).Name()).c_str(), node_log_likelihood[i] / n,
                model.Node(i).Dims(), i + 1 < model.NodeCount() ? "," : "");
  std::printf("; root HMM %.2f\n", hmm_log_likelihood / n);
  return 0;
}

}  // namespace

Command RegisterModelEval(CLI::App& app) {
  auto args = std::make_shared<ModelEvalArgs>();
  CLI::App* cli = app.add_subcommand(
      "model-eval", "How well a model represents held-out motion capture: per-joint reconstruction error through "
                    "the root eigenspace vs. the part eigenspaces, held-out likelihoods");
  cli->add_option("--model", args->model, "Model file (hdtrack train --out)")->required();
  AddMocapOptions(cli, args->mocap);
  cli->add_flag("--json", args->json, "Print the figures as JSON");
  return {cli, [args] { return RunModelEval(*args); }};
}

}  // namespace hdtrack::app
