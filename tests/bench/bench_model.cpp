// core/model speed: the per-particle calls the tracker makes (membership,
// sampling, projection, reconstruction), one EM and Baum-Welch fit, and the
// whole training on the 60 Bandai Namco walks (skipped when the data is absent).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/io/mocap.h"

namespace hdtrack {
namespace {

std::filesystem::path BandaiFolder() {
  const char* env = std::getenv("HDTRACK_DATA");
  return std::filesystem::path(env ? env : HDTRACK_SHARED_DATA) / "mocap/bandai-namco";
}

// Normalised clips of the procedural walker: data with the shape of real training poses.
std::vector<TrainingClip> WalkerClips(int clips, int frames) {
  std::vector<TrainingClip> out;
  for (int c = 0; c < clips; ++c) {
    GaitParams gait = RandomGait(100 + c);
    gait.heading_rad = 0;
    out.push_back({"walker-" + std::to_string(c), NormalisePoses(SynthesizeWalk(gait, frames, 30))});
  }
  return out;
}

const HierarchicalModel& WalkerModel() {
  static const HierarchicalModel model = [] {
    ModelOptions options;
    options.clusters = 50;
    return HierarchicalModel::Train(WalkerClips(20, 240), options);
  }();
  return model;
}

// Per particle: project a pose into the root, membership p(k | x), HMM prediction.
void BM_RootMembershipPerParticle(benchmark::State& state) {
  const HierarchicalModel& model = WalkerModel();
  const ModelNode& root = model.Root();
  ModelVector coords(root.Dims()), membership(root.Mixture().Components()), next(root.Mixture().Components());
  const Pose pose = model.MeanPose();
  for (auto _ : state) {
    root.ProjectPose(pose, coords);
    root.Mixture().Membership(coords, membership);
    model.RootHmm().PredictNext(membership, next);
    benchmark::DoNotOptimize(next.data());
  }
  state.counters["components"] = root.Mixture().Components();
  state.counters["dims"] = root.Dims();
}
BENCHMARK(BM_RootMembershipPerParticle);

// Per particle: draw from a cluster and reconstruct the whole-body pose.
void BM_SampleAndReconstructPerParticle(benchmark::State& state) {
  const HierarchicalModel& model = WalkerModel();
  std::mt19937_64 rng(1);
  ModelVector sample(model.Root().Dims());
  Pose pose = Pose::Zero();
  int k = 0;
  for (auto _ : state) {
    model.Root().Mixture().Sample(k, rng, sample);
    model.PoseFromRoot(sample, pose);
    k = (k + 1) % model.Root().Mixture().Components();
    benchmark::DoNotOptimize(pose.data());
  }
}
BENCHMARK(BM_SampleAndReconstructPerParticle);

// EM: 50 components on 10 000 samples in 4 dimensions, 20 iterations.
void BM_MixtureFit(benchmark::State& state) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd x(4, 10000);
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const double phase = 2 * M_PI * (i % 97) / 97.0;
    x.col(i) << 100 * std::cos(phase) + normal(rng), 60 * std::sin(phase) + normal(rng),
        20 * std::sin(2 * phase) + normal(rng), 5 * normal(rng);
  }
  MixtureFitOptions options;
  options.max_iterations = 20;
  options.tolerance = 0;
  for (auto _ : state) benchmark::DoNotOptimize(GaussianMixture::Fit(x, options).Components());
}
BENCHMARK(BM_MixtureFit)->Unit(benchmark::kMillisecond);

// The whole of `hdtrack train` after import: 60 walks, paper settings.
void BM_TrainBandaiNamco(benchmark::State& state) {
  if (!std::filesystem::exists(BandaiFolder())) {
    state.SkipWithError(("shared data not found: " + BandaiFolder().string()).c_str());
    return;
  }
  std::vector<TrainingClip> clips;
  for (const std::string& file : FindMocapFiles({BandaiFolder().string()})) {
    MocapOptions options;
    options.target_fps = 30;
    clips.push_back({file, NormalisePoses(LoadBvhClip(file, options).poses)});
  }
  long frames = 0;
  for (const TrainingClip& c : clips) frames += static_cast<long>(c.poses.size());
  for (auto _ : state) benchmark::DoNotOptimize(HierarchicalModel::Train(clips, ModelOptions{}).NodeCount());
  state.counters["walks"] = static_cast<double>(clips.size());
  state.counters["frames"] = static_cast<double>(frames);
}
BENCHMARK(BM_TrainBandaiNamco)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace hdtrack
