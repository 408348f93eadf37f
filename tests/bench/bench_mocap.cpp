// Mocap import speed: parsing and converting one Bandai Namco walk (about 0.3 MB,
// 273 frames x 150 channels), and the whole shared mocap folder.
#include "hdtrack/core/io/mocap.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

std::filesystem::path MocapFolder() {
  const char* env = std::getenv("HDTRACK_DATA");
  return std::filesystem::path(env ? env : HDTRACK_SHARED_DATA) / "mocap";
}

void BM_LoadBvh(benchmark::State& state) {
  const std::filesystem::path file = MocapFolder() / "bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh";
  if (!std::filesystem::exists(file)) {
    state.SkipWithError(("shared data not found: " + file.string()).c_str());
    return;
  }
  std::size_t frames = 0;
  for (auto _ : state) {
    const hdtrack::MocapClip clip = hdtrack::LoadBvhClip(file.string());
    frames += clip.poses.size();
    benchmark::DoNotOptimize(clip.poses.data());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LoadBvh)->Unit(benchmark::kMillisecond);

void BM_ParseBvhOnly(benchmark::State& state) {
  const std::filesystem::path file = MocapFolder() / "bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh";
  if (!std::filesystem::exists(file)) {
    state.SkipWithError(("shared data not found: " + file.string()).c_str());
    return;
  }
  for (auto _ : state) {
    const hdtrack::Bvh bvh = hdtrack::ParseBvh(file.string());
    benchmark::DoNotOptimize(bvh.motion.data());
  }
}
BENCHMARK(BM_ParseBvhOnly)->Unit(benchmark::kMillisecond);

// Every BVH under the shared mocap folder (61 files, 18 MB).
void BM_LoadAllMocap(benchmark::State& state) {
  if (!std::filesystem::exists(MocapFolder())) {
    state.SkipWithError(("shared data not found: " + MocapFolder().string()).c_str());
    return;
  }
  const std::vector<std::string> files = hdtrack::FindMocapFiles({MocapFolder().string()});
  for (auto _ : state) {
    std::size_t frames = 0;
    for (const std::string& file : files) frames += hdtrack::LoadBvhClip(file).poses.size();
    benchmark::DoNotOptimize(frames);
  }
  state.counters["files"] = static_cast<double>(files.size());
}
BENCHMARK(BM_LoadAllMocap)->Unit(benchmark::kMillisecond);

}  // namespace
