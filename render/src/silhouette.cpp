#include "hdtrack/render/silhouette.h"

#include <emmintrin.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "gl.h"
#include "hdtrack/core/error.h"
#include "hdtrack/render/outline.h"
#include "polygon_gl.h"

namespace hdtrack::render {
namespace {

// Sum |a[i] - b[i]| over n bytes, 16 at a time with psadbw.
long SadBytes(const uint8_t* a, const uint8_t* b, int n) {
  __m128i sum = _mm_setzero_si128();
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + i));
    const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + i));
    sum = _mm_add_epi64(sum, _mm_sad_epu8(va, vb));
  }
  long total = _mm_cvtsi128_si64(sum) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(sum, sum));
  for (; i < n; ++i) total += std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
  return total;
}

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

// Each worker thread owns an OSMesa context, its renderer and its buffers; Score
// hands out blocks of one framebuffer's worth of candidates through an atomic counter.
struct SilhouetteScorer::Impl {
  struct Worker {
    std::thread thread;
    std::vector<BodyGeometry> bodies;
    std::vector<Outlines> outlines;
    std::vector<const Outlines*> outline_ptrs;
  };

  Impl(const Camera& camera, const BodyShape& shape, int width, int height, const Options& options)
      : shape(shape), width(width), height(height), camera_width(camera.width), camera_height(camera.height),
        options(options), projector(camera, width, height, options.tolerance_px) {
    foreground = cv::Mat::zeros(height, width, CV_8UC1);
    const int threads = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
    workers.resize(threads);
    for (int i = 0; i < threads; ++i) workers[i].thread = std::thread([this, i] { Run(i); });
    std::unique_lock lock(mutex);
    done_cv.wait(lock, [&] { return ready == threads; });
    if (error) {
      lock.unlock();
      Stop();
      std::rethrow_exception(error);
    }
  }

  ~Impl() { Stop(); }

  void Stop() {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    start_cv.notify_all();
    for (Worker& w : workers)
      if (w.thread.joinable()) w.thread.join();
  }

  void Run(int index) {
    Worker& w = workers[index];
    std::unique_ptr<gl::Context> context;
    std::unique_ptr<PolygonRendererGl> renderer;
    try {
      context = std::make_unique<gl::Context>();
      renderer = std::make_unique<PolygonRendererGl>(width, height, options.tiles_x, options.tiles_y);
      const int tiles = renderer->Tiles();
      w.bodies.resize(tiles);
      w.outlines.resize(tiles);
      w.outline_ptrs.resize(tiles);
      for (Outlines& o : w.outlines) {
        o.points.reserve(4096);
        o.starts.reserve(64);
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!error) error = std::current_exception();
    }
    long seen_generation = 0;
    {
      std::lock_guard lock(mutex);
      ++ready;
    }
    done_cv.notify_all();
    while (true) {
      {
        std::unique_lock lock(mutex);
        start_cv.wait(lock, [&] { return stopping || generation != seen_generation; });
        if (stopping) break;
        seen_generation = generation;
      }
      try {
        if (renderer) ScoreBlocks(w, *renderer);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
      }
      {
        std::lock_guard lock(mutex);
        ++finished;
      }
      done_cv.notify_all();
    }
    renderer.reset();
    context.reset();
  }

  void ScoreBlocks(Worker& w, PolygonRendererGl& renderer) {
    const int tiles = renderer.Tiles();
    const int total = static_cast<int>(batch.size());
    const bool star = projector.Distorted();
    for (int begin = next.fetch_add(tiles); begin < total; begin = next.fetch_add(tiles)) {
      const int count = std::min(tiles, total - begin);
      for (int k = 0; k < count; ++k) {
        BuildBody(batch[begin + k], shape, w.bodies[k]);
        w.outlines[k].Clear();
        projector.Project(w.bodies[k], w.outlines[k]);
        w.outline_ptrs[k] = &w.outlines[k];
      }
      renderer.Draw(std::span(w.outline_ptrs.data(), count), star);
      for (int k = 0; k < count; ++k) {
        long sad = 0;
        for (int r = 0; r < height; ++r) sad += SadBytes(renderer.TileRow(k, r), foreground.ptr<uint8_t>(r), width);
        costs[begin + k] = static_cast<double>(sad / 255);
      }
    }
  }

  void Score(std::span<const Pose> candidates, std::span<double> out) {
    if (out.size() != candidates.size())
      throw Error("SilhouetteScorer::Score: " + std::to_string(candidates.size()) + " candidates but " +
                  std::to_string(out.size()) + " costs");
    if (candidates.empty()) return;
    batch = candidates;
    costs = out;
    next.store(0);
    {
      std::lock_guard lock(mutex);
      finished = 0;
      ++generation;
    }
    start_cv.notify_all();
    std::unique_lock lock(mutex);
    done_cv.wait(lock, [&] { return finished == static_cast<int>(workers.size()); });
    if (error) {
      std::exception_ptr e = error;
      error = nullptr;
      std::rethrow_exception(e);
    }
  }

  BodyShape shape;
  int width, height, camera_width, camera_height;
  Options options;
  OutlineProjector projector;  // read-only, shared by the workers
  cv::Mat foreground;
  std::vector<Worker> workers;

  std::mutex mutex;
  std::condition_variable start_cv, done_cv;
  long generation = 0;
  int ready = 0, finished = 0;
  bool stopping = false;
  std::exception_ptr error;
  std::span<const Pose> batch;
  std::span<double> costs;
  std::atomic<int> next{0};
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

void SilhouetteScorer::SetForeground(const cv::Mat& mask) {
  Impl& m = *impl_;
  if (mask.type() != CV_8UC1 || mask.cols != m.camera_width || mask.rows != m.camera_height)
    throw Error("SilhouetteScorer::SetForeground: expected a CV_8U mask of the camera's size " +
                std::to_string(m.camera_width) + "x" + std::to_string(m.camera_height) + ", got " +
                std::to_string(mask.cols) + "x" + std::to_string(mask.rows) + " with " +
                std::to_string(mask.channels()) + " channel(s)");
  DownsampleMask(mask, m.width, m.height, m.foreground);
}

void SilhouetteScorer::Score(std::span<const Pose> candidates, std::span<double> costs) {
  impl_->Score(candidates, costs);
}

const cv::Mat& SilhouetteScorer::ScoringForeground() const { return impl_->foreground; }
int SilhouetteScorer::Width() const { return impl_->width; }
int SilhouetteScorer::Height() const { return impl_->height; }
int SilhouetteScorer::Threads() const { return static_cast<int>(impl_->workers.size()); }

}  // namespace hdtrack::render
