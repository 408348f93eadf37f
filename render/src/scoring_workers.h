#pragma once
// The workers behind SilhouetteScorer. Each worker owns an OSMesa context and a
// tiled polygon renderer and takes blocks of one framebuffer's worth of candidates
// from a shared atomic counter until the batch is done.
//
// Why worker processes: llvmpipe serialises rasterisation per screen (one lock per
// pipe screen, and OSMesa has one screen per process), so two rendering threads in
// one process reach only ~1.2x one thread, while two processes reach ~2x (measured,
// docs/BENCHMARKS.md). ProcessWorkers fork() one child per worker when the scorer is
// built; inputs and costs travel through one shared anonymous mapping, start/done
// through process-shared semaphores. A child touches nothing but its own context and
// that mapping, ignores SIGINT and SIGTERM (the parent decides when to stop: `track`
// finishes its frame first), dies with its parent (PR_SET_PDEATHSIG, and it checks
// getppid) and leaves with _exit. fork() copies only the calling thread: build the
// workers while no other thread renders with OSMesa, on a thread that outlives them
// (the death signal follows the forking thread). ThreadWorkers is the in-process
// fall-back (and the reference the tests compare against).
#include <sys/types.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/render/body_model.h"
#include "hdtrack/render/outline.h"

namespace hdtrack::render {

class PolygonRendererGl;

// Sum |a[i] - b[i]| over n bytes (psadbw, 16 at a time).
long SadBytes(const uint8_t* a, const uint8_t* b, int n);
// Number of the n pixels where a figure (0 outside, else any label) and a foreground (0, 255,
// or another value where uncertain) disagree: figure over 0, or 255 outside the figure. With a
// 0/255 foreground, the pixels where exactly one of the two is zero.
long CountMismatch(const uint8_t* figure, const uint8_t* foreground, int n);

// The colour-layout term of a labelled rendering (beyond the paper): over the pixels
// inside both the figure and the foreground (within `box`), the chromaticity scatter
// of each part's region about its own mean,
//   E = sum_parts sum_{x in part} |c(x) - mean_part c|^2 / 255^2,
// which is least when each rendered part covers one colour of the image (a limb
// drawn over the torso's pixels, or the far leg drawn in front of the near one, mixes
// two). `labels`: 0 = background, else the part (1..5); `chroma`: 2 bytes per pixel.
struct ColourBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0, x1) x [y0, y1) in scoring pixels; empty = no term
};
double ColourScatter(const uint8_t* const* label_rows, const uint8_t* foreground, const uint8_t* chroma, int width,
                     const ColourBox& box);

// What every worker needs, fixed when the scorer is built.
struct ScoringSetup {
  BodyShape shape;
  OutlineProjector projector;
  int width = 0, height = 0;     // scoring resolution
  int tiles_x = 4, tiles_y = 4;  // bodies per framebuffer
  double colour_weight = 0;      // cost = mismatched pixels + colour_weight x ColourScatter (0: silhouette only)
};

// One batch: candidates as 3 x 18 column-major doubles each, costs out.
struct ScoringBatch {
  const double* poses = nullptr;
  int count = 0;
  double* costs = nullptr;
  const uint8_t* foreground = nullptr;  // width x height, 0 / 255, rows contiguous
  const uint8_t* chroma = nullptr;      // width x height x 2 (with colour_weight > 0)
  ColourBox box;                        // the foreground's bounding box
  std::atomic<int>* next = nullptr;     // next candidate index to hand out
  int block = 1;                        // candidates per hand-out (at most one framebuffer's tiles)
  WidthScales widths;                   // the person's widths (replacing setup.shape's)
  const WidthScales* candidate_widths = nullptr;  // or one per candidate (count entries)
};

// Candidates per hand-out so that every worker gets a share of a small batch (the
// tracker scores batches of 9-41 as well as 250): as many blocks as fill the
// framebuffers, rounded up to a multiple of the workers, of equal size.
int BlockSize(int count, int workers, int tiles);

// One worker's renderer and buffers; lives on the thread (or in the process) that uses it.
class ScoringWorker {
 public:
  explicit ScoringWorker(const ScoringSetup& setup);
  ~ScoringWorker();
  void ScoreBlocks(const ScoringSetup& setup, const ScoringBatch& batch);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

class ThreadWorkers {
 public:
  ThreadWorkers(int count, const ScoringSetup& setup);
  ~ThreadWorkers();
  void Run(const ScoringBatch& batch);  // returns when every candidate is scored; rethrows a worker's error
  int Count() const { return static_cast<int>(threads_.size()); }
  double CpuSeconds();  // summed over the worker threads

 private:
  void Loop(int index);
  void Stop();
  const ScoringSetup& setup_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  long generation_ = 0;
  int ready_ = 0, finished_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
  ScoringBatch batch_;
};

class ProcessWorkers {
 public:
  // Forks `count` children; throws hdtrack::Error when the mapping, a semaphore, a
  // fork or a child's OSMesa set-up fails (nothing is left behind then).
  ProcessWorkers(int count, const ScoringSetup& setup);
  ~ProcessWorkers();  // stops and reaps the children (SIGKILL after 2 s)
  ProcessWorkers(const ProcessWorkers&) = delete;
  ProcessWorkers& operator=(const ProcessWorkers&) = delete;
  // The shared foreground buffer (width x height bytes) and chromaticity buffer
  // (width x height x 2 bytes) the children read.
  uint8_t* Foreground();
  uint8_t* Chroma();
  // Throws hdtrack::Error when a child ended (naming how) or made no progress for a
  // minute; the workers cannot be used after that. No allocation unless it throws.
  // widths: every candidate's (the person's); candidate_widths: one per candidate instead, or empty.
  void Score(std::span<const Pose> candidates, std::span<double> costs, const ColourBox& box = {},
             const WidthScales& widths = {}, std::span<const WidthScales> candidate_widths = {});
  int Count() const { return static_cast<int>(children_.size()); }
  std::span<const pid_t> Pids() const { return children_; }  // -1 once reaped early
  double CpuSeconds() const;  // summed over the live children

  // Whether worker processes can be used here: llvmpipe without rasteriser threads
  // (LP_NUM_THREADS unset or 0) so that forked children hold no half-owned threads.
  static bool Available();

 private:
  struct Shared;
  [[noreturn]] void ChildMain(int index);
  void ForkChildren(int count);
  void WaitForWorkers(const char* what);
  void ThrowIfAChildEnded(const char* what);
  void Shutdown();
  const ScoringSetup& setup_;
  Shared* shared_ = nullptr;
  size_t mapping_bytes_ = 0;
  int capacity_ = 0;  // candidates per round trip
  double* poses_ = nullptr;
  double* costs_ = nullptr;
  WidthScales* widths_ = nullptr;  // per candidate (capacity_)
  uint8_t* foreground_ = nullptr;
  uint8_t* chroma_ = nullptr;
  std::vector<pid_t> children_;
  bool broken_ = false;  // a child ended or hung: no more scoring
};

}  // namespace hdtrack::render
