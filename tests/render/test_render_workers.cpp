// The forked scoring workers' life cycle: a dead worker is an error (not a hang),
// interrupts meant for the parent leave them alone, and they end with the scorer
// or with the process that forked them.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "hdtrack/core/util/error.h"
#include "scoring_workers.h"
#include "walk_poses.h"

namespace hdtrack::render {
namespace {

using namespace std::chrono_literals;

ScoringSetup ScoringSetupFor(const Camera& camera) { return ScoringSetup{BodyShape{}, OutlineProjector(camera, 160, 120, 0.1), 160, 120}; }

bool Gone(pid_t pid) { return kill(pid, 0) != 0 && errno == ESRCH; }

// Reaps `pid` (a child or an orphan adopted by this subreaper) within `limit`; its wait status, or -1.
int ReapWithin(pid_t pid, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (std::chrono::steady_clock::now() < end) {
    if (waitpid(pid, &status, WNOHANG) == pid) return status;
    std::this_thread::sleep_for(10ms);
  }
  return -1;
}

TEST(BlockSize, GivesEveryWorkerAShareOfSmallBatchesAndFullFramebuffersOfLargeOnes) {
  EXPECT_EQ(BlockSize(1, 2, 16), 1);
  EXPECT_EQ(BlockSize(9, 2, 16), 5);     // 5 + 4
  EXPECT_EQ(BlockSize(41, 2, 16), 11);   // 2 blocks each: 11 + 11 | 11 + 8
  EXPECT_EQ(BlockSize(250, 2, 16), 16);  // full framebuffers
  EXPECT_EQ(BlockSize(32, 2, 16), 16);
  EXPECT_EQ(BlockSize(33, 3, 16), 11);
  EXPECT_EQ(BlockSize(100, 1, 1), 1);
}

class ProcessWorkersTest : public ::testing::Test {
 protected:
  Camera camera = test::SideViewCamera();
  ScoringSetup setup = ScoringSetupFor(camera);
  std::vector<Pose> candidates = test::CandidateBatch(100, 3);
  std::vector<double> costs = std::vector<double>(candidates.size());
};

TEST_F(ProcessWorkersTest, AKilledWorkerIsAnErrorNamingTheSignalNotAHang) {
  std::vector<pid_t> pids;
  {
    ProcessWorkers workers(2, setup);
    pids.assign(workers.Pids().begin(), workers.Pids().end());
    workers.Score(candidates, costs);
    ASSERT_EQ(kill(pids[0], SIGKILL), 0);
    const auto start = std::chrono::steady_clock::now();
    try {
      workers.Score(candidates, costs);
      FAIL() << "scored with a dead worker";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("killed by signal 9"), std::string::npos) << e.what();
    }
    EXPECT_LT(std::chrono::steady_clock::now() - start, 5s);
    EXPECT_THROW(workers.Score(candidates, costs), Error);  // stays unusable
  }
  for (pid_t pid : pids) EXPECT_TRUE(Gone(pid)) << pid;  // reaped, no zombies
}

TEST_F(ProcessWorkersTest, WorkersIgnoreInterruptsAndEndWithTheirOwner) {
  std::vector<pid_t> pids;
  std::vector<double> before(costs.size());
  {
    ProcessWorkers workers(2, setup);
    pids.assign(workers.Pids().begin(), workers.Pids().end());
    workers.Score(candidates, before);
    for (pid_t pid : pids) {
      ASSERT_EQ(kill(pid, SIGINT), 0);
      ASSERT_EQ(kill(pid, SIGTERM), 0);
    }
    std::this_thread::sleep_for(100ms);
    workers.Score(candidates, costs);
    EXPECT_EQ(costs, before);
    for (pid_t pid : pids) EXPECT_FALSE(Gone(pid));
  }
  for (pid_t pid : pids) EXPECT_TRUE(Gone(pid)) << pid;
}

// `track` catches SIGINT and finishes its frame: a signal arriving while the parent
// waits for its workers must neither abort the wait nor lose results.
TEST_F(ProcessWorkersTest, AnInterruptedParentKeepsWaitingForItsWorkers) {
  const std::vector<Pose> many = test::CandidateBatch(1500, 8);
  std::vector<double> quiet(many.size()), interrupted(many.size());
  ProcessWorkers workers(2, setup);
  workers.Score(many, quiet);
  struct sigaction counting{}, previous{};
  static std::atomic<int> caught{0};
  caught = 0;
  counting.sa_handler = [](int) { caught.fetch_add(1); };
  sigemptyset(&counting.sa_mask);
  ASSERT_EQ(sigaction(SIGINT, &counting, &previous), 0);
  std::atomic<bool> scoring{true};
  std::thread interrupter([&] {
    sigset_t interrupts;
    sigemptyset(&interrupts);
    sigaddset(&interrupts, SIGINT);
    pthread_sigmask(SIG_BLOCK, &interrupts, nullptr);  // so they reach the scoring thread
    while (scoring.load()) {
      kill(getpid(), SIGINT);
      std::this_thread::sleep_for(1ms);
    }
  });
  workers.Score(many, interrupted);
  scoring = false;
  interrupter.join();
  sigaction(SIGINT, &previous, nullptr);
  EXPECT_GT(caught.load(), 0);
  EXPECT_EQ(interrupted, quiet);
}

TEST_F(ProcessWorkersTest, WorkersEndWhenTheProcessThatForkedThemDies) {
  // This process adopts the orphaned workers, so it can see them end and reap them.
  ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int pipe_ends[2];
  ASSERT_EQ(pipe(pipe_ends), 0);
  const pid_t owner = fork();
  ASSERT_GE(owner, 0);
  if (owner == 0) {  // builds the workers, reports their pids, then waits to be killed
    close(pipe_ends[0]);
    pid_t pids[2] = {0, 0};
    try {
      ProcessWorkers workers(2, setup);
      workers.Score(candidates, costs);
      pids[0] = workers.Pids()[0];
      pids[1] = workers.Pids()[1];
      if (write(pipe_ends[1], pids, sizeof pids) != sizeof pids) _exit(1);
      while (true) pause();
    } catch (...) {
      _exit(1);
    }
  }
  close(pipe_ends[1]);
  pid_t pids[2] = {0, 0};
  const bool reported = read(pipe_ends[0], pids, sizeof pids) == sizeof pids;
  close(pipe_ends[0]);
  kill(owner, SIGKILL);
  waitpid(owner, nullptr, 0);
  if (reported) {
    for (pid_t pid : pids) {
      const int status = ReapWithin(pid, 3s);  // PR_SET_PDEATHSIG: at once, not at the next poll
      EXPECT_TRUE(status != -1 && WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << pid << " status " << status;
      if (status == -1) kill(pid, SIGKILL), waitpid(pid, nullptr, 0);
    }
  }
  prctl(PR_SET_CHILD_SUBREAPER, 0);
  EXPECT_TRUE(reported) << "the owner process could not start its workers";
}

}  // namespace
}  // namespace hdtrack::render
