#include "scoring_workers.h"

#include <emmintrin.h>
#include <semaphore.h>
#include <pthread.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <new>
#include <string>

#include "gl.h"
#include "hdtrack/core/util/error.h"
#include "polygon_gl.h"

namespace hdtrack::render {

static_assert(sizeof(Pose) == 3 * kNumJoints * sizeof(double), "poses are copied as plain doubles");
constexpr int kPoseDoubles = 3 * kNumJoints;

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

long CountMismatch(const uint8_t* figure, const uint8_t* foreground, int n) {
  const __m128i zero = _mm_setzero_si128(), sure = _mm_set1_epi8(static_cast<char>(255));
  __m128i sum = zero;
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    const __m128i f = _mm_loadu_si128(reinterpret_cast<const __m128i*>(foreground + i));
    const __m128i outside = _mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(figure + i)), zero);
    const __m128i background = _mm_cmpeq_epi8(f, zero), foreground_sure = _mm_cmpeq_epi8(f, sure);
    // figure over background, or sure foreground outside the figure: 255 per mismatch
    const __m128i mismatch = _mm_or_si128(_mm_andnot_si128(outside, background), _mm_and_si128(outside, foreground_sure));
    sum = _mm_add_epi64(sum, _mm_sad_epu8(mismatch, zero));
  }
  long total = (_mm_cvtsi128_si64(sum) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(sum, sum))) / 255;
  for (; i < n; ++i) total += figure[i] == 0 ? foreground[i] == 255 : foreground[i] == 0;
  return total;
}

double ColourScatter(const uint8_t* const* label_rows, const uint8_t* foreground, const uint8_t* chroma, int width,
                     const ColourBox& box) {
  constexpr int kLabels = kNumParts;  // 0 (unused) .. 5
  std::int64_t n[kLabels] = {}, sum_a[kLabels] = {}, sum_b[kLabels] = {}, sum_sq[kLabels] = {};
  for (int r = box.y0; r < box.y1; ++r) {
    const uint8_t* labels = label_rows[r];
    const uint8_t* fg = foreground + static_cast<size_t>(r) * width;
    const uint8_t* c = chroma + 2 * static_cast<size_t>(r) * width;
    for (int x = box.x0; x < box.x1; ++x) {
      const int l = labels[x];
      if (l == 0 || l >= kLabels || fg[x] == 0) continue;
      const int a = c[2 * x], b = c[2 * x + 1];
      ++n[l];
      sum_a[l] += a;
      sum_b[l] += b;
      sum_sq[l] += a * a + b * b;
    }
  }
  // sum |c - mean|^2 = sum |c|^2 - |sum c|^2 / n
  double scatter = 0;
  for (int l = 1; l < kLabels; ++l)
    if (n[l] > 0)
      scatter += static_cast<double>(sum_sq[l]) -
                 (static_cast<double>(sum_a[l]) * sum_a[l] + static_cast<double>(sum_b[l]) * sum_b[l]) / n[l];
  return scatter / (255.0 * 255.0);
}

int BlockSize(int count, int workers, int tiles) {
  const int rounds = (count + workers * tiles - 1) / (workers * tiles);  // framebuffers per worker
  const int blocks = std::max(1, rounds * workers);
  return std::clamp((count + blocks - 1) / blocks, 1, tiles);
}

// ---- ScoringWorker ----

struct ScoringWorker::State {
  explicit State(const ScoringSetup& setup)
      : renderer(setup.width, setup.height, setup.tiles_x, setup.tiles_y),
        bodies(renderer.Tiles()), outlines(renderer.Tiles()), outline_ptrs(renderer.Tiles()) {
    for (Outlines& o : outlines) {
      o.points.reserve(4096);
      o.starts.reserve(64);
      o.parts.reserve(64);
      o.depths.reserve(64);
    }
    label_rows.resize(setup.height);
  }
  gl::Context context;  // first: made current before, and outliving, the renderer
  PolygonRendererGl renderer;
  std::vector<BodyGeometry> bodies;
  std::vector<Outlines> outlines;
  std::vector<const Outlines*> outline_ptrs;
  std::vector<const uint8_t*> label_rows;  // one tile's rows
};

ScoringWorker::ScoringWorker(const ScoringSetup& setup) : state_(std::make_unique<State>(setup)) {}

ScoringWorker::~ScoringWorker() {
  if (state_) state_->context.MakeCurrent();
}

void ScoringWorker::ScoreBlocks(const ScoringSetup& setup, const ScoringBatch& batch) {
  State& s = *state_;
  s.context.MakeCurrent();
  const int block = std::clamp(batch.block, 1, s.renderer.Tiles());
  const bool star = setup.projector.Distorted();
  const bool colour = setup.colour_weight > 0 && batch.chroma != nullptr;
  Pose pose;
  BodyShape shape = setup.shape;
  shape.widths = batch.widths;
  for (int begin = batch.next->fetch_add(block); begin < batch.count; begin = batch.next->fetch_add(block)) {
    const int count = std::min(block, batch.count - begin);
    for (int k = 0; k < count; ++k) {
      pose = Eigen::Map<const Pose>(batch.poses + static_cast<size_t>(begin + k) * kPoseDoubles);
      if (batch.candidate_widths) shape.widths = batch.candidate_widths[begin + k];
      BuildBody(pose, shape, s.bodies[k]);
      s.outlines[k].Clear();
      setup.projector.Project(s.bodies[k], s.outlines[k]);
      s.outline_ptrs[k] = &s.outlines[k];
    }
    s.renderer.Draw(std::span(s.outline_ptrs.data(), count), star, colour);
    for (int k = 0; k < count; ++k) {
      // Pixels where figure and foreground differ (the figure's pixels are 255, or its parts when labelled).
      long mismatched = 0;
      for (int r = 0; r < setup.height; ++r) {
        s.label_rows[r] = s.renderer.TileRow(k, r);
        mismatched += CountMismatch(s.label_rows[r], batch.foreground + static_cast<size_t>(r) * setup.width,
                                        setup.width);
      }
      double cost = static_cast<double>(mismatched);
      if (colour)
        cost += setup.colour_weight *
                ColourScatter(s.label_rows.data(), batch.foreground, batch.chroma, setup.width, batch.box);
      batch.costs[begin + k] = cost;
    }
  }
}

namespace {

double CpuClockSeconds(clockid_t clock) {
  timespec t{};
  if (clock_gettime(clock, &t) != 0) return 0;
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

// ---- ThreadWorkers ----

ThreadWorkers::ThreadWorkers(int count, const ScoringSetup& setup) : setup_(setup) {
  for (int i = 0; i < count; ++i) threads_.emplace_back([this, i] { Loop(i); });
  std::unique_lock lock(mutex_);
  done_cv_.wait(lock, [&] { return ready_ == count; });
  if (error_) {
    const std::exception_ptr e = error_;
    lock.unlock();
    Stop();
    std::rethrow_exception(e);
  }
}

ThreadWorkers::~ThreadWorkers() { Stop(); }

void ThreadWorkers::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  start_cv_.notify_all();
  for (std::thread& t : threads_)
    if (t.joinable()) t.join();
}

void ThreadWorkers::Loop(int index) {
  std::unique_ptr<ScoringWorker> worker;
  try {
    worker = std::make_unique<ScoringWorker>(setup_);
  } catch (...) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
  long seen = 0;
  {
    std::lock_guard lock(mutex_);
    ++ready_;
  }
  done_cv_.notify_all();
  while (true) {
    {
      std::unique_lock lock(mutex_);
      start_cv_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) break;
      seen = generation_;
    }
    try {
      if (worker) worker->ScoreBlocks(setup_, batch_);
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      ++finished_;
    }
    done_cv_.notify_all();
  }
}

double ThreadWorkers::CpuSeconds() {
  double total = 0;
  clockid_t clock{};
  for (std::thread& t : threads_)
    if (pthread_getcpuclockid(t.native_handle(), &clock) == 0) total += CpuClockSeconds(clock);
  return total;
}

void ThreadWorkers::Run(const ScoringBatch& batch) {
  {
    std::lock_guard lock(mutex_);
    batch_ = batch;
    finished_ = 0;
    ++generation_;
  }
  start_cv_.notify_all();
  std::unique_lock lock(mutex_);
  done_cv_.wait(lock, [&] { return finished_ == Count(); });
  if (error_) {
    const std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

// ---- ProcessWorkers ----

namespace {

constexpr int kMaxProcesses = 64;
constexpr int kCandidatesPerRoundTrip = 2048;
constexpr int kPollSeconds = 1;    // how often a waiting side checks the other is alive
constexpr int kStallSeconds = 60;  // no progress for this long = a hung worker

size_t RoundUp(size_t n) { return (n + 63) / 64 * 64; }

timespec MonotonicSecondsFromNow(int seconds) {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  t.tv_sec += seconds;
  return t;
}

// How a reaped child ended, for the error message.
std::string DescribeEnd(pid_t pid, int status) {
  const std::string who = "worker process " + std::to_string(pid);
  if (WIFSIGNALED(status)) return who + " was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                                  strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return who + " exited with status " + std::to_string(WEXITSTATUS(status));
  return who + " ended";
}

// SIGINT / SIGTERM blocked on the calling thread for the lifetime of this object:
// a child must not die from one delivered between fork() and its ignoring them.
class InterruptsBlocked {
 public:
  InterruptsBlocked() {
    sigset_t interrupts;
    sigemptyset(&interrupts);
    sigaddset(&interrupts, SIGINT);
    sigaddset(&interrupts, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &interrupts, &previous_);
  }
  ~InterruptsBlocked() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  const sigset_t& Previous() const { return previous_; }

 private:
  sigset_t previous_{};
};

}  // namespace

struct ProcessWorkers::Shared {
  std::atomic<int> next{0};  // next candidate to hand out (also the parent's progress gauge)
  int count = 0;             // candidates in this round trip
  int block = 1;             // candidates per hand-out
  ColourBox box;             // the frame's foreground box (colour term)
  WidthScales widths;        // the person's widths
  int candidate_widths = 0;  // 1: one width per candidate in the widths array instead
  std::atomic<int> stop{0};
  std::atomic<int> failed{0};
  char error[512] = {};
  pid_t parent = 0;
  sem_t done;                     // one post per child per round trip (and after set-up)
  sem_t start[kMaxProcesses];     // one per child: a round trip (or stop) begins

  void Fail(const char* what) {
    if (failed.exchange(1) == 0) std::strncpy(error, what, sizeof error - 1);
  }
};

bool ProcessWorkers::Available() { return gl::RasteriserThreadsOff(); }

ProcessWorkers::ProcessWorkers(int count, const ScoringSetup& setup) : setup_(setup), capacity_(kCandidatesPerRoundTrip) {
  if (count < 1 || count > kMaxProcesses) throw Error("SilhouetteScorer: 1 to 64 worker processes");
  const size_t control = RoundUp(sizeof(Shared));
  const size_t foreground = RoundUp(static_cast<size_t>(setup.width) * setup.height);
  const size_t chroma = RoundUp(2 * static_cast<size_t>(setup.width) * setup.height);
  const size_t poses = RoundUp(sizeof(double) * kPoseDoubles * capacity_);
  const size_t costs = RoundUp(sizeof(double) * capacity_);
  const size_t widths = RoundUp(sizeof(WidthScales) * capacity_);
  mapping_bytes_ = control + foreground + chroma + poses + costs + widths;
  void* memory = mmap(nullptr, mapping_bytes_, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (memory == MAP_FAILED) throw Error(std::string("SilhouetteScorer: cannot map shared memory: ") + std::strerror(errno));
  auto* base = static_cast<uint8_t*>(memory);
  shared_ = new (base) Shared;
  foreground_ = base + control;
  chroma_ = foreground_ + foreground;
  poses_ = reinterpret_cast<double*>(chroma_ + chroma);
  costs_ = reinterpret_cast<double*>(chroma_ + chroma + poses);
  widths_ = new (chroma_ + chroma + poses + costs) WidthScales[capacity_];
  shared_->parent = getpid();
  try {
    bool semaphores = sem_init(&shared_->done, /*pshared=*/1, 0) == 0;
    for (int i = 0; i < count && semaphores; ++i) semaphores = sem_init(&shared_->start[i], 1, 0) == 0;
    if (!semaphores) throw Error(std::string("SilhouetteScorer: no process-shared semaphores: ") + std::strerror(errno));
    ForkChildren(count);
    WaitForWorkers("set-up");
    if (shared_->failed.load()) throw Error(std::string("SilhouetteScorer worker: ") + shared_->error);
  } catch (...) {
    Shutdown();
    throw;
  }
}

ProcessWorkers::~ProcessWorkers() { Shutdown(); }

uint8_t* ProcessWorkers::Foreground() { return foreground_; }
uint8_t* ProcessWorkers::Chroma() { return chroma_; }

void ProcessWorkers::ForkChildren(int count) {
  const InterruptsBlocked blocked;
  for (int i = 0; i < count; ++i) {
    const pid_t pid = fork();
    if (pid == 0) {
      // The terminal's Ctrl-C reaches the whole process group; `track` finishes its
      // frame on SIGINT / SIGTERM, which needs the workers: they ignore both and end
      // when told to or when the parent is gone.
      std::signal(SIGINT, SIG_IGN);
      std::signal(SIGTERM, SIG_IGN);
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != shared_->parent) _exit(0);  // the parent died before prctl
      pthread_sigmask(SIG_SETMASK, &blocked.Previous(), nullptr);
      ChildMain(i);
    }
    if (pid < 0) throw Error(std::string("SilhouetteScorer: cannot start a worker process: ") + std::strerror(errno));
    children_.push_back(pid);
  }
}

void ProcessWorkers::ChildMain(int index) {
  // Only this worker's context and the shared mapping from here on; never return or
  // unwind into the parent's frames, never flush its stdio buffers: leave with _exit.
  std::unique_ptr<ScoringWorker> worker;
  try {
    worker = std::make_unique<ScoringWorker>(setup_);
  } catch (const std::exception& e) {
    shared_->Fail(e.what());
  } catch (...) {
    shared_->Fail("unknown error in set-up");
  }
  sem_post(&shared_->done);
  while (true) {
    const timespec deadline = MonotonicSecondsFromNow(kPollSeconds);
    if (sem_clockwait(&shared_->start[index], CLOCK_MONOTONIC, &deadline) != 0) {
      if (errno != EINTR && errno != ETIMEDOUT) _exit(2);
      if (getppid() != shared_->parent) _exit(0);  // the parent is gone
      continue;
    }
    if (shared_->stop.load()) _exit(0);
    if (worker) {
      try {
        worker->ScoreBlocks(setup_, ScoringBatch{poses_, shared_->count, costs_, foreground_, chroma_, shared_->box,
                                                 &shared_->next, shared_->block, shared_->widths,
                                                 shared_->candidate_widths ? widths_ : nullptr});
      } catch (const std::exception& e) {
        shared_->Fail(e.what());
      } catch (...) {
        shared_->Fail("unknown error");
      }
    }
    sem_post(&shared_->done);
  }
}

void ProcessWorkers::ThrowIfAChildEnded(const char* what) {
  for (pid_t& pid : children_) {
    if (pid <= 0) continue;
    int status = 0;
    const pid_t reaped = waitpid(pid, &status, WNOHANG);
    if (reaped == 0) continue;
    // ECHILD: reaped by someone else (SIGCHLD ignored): gone all the same.
    const std::string how = reaped == pid ? DescribeEnd(pid, status) : "worker process " + std::to_string(pid) + " ended";
    pid = -1;
    broken_ = true;
    throw Error("SilhouetteScorer: " + how + " during " + what + "; the scorer cannot be used any more");
  }
}

// One post on `done` per child. A child that dies instead, or workers that make no
// progress (no candidate handed out, no child done) for kStallSeconds, are an
// error, not a hang. A signal to the parent (EINTR) just resumes the wait.
void ProcessWorkers::WaitForWorkers(const char* what) {
  int last_next = shared_->next.load();
  int idle_seconds = 0;
  for (size_t received = 0; received < children_.size();) {
    const timespec deadline = MonotonicSecondsFromNow(kPollSeconds);
    if (sem_clockwait(&shared_->done, CLOCK_MONOTONIC, &deadline) == 0) {
      ++received;
      idle_seconds = 0;
      continue;
    }
    if (errno == EINTR) continue;
    ThrowIfAChildEnded(what);
    const int next = shared_->next.load();
    idle_seconds = next == last_next ? idle_seconds + kPollSeconds : 0;
    last_next = next;
    if (idle_seconds >= kStallSeconds) {
      broken_ = true;
      throw Error(std::string("SilhouetteScorer: the worker processes made no progress for ") +
                  std::to_string(kStallSeconds) + " s during " + what + "; the scorer cannot be used any more");
    }
  }
}

double ProcessWorkers::CpuSeconds() const {
  double total = 0;
  clockid_t clock{};
  for (pid_t pid : children_)
    if (pid > 0 && clock_getcpuclockid(pid, &clock) == 0) total += CpuClockSeconds(clock);
  return total;
}

void ProcessWorkers::Score(std::span<const Pose> candidates, std::span<double> costs, const ColourBox& box,
                           const WidthScales& widths, std::span<const WidthScales> candidate_widths) {
  if (broken_) throw Error("SilhouetteScorer: a worker process has ended; the scorer cannot score any more");
  for (size_t offset = 0; offset < candidates.size(); offset += capacity_) {
    const int count = static_cast<int>(std::min<size_t>(capacity_, candidates.size() - offset));
    std::memcpy(poses_, candidates[offset].data(), sizeof(double) * kPoseDoubles * count);
    shared_->count = count;
    shared_->box = box;
    shared_->widths = widths;
    shared_->candidate_widths = candidate_widths.empty() ? 0 : 1;
    if (!candidate_widths.empty()) std::copy_n(candidate_widths.begin() + offset, count, widths_);
    shared_->block = BlockSize(count, Count(), setup_.tiles_x * setup_.tiles_y);
    shared_->next.store(0);
    for (size_t i = 0; i < children_.size(); ++i) sem_post(&shared_->start[i]);  // (a release barrier)
    WaitForWorkers("scoring");
    if (shared_->failed.load()) {
      const std::string what = shared_->error;
      shared_->failed.store(0);
      throw Error("SilhouetteScorer worker: " + what);
    }
    std::memcpy(costs.data() + offset, costs_, sizeof(double) * count);
  }
}

void ProcessWorkers::Shutdown() {
  if (!shared_) return;
  // A forked copy of the parent (fork without exec, then exit) shares the mapping
  // but not the children: it must not stop them.
  if (getpid() == shared_->parent) {
    shared_->stop.store(1);
    for (size_t i = 0; i < children_.size(); ++i) sem_post(&shared_->start[i]);
    for (pid_t pid : children_) {
      if (pid <= 0) continue;
      int status = 0;
      bool reaped = false;
      for (int tries = 0; tries < 200 && !reaped; ++tries) {  // up to 2 s to finish a round trip
        reaped = waitpid(pid, &status, WNOHANG) != 0;        // (or -1: not ours any more)
        if (!reaped) usleep(10000);
      }
      if (!reaped) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
      }
    }
  }
  children_.clear();
  munmap(shared_, mapping_bytes_);
  shared_ = nullptr;
}

}  // namespace hdtrack::render
