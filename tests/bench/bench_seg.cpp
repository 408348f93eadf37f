// Background subtraction speed: the Horprasert classifier against OpenCV's MOG2 (default
// parameters) on the same frames of the real video vtest.avi (Debian opencv-doc), decoded
// once before timing, at 640x480 (resized) and 768x576 (native); and on a generated scene
// full of shadow candidates (dark clothes on a dark floor, a cast shadow: seg_scene.h),
// where the texture test has the most to do.
//   ./build/release/tests/hdtrack_bench --benchmark_filter='Horprasert|MOG2|Segmenter'
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>
#include <utility>
#include <vector>

#include "hdtrack/segmentation/background_model.h"
#include "hdtrack/segmentation/segmenter.h"
#include "seg_scene.h"

namespace {

namespace seg = hdtrack::seg;

constexpr const char* kVideo = "/usr/share/doc/opencv-doc/examples/data/vtest.avi";
constexpr int kFrames = 150;          // decoded once, cycled through while timing
constexpr int kTrainingFrames = 30;  // the model's background (people walk through it: speed only)

// The first kFrames frames of vtest.avi at `size`; empty when the video is missing.
const std::vector<cv::Mat>& Frames(cv::Size size) {
  static std::map<std::pair<int, int>, std::vector<cv::Mat>> cache;
  auto& frames = cache[{size.width, size.height}];
  if (!frames.empty()) return frames;
  cv::VideoCapture capture(kVideo);
  cv::Mat frame;
  while (static_cast<int>(frames.size()) < kFrames && capture.read(frame)) {
    cv::Mat resized;
    if (frame.size() == size)
      resized = frame.clone();
    else
      cv::resize(frame, resized, size, 0, 0, cv::INTER_AREA);
    frames.push_back(resized);
  }
  return frames;
}

const seg::BackgroundModel& Model(cv::Size size) {
  static std::map<std::pair<int, int>, seg::BackgroundModel> cache;
  auto& model = cache[{size.width, size.height}];
  if (model.Empty()) {
    const std::vector<cv::Mat>& frames = Frames(size);
    model = seg::TrainBackground(std::vector<cv::Mat>(frames.begin(), frames.begin() + kTrainingFrames));
  }
  return model;
}

bool HaveVideo(benchmark::State& state, cv::Size size) {
  if (Frames(size).size() < static_cast<size_t>(kFrames)) {
    state.SkipWithError("vtest.avi not found or short: install opencv-doc (scripts/setup.sh)");
    return false;
  }
  return true;
}

// OpenCV's thread count for the duration of one benchmark.
class OpenCvThreads {
 public:
  explicit OpenCvThreads(int n) : saved_(cv::getNumThreads()) { cv::setNumThreads(n); }
  ~OpenCvThreads() { cv::setNumThreads(saved_); }

 private:
  int saved_;
};

void ReportFrames(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// A dark figure (black top and trousers) walking over a dark grainy floor with its cast
// shadow, 640x480, noise 2: about 12 % of the pixels are shadow candidates.
constexpr int kDarkFrames = 30;
struct DarkScene {
  std::vector<cv::Mat> frames, training;
};
const DarkScene& DarkFloorScene() {
  static const DarkScene scene = [] {
    DarkScene s;
    std::mt19937 rng(3);
    const cv::Mat floor = hdtrack::test::DarkTexturedFloor({640, 480});
    s.training = hdtrack::test::NoisyFrames(floor, kTrainingFrames, 2.0, rng);
    for (int k = 0; k < kDarkFrames; ++k)
      s.frames.push_back(hdtrack::test::MakeScene(floor, rng, 2.0, true, true, {150 + 10 * k, 460}, 380, 0.5,
                                                  cv::Scalar(30, 28, 28), cv::Scalar(26, 25, 27))
                             .frame);
    return s;
  }();
  return scene;
}

void ClassifyFrames(benchmark::State& state, const std::vector<cv::Mat>& frames, const seg::BackgroundModel& model,
                    bool parallel) {
  cv::Mat mask;
  size_t i = 0;
  for (auto _ : state) {
    model.Classify(frames[i], mask, nullptr, parallel);
    benchmark::DoNotOptimize(mask.data);
    i = (i + 1) % frames.size();
  }
  ReportFrames(state);
  state.SetLabel(seg::ClassifierInstructionSet());
}

void ClassifyLoop(benchmark::State& state, cv::Size size, bool parallel) {
  if (!HaveVideo(state, size)) return;
  ClassifyFrames(state, Frames(size), Model(size), parallel);
}

// The classifier alone (colour test and texture test), this thread only (no OpenCV pool involved).
void BM_Horprasert(benchmark::State& state, int width, int height) {
  ClassifyLoop(state, {width, height}, false);
}

// The colour test alone (the texture test off): what the texture test costs.
void BM_HorprasertColourOnly(benchmark::State& state, int width, int height) {
  const cv::Size size(width, height);
  if (!HaveVideo(state, size)) return;
  seg::BackgroundModel model = Model(size);
  model.SetTextureTest(seg::TextureTest{.enabled = false});
  ClassifyFrames(state, Frames(size), model, false);
}

// The dark-floor scene, texture test on and off.
void BM_HorprasertDarkFloor(benchmark::State& state, bool texture) {
  const DarkScene& scene = DarkFloorScene();
  seg::BackgroundModel model = seg::TrainBackground(scene.training);
  model.SetTextureTest(seg::TextureTest{.enabled = texture});
  ClassifyFrames(state, scene.frames, model, false);
}

// Row bands over OpenCV's thread pool (all cores).
void BM_HorprasertParallel(benchmark::State& state, int width, int height) {
  OpenCvThreads threads(-1);
  ClassifyLoop(state, {width, height}, true);
}

// What the tracker pays per frame: classification, morphology, components, person blob.
void BM_Segmenter(benchmark::State& state, int width, int height) {
  const cv::Size size(width, height);
  if (!HaveVideo(state, size)) return;
  OpenCvThreads threads(1);
  const std::vector<cv::Mat>& frames = Frames(size);
  seg::Segmenter segmenter(Model(size));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(segmenter.Segment(frames[i]).foreground_fraction);
    i = (i + 1) % frames.size();
  }
  ReportFrames(state);
}

void Mog2Loop(benchmark::State& state, cv::Size size) {
  if (!HaveVideo(state, size)) return;
  const std::vector<cv::Mat>& frames = Frames(size);
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2();
  cv::Mat mask;
  for (int k = 0; k < kTrainingFrames; ++k) mog2->apply(frames[k], mask);  // same warm-up as the model
  size_t i = 0;
  for (auto _ : state) {
    mog2->apply(frames[i], mask);
    benchmark::DoNotOptimize(mask.data);
    i = (i + 1) % frames.size();
  }
  ReportFrames(state);
}

// BackgroundSubtractorMOG2::apply, default parameters, on one thread (cv::setNumThreads(1)).
void BM_MOG2(benchmark::State& state, int width, int height) {
  OpenCvThreads threads(1);
  Mog2Loop(state, {width, height});
}

void BM_MOG2DarkFloor(benchmark::State& state) {
  OpenCvThreads threads(1);
  const DarkScene& scene = DarkFloorScene();
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2();
  cv::Mat mask;
  for (const cv::Mat& frame : scene.training) mog2->apply(frame, mask);
  size_t i = 0;
  for (auto _ : state) {
    mog2->apply(scene.frames[i], mask);
    benchmark::DoNotOptimize(mask.data);
    i = (i + 1) % scene.frames.size();
  }
  ReportFrames(state);
}

void BM_MOG2Parallel(benchmark::State& state, int width, int height) {
  OpenCvThreads threads(-1);
  Mog2Loop(state, {width, height});
}

BENCHMARK_CAPTURE(BM_Horprasert, 640x480, 640, 480)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HorprasertColourOnly, 640x480, 640, 480)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MOG2, 640x480, 640, 480)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HorprasertDarkFloor, texture, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HorprasertDarkFloor, colour_only, false)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MOG2DarkFloor)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Horprasert, 768x576, 768, 576)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_MOG2, 768x576, 768, 576)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HorprasertParallel, 640x480, 640, 480)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_MOG2Parallel, 640x480, 640, 480)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_HorprasertParallel, 768x576, 768, 576)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_MOG2Parallel, 768x576, 768, 576)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Segmenter, 640x480, 640, 480)->Unit(benchmark::kMicrosecond);

}  // namespace
