// Silhouette scoring throughput: candidate evaluations per second (render + read
// back + SAD) on batches of walking poses, at three scoring resolutions.
#include <benchmark/benchmark.h>

#include <ctime>
#include <opencv2/core.hpp>

#include "hdtrack/render/silhouette.h"
#include "walk_poses.h"

namespace hdtrack {
namespace {

constexpr int kBatch = 250;

double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

void ScoreBatches(benchmark::State& state, int width, int height, bool distorted = false) {
  Camera camera = test::SideViewCamera();
  if (distorted) camera.distortion << -0.30, 0.10, 0.002, -0.001, 0;  // strong barrel distortion
  render::BodyShape shape;
  // The frame's foreground: the silhouette of one walking pose at camera resolution.
  const cv::Mat foreground = render::RenderSilhouette(camera, shape, test::WalkingPose(0.2, 0.1, 30, -20));
  render::SilhouetteScorer::Options options;
  if (state.range(0) > 0) options.threads = static_cast<int>(state.range(0));
  if (state.range(1) > 0) options.tiles_x = options.tiles_y = static_cast<int>(state.range(1));
  render::SilhouetteScorer scorer(camera, shape, width, height, options);
  scorer.SetForeground(foreground);
  const std::vector<Pose> candidates = test::CandidateBatch(kBatch, 7);
  std::vector<double> costs(candidates.size());
  const double cpu_start = ProcessCpuSeconds();
  for (auto _ : state) {
    scorer.Score(candidates, costs);
    benchmark::DoNotOptimize(costs.data());
  }
  const double cpu_seconds = ProcessCpuSeconds() - cpu_start;
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["threads"] = scorer.Threads();
  // Candidates per CPU-second over all threads: what one core does when not shared
  // (the wall-clock rate above is what counts; this one helps on a busy machine).
  state.counters["per_cpu_s"] = static_cast<double>(state.iterations() * kBatch) / cpu_seconds;
}

void BM_SilhouetteScore_80x60(benchmark::State& state) { ScoreBatches(state, 80, 60); }
void BM_SilhouetteScore_160x120(benchmark::State& state) { ScoreBatches(state, 160, 120); }
void BM_SilhouetteScore_320x240(benchmark::State& state) { ScoreBatches(state, 320, 240); }
// Lens distortion: every outline vertex through Camera::Distort, generator images subdivided.
void BM_SilhouetteScore_160x120_Distorted(benchmark::State& state) { ScoreBatches(state, 160, 120, true); }

// Args: {threads (0 = default 2), tiles per side (0 = default)}.
BENCHMARK(BM_SilhouetteScore_80x60)->Args({0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120)->Args({0, 0})->Args({1, 0})->Args({1, 1})->Args({1, 2})->Args({1, 8})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_320x240)->Args({0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120_Distorted)->Args({0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace hdtrack
