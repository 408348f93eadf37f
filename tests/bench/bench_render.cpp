// Silhouette scoring throughput: candidate evaluations per second (render + read
// back + SAD) on batches of walking poses, at three scoring resolutions.
#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/core.hpp>
#include <span>

#include "hdtrack/render/silhouette.h"
#include "walk_poses.h"

namespace hdtrack {
namespace {

constexpr int kBatch = 250;
// One tracker frame: the 250 root particles, then 12 part refinements of 41 samples
// (about 6 part nodes x 2 passes x (40 + 1)): 742 evaluations, in 13 calls.
constexpr int kFrameBatches[] = {250, 41, 41, 41, 41, 41, 41, 41, 41, 41, 41, 41, 41};
constexpr int kOneBatch[] = {kBatch};

void ScoreBatches(benchmark::State& state, int width, int height, bool distorted = false,
                  std::span<const int> batches = kOneBatch, double colour_weight = 0, double tolerance_px = 0) {
  Camera camera = test::SideViewCamera();
  if (distorted) camera.distortion << -0.30, 0.10, 0.002, -0.001, 0;  // strong barrel distortion
  render::BodyShape shape;
  // The frame's foreground: the silhouette of one walking pose at camera resolution.
  const cv::Mat foreground = render::RenderSilhouette(camera, shape, test::WalkingPose(0.2, 0.1, 30, -20));
  render::SilhouetteScorer::Options options;
  if (state.range(0) > 0) options.threads = static_cast<int>(state.range(0));
  if (state.range(1) > 0) options.tiles_x = options.tiles_y = static_cast<int>(state.range(1));
  options.processes = state.range(2) == 0;
  options.colour_weight = colour_weight;
  if (tolerance_px > 0) options.tolerance_px = tolerance_px;
  render::SilhouetteScorer scorer(camera, shape, width, height, options);
  scorer.SetForeground(foreground);
  if (colour_weight > 0) {  // a frame of per-pixel colour noise (the cost of the term does not depend on it)
    cv::Mat frame(camera.height, camera.width, CV_8UC3);
    cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
    scorer.SetColour(frame);
  }
  const std::vector<Pose> candidates = test::CandidateBatch(kBatch, 7);
  std::vector<double> costs(candidates.size());
  const double cpu_start = scorer.WorkerCpuSeconds();
  const auto wall_start = std::chrono::steady_clock::now();
  int evaluations = 0;
  for (auto _ : state) {
    for (const int count : batches) {
      scorer.Score(std::span(candidates.data(), count), std::span(costs.data(), count));
      benchmark::DoNotOptimize(costs.data());
    }
  }
  for (const int count : batches) evaluations += count;
  const double wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const double cpu_seconds = scorer.WorkerCpuSeconds() - cpu_start;
  state.SetItemsProcessed(state.iterations() * evaluations);
  state.counters["workers"] = scorer.Threads();
  state.counters["processes"] = scorer.UsesProcesses();
  // Candidates per CPU-second summed over the workers: what one core does when not
  // shared. And the cores the workers kept busy on average: about 2 when they run
  // side by side, about 1 when they take turns (llvmpipe's lock, or a busy machine).
  state.counters["per_cpu_s"] = static_cast<double>(state.iterations() * evaluations) / cpu_seconds;
  state.counters["cores"] = cpu_seconds / wall_seconds;
}

void BM_SilhouetteScore_80x60(benchmark::State& state) { ScoreBatches(state, 80, 60); }
void BM_SilhouetteScore_160x120(benchmark::State& state) { ScoreBatches(state, 160, 120); }
void BM_SilhouetteScore_320x240(benchmark::State& state) { ScoreBatches(state, 320, 240); }
// Lens distortion: every outline vertex through Camera::Distort, generator images subdivided.
void BM_SilhouetteScore_160x120_Distorted(benchmark::State& state) { ScoreBatches(state, 160, 120, true); }
// A tracker-like frame (kFrameBatches): small batches cost hand-over latency and balance.
// Iterations per second = frames per second of scoring alone.
void BM_SilhouetteScore_160x120_Frame(benchmark::State& state) { ScoreBatches(state, 160, 120, false, kFrameBatches); }
// With the colour-layout term (track's default): parts drawn far to near with their
// labels, the mismatch count and each part's chromaticity scatter.
void BM_SilhouetteScore_160x120_Colour(benchmark::State& state) { ScoreBatches(state, 160, 120, false, kOneBatch, 10); }
void BM_SilhouetteScore_160x120_Frame_Colour(benchmark::State& state) {
  ScoreBatches(state, 160, 120, false, kFrameBatches, 10);
}
// The outline chord tolerance (Args: {tolerance in hundredths of a scoring pixel}, default
// workers and tiles, processes): fewer vertices and triangles per body.
void BM_SilhouetteScore_160x120_Tolerance(benchmark::State& state) {
  ScoreBatches(state, 160, 120, false, kOneBatch, 0, static_cast<double>(state.range(3)) / 100);
}

// Args: {workers (0 = default 2), tiles per side (0 = default 4), 1 = worker threads instead of processes}.
// /0/0/0 is the default configuration, the one the tracker uses.
BENCHMARK(BM_SilhouetteScore_80x60)->Args({0, 0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120)
    ->Args({0, 0, 0})
    ->Args({0, 0, 1})
    ->Args({1, 0, 1})
    ->Args({1, 1, 1})
    ->Args({1, 2, 1})
    ->Args({1, 8, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SilhouetteScore_320x240)->Args({0, 0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120_Distorted)->Args({0, 0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120_Colour)->Args({0, 0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120_Frame_Colour)->Args({0, 0, 0})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120_Frame)
    ->Args({0, 0, 0})
    ->Args({0, 0, 1})
    ->Args({1, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SilhouetteScore_160x120_Tolerance)
    ->Args({0, 0, 0, 10})
    ->Args({0, 0, 0, 25})
    ->Args({0, 0, 0, 50})
    ->Args({0, 0, 0, 100})
    ->Args({1, 0, 1, 10})  // one worker thread: for callgrind (instruction counts)
    ->Args({1, 0, 1, 25})
    ->Args({1, 0, 1, 50})
    ->Args({1, 0, 1, 100})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace hdtrack
