#include "hdtrack/render/silhouette.h"

#include <algorithm>
#include <atomic>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "gl.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/render/outline.h"
#include "polygon_gl.h"
#include "scoring_workers.h"

namespace hdtrack::render {
namespace {

void CheckCameraSize(const Camera& camera) {
  if (camera.width <= 0 || camera.height <= 0) throw Error("silhouette: the camera has no image size");
}

}  // namespace

void DownsampleMask(const cv::Mat& mask, int width, int height, cv::Mat& small) {
  if (mask.cols == width && mask.rows == height) {
    cv::threshold(mask, small, 127, 255, cv::THRESH_BINARY);
    return;
  }
  cv::resize(mask, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  cv::threshold(small, small, 127, 255, cv::THRESH_BINARY);
}

long MaskSad(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != CV_8UC1 || b.type() != CV_8UC1)
    throw Error("MaskSad: expected two CV_8U masks of the same size");
  long total = 0;
  for (int r = 0; r < a.rows; ++r) total += SadBytes(a.ptr<uint8_t>(r), b.ptr<uint8_t>(r), a.cols);
  return total / 255;
}

// ---- SilhouetteRenderer ----

struct SilhouetteRenderer::Impl {
  Impl(const Camera& camera, const BodyShape& shape, int width, int height, double tolerance)
      : shape(shape), projector(camera, width, height, tolerance), renderer(width, height, 1, 1) {}
  gl::Context context;  // first: constructed before and destroyed after the GL objects
  BodyShape shape;
  OutlineProjector projector;
  PolygonRendererGl renderer;
  BodyGeometry body;
  Outlines outlines;
};

SilhouetteRenderer::SilhouetteRenderer(const Camera& camera, const BodyShape& shape, int width, int height,
                                       double tolerance_px) {
  CheckCameraSize(camera);
  impl_ = std::make_unique<Impl>(camera, shape, width > 0 ? width : camera.width, height > 0 ? height : camera.height,
                                 tolerance_px);
}

SilhouetteRenderer::~SilhouetteRenderer() {
  if (impl_) impl_->context.MakeCurrent();  // GL objects are deleted in this context
}

int SilhouetteRenderer::Width() const { return impl_->projector.TargetWidth(); }
int SilhouetteRenderer::Height() const { return impl_->projector.TargetHeight(); }

const OutlineProjector& SilhouetteRenderer::Projector() const { return impl_->projector; }

void SilhouetteRenderer::Render(const Pose& pose, cv::Mat& mask) {
  BuildBody(pose, impl_->shape, impl_->body);
  Render(impl_->body, mask);
}

void SilhouetteRenderer::Render(const BodyGeometry& body, cv::Mat& mask) {
  Impl& m = *impl_;
  m.outlines.Clear();
  m.projector.Project(body, m.outlines);
  Draw(m.outlines, m.projector.Distorted(), mask);
}

void SilhouetteRenderer::RenderOutlines(const Outlines& outlines, cv::Mat& mask) { Draw(outlines, true, mask); }

void SilhouetteRenderer::Draw(const Outlines& outlines, bool star_fans, cv::Mat& mask) {
  Impl& m = *impl_;
  m.context.MakeCurrent();
  const Outlines* bodies[] = {&outlines};
  m.renderer.Draw(bodies, star_fans);
  mask.create(Height(), Width(), CV_8UC1);
  for (int r = 0; r < Height(); ++r) std::copy_n(m.renderer.TileRow(0, r), Width(), mask.ptr<uint8_t>(r));
}

cv::Mat SilhouetteRenderer::Render(const Pose& pose) {
  cv::Mat mask;
  Render(pose, mask);
  return mask;
}

cv::Mat RenderSilhouette(const Camera& camera, const BodyShape& shape, const Pose& pose) {
  SilhouetteRenderer renderer(camera, shape);
  return renderer.Render(pose);
}

// ---- SilhouetteScorer ----

struct SilhouetteScorer::Impl {
  Impl(const Camera& camera, const BodyShape& shape, int width, int height, const Options& options)
      : setup{shape, OutlineProjector(camera, width, height, options.tolerance_px), width, height, options.tiles_x,
              options.tiles_y, options.colour_weight},
        camera_width(camera.width), camera_height(camera.height) {
    const int count = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
    if (options.processes && ProcessWorkers::Available()) {
      try {
        processes = std::make_unique<ProcessWorkers>(count, setup);
      } catch (const Error& e) {
        LogWarning(std::string(e.what()) + "; scoring with worker threads in this process instead (slower: " +
                   "llvmpipe renders one context at a time per process)");
      }
    }
    if (processes) {
      foreground = cv::Mat(height, width, CV_8UC1, processes->Foreground());  // shared with the children
      chroma = cv::Mat(height, width, CV_8UC2, processes->Chroma());
    } else {
      threads = std::make_unique<ThreadWorkers>(count, setup);
      foreground.create(height, width, CV_8UC1);
      chroma.create(height, width, CV_8UC2);
    }
    foreground.setTo(0);
    chroma.setTo(0);
  }

  ScoringSetup setup;  // read-only once built; the workers refer to it
  int camera_width, camera_height;
  cv::Mat foreground;
  cv::Mat chroma;  // CV_8UC2, scoring size
  cv::Mat small_colour;
  cv::Mat sure_full, sure_small;  // SetForeground with uncertain pixels
  ColourBox box;   // the foreground's bounding box
  bool have_colour = false;  // SetColour called since the last SetForeground
  std::unique_ptr<ProcessWorkers> processes;
  std::unique_ptr<ThreadWorkers> threads;
  std::atomic<int> next{0};
  std::vector<cv::Mat> kept;  // observations kept for the shape estimate, by slot
  cv::Mat current;            // the current foreground while a kept one is scored

  void Run(std::span<const Pose> candidates, std::span<double> costs, const ColourBox& box,
           std::span<const WidthScales> candidate_widths) {
    if (processes) {
      processes->Score(candidates, costs, box, setup.shape.widths, candidate_widths);
      return;
    }
    next.store(0);
    const int count = static_cast<int>(candidates.size());
    threads->Run(ScoringBatch{candidates.data()->data(), count, costs.data(), foreground.data, chroma.data, box, &next,
                              BlockSize(count, threads->Count(), setup.tiles_x * setup.tiles_y), setup.shape.widths,
                              candidate_widths.empty() ? nullptr : candidate_widths.data()});
  }
};

SilhouetteScorer::SilhouetteScorer(const Camera& camera, const BodyShape& shape, int width, int height, int threads)
    : SilhouetteScorer(camera, shape, width, height, Options{.threads = threads}) {}

SilhouetteScorer::SilhouetteScorer(const Camera& camera, const BodyShape& shape, int width, int height,
                                   const Options& options) {
  CheckCameraSize(camera);
  if (width <= 0 || height <= 0) throw Error("SilhouetteScorer: scoring size must be positive");
  if (options.tiles_x <= 0 || options.tiles_y <= 0) throw Error("SilhouetteScorer: tiles must be positive");
  impl_ = std::make_unique<Impl>(camera, shape, width, height, options);
}

SilhouetteScorer::~SilhouetteScorer() = default;

void SilhouetteScorer::SetForeground(const cv::Mat& mask, const cv::Mat& uncertain) {
  Impl& m = *impl_;
  const uint8_t* buffer = m.foreground.data;
  const auto expect = [&](const cv::Mat& image, const char* what) {
    if (image.type() != CV_8UC1 || image.cols != m.camera_width || image.rows != m.camera_height)
      throw Error(std::string("SilhouetteScorer::SetForeground: expected ") + what +
                  " of the camera's size " + std::to_string(m.camera_width) + "x" + std::to_string(m.camera_height) +
                  ", got " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + " with " +
                  std::to_string(image.channels()) + " channel(s)");
  };
  expect(mask, "a CV_8U mask");
  DownsampleMask(mask, m.setup.width, m.setup.height, m.foreground);
  if (!uncertain.empty()) {
    expect(uncertain, "an uncertain-pixel CV_8U mask");
    if (cv::countNonZero(uncertain) > 0) {
      // Scoring pixels at least half of whose footprint is sure foreground stay 255; the rest
      // of the foreground becomes uncertain (128), which costs nothing either way.
      cv::bitwise_and(mask, ~uncertain, m.sure_full);
      DownsampleMask(m.sure_full, m.setup.width, m.setup.height, m.sure_small);
      for (int r = 0; r < m.foreground.rows; ++r) {
        uint8_t* fg = m.foreground.ptr<uint8_t>(r);
        const uint8_t* sure = m.sure_small.ptr<uint8_t>(r);
        for (int x = 0; x < m.foreground.cols; ++x)
          if (fg[x] != 0 && sure[x] == 0) fg[x] = kUncertainForeground;
      }
    }
  }
  if (m.foreground.data != buffer) throw Error("SilhouetteScorer: the foreground buffer moved");  // (cannot happen)
  const cv::Rect r = cv::boundingRect(m.foreground);
  m.box = ColourBox{r.x, r.y, r.x + r.width, r.y + r.height};
  m.have_colour = false;  // this frame's colours come with SetColour
}

void SilhouetteScorer::SetColour(const cv::Mat& frame) {
  Impl& m = *impl_;
  if (frame.type() != CV_8UC3 || frame.cols != m.camera_width || frame.rows != m.camera_height)
    throw Error("SilhouetteScorer::SetColour: expected a CV_8UC3 frame of the camera's size " +
                std::to_string(m.camera_width) + "x" + std::to_string(m.camera_height) + ", got " +
                std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + " with " +
                std::to_string(frame.channels()) + " channel(s)");
  if (m.setup.colour_weight <= 0) return;
  cv::resize(frame, m.small_colour, cv::Size(m.setup.width, m.setup.height), 0, 0, cv::INTER_AREA);
  for (int r = 0; r < m.small_colour.rows; ++r) {
    const cv::Vec3b* bgr = m.small_colour.ptr<cv::Vec3b>(r);
    cv::Vec2b* out = m.chroma.ptr<cv::Vec2b>(r);
    for (int x = 0; x < m.small_colour.cols; ++x) {
      const int b = bgr[x][0], g = bgr[x][1], red = bgr[x][2];
      const int sum = b + g + red + 24;  // + 24: dark pixels' chromaticity is noise
      out[x] = cv::Vec2b(static_cast<uint8_t>(255 * red / sum), static_cast<uint8_t>(255 * g / sum));
    }
  }
  m.have_colour = true;
}

double SilhouetteScorer::ColourWeight() const { return impl_->setup.colour_weight; }

void SilhouetteScorer::Score(std::span<const Pose> candidates, std::span<double> costs) {
  if (costs.size() != candidates.size())
    throw Error("SilhouetteScorer::Score: " + std::to_string(candidates.size()) + " candidates but " +
                std::to_string(costs.size()) + " costs");
  if (candidates.empty()) return;
  Impl& m = *impl_;
  m.Run(candidates, costs, m.have_colour ? m.box : ColourBox{}, {});
}

void SilhouetteScorer::SetWidthScales(const WidthScales& widths) { impl_->setup.shape.widths = widths; }

void SilhouetteScorer::KeepObservation(int slot) {
  Impl& m = *impl_;
  if (slot < 0) throw Error("SilhouetteScorer::KeepObservation: slot " + std::to_string(slot) + " is negative");
  if (static_cast<size_t>(slot) >= m.kept.size()) m.kept.resize(slot + 1);
  m.foreground.copyTo(m.kept[slot]);
}

void SilhouetteScorer::ScoreKept(int slot, std::span<const Pose> candidates, std::span<const WidthScales> widths,
                                 std::span<double> costs) {
  Impl& m = *impl_;
  if (slot < 0 || static_cast<size_t>(slot) >= m.kept.size() || m.kept[slot].empty())
    throw Error("SilhouetteScorer::ScoreKept: no observation kept in slot " + std::to_string(slot));
  if (costs.size() != candidates.size() || widths.size() != candidates.size())
    throw Error("SilhouetteScorer::ScoreKept: " + std::to_string(candidates.size()) + " candidates, " +
                std::to_string(widths.size()) + " widths and " + std::to_string(costs.size()) + " costs");
  if (candidates.empty()) return;
  const uint8_t* buffer = m.foreground.data;
  m.foreground.copyTo(m.current);
  m.kept[slot].copyTo(m.foreground);  // (into the buffer the workers read: same size and type)
  if (m.foreground.data != buffer) throw Error("SilhouetteScorer: the foreground buffer moved");  // (cannot happen)
  try {
    m.Run(candidates, costs, ColourBox{}, widths);
  } catch (...) {
    m.current.copyTo(m.foreground);
    throw;
  }
  m.current.copyTo(m.foreground);
}

const cv::Mat& SilhouetteScorer::ScoringForeground() const { return impl_->foreground; }
int SilhouetteScorer::Width() const { return impl_->setup.width; }
int SilhouetteScorer::Height() const { return impl_->setup.height; }
int SilhouetteScorer::Threads() const { return impl_->processes ? impl_->processes->Count() : impl_->threads->Count(); }
bool SilhouetteScorer::UsesProcesses() const { return impl_->processes != nullptr; }
double SilhouetteScorer::WorkerCpuSeconds() const {
  return impl_->processes ? impl_->processes->CpuSeconds() : impl_->threads->CpuSeconds();
}

}  // namespace hdtrack::render
