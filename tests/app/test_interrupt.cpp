// Interrupted work: SIGTERM makes segment finish the frame in progress and close
// every output under its final name (exit 130), with a mask for every row of its
// table; SIGKILL of a second train to the same --out leaves a whole model there.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "hdtrack/core/io/bvh_export.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/video.h"
#include "test_support.h"

namespace hdtrack {
namespace {

namespace fs = std::filesystem;

// Starts `hdtrack <args>` (output to `log`); returns its pid.
pid_t StartHdtrack(const std::string& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string command = "exec " + std::string(HDTRACK_BINARY) + " " + args + " > '" + log + "' 2>&1";
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

// Waits (up to a minute) until `path` holds more than `bytes` bytes.
void WaitForBytes(const std::string& path, std::uintmax_t bytes) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(path, ec) && fs::file_size(path, ec) > bytes) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

int ExitCode(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

TEST(Interrupt, SegmentFinishesTheFrameAndClosesItsTable) {
  test::TempDir dir;
  const std::string video = dir / "scene.avi";
  {
    VideoWriter writer(video, 25, {160, 120});
    for (int i = 0; i < 1500; ++i) {
      cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(40, 80, 120));
      if (i >= 30) cv::rectangle(frame, cv::Rect(i % 130, 30, 20, 60), cv::Scalar(230, 230, 230), cv::FILLED);
      writer.Write(frame);
    }
    writer.Close();
  }
  const std::string out = dir / "masks", log = dir / "log.txt";
  const pid_t pid = StartHdtrack("segment --video '" + video + "' --out '" + out + "'", log);
  ASSERT_GT(pid, 0);
  WaitForBytes(PartialPath(out + "/foreground.csv"), 3000);
  kill(pid, SIGTERM);
  ASSERT_EQ(ExitCode(pid), 130) << test::ReadFile(log);
  const std::string table = test::ReadFile(out + "/foreground.csv");
  const long rows = std::count(table.begin(), table.end(), '\n') - 1;  // less the header
  long masks = 0;
  for (const auto& entry : fs::directory_iterator(out)) masks += entry.path().extension() == ".png" ? 1 : 0;
  EXPECT_GT(rows, 10);
  EXPECT_LT(rows, 1500);
  EXPECT_EQ(masks, rows) << "every row has its mask, no half-written frame";
}

TEST(Interrupt, ASecondTrainKilledMidwayLeavesTheFirstModel) {
  test::TempDir dir;
  fs::create_directories(dir / "mocap");
  for (int c = 0; c < 3; ++c)
    WriteBvh(dir / ("mocap/walk" + std::to_string(c) + ".bvh"), SynthesizeWalk(RandomGait(20 + c), 300, 30), 30);
  const std::string model = dir / "model.hdm", log = dir / "log.txt";
  const std::string train = "train --mocap '" + (dir / "mocap") + "' --clusters 6 --out '" + model + "'";
  ASSERT_EQ(test::RunHdtrack(train, log), 0) << test::ReadFile(log);
  // Killed at a spread of moments: while loading, training and (at the latest) writing.
  for (int delay_ms : {50, 300, 800, 1500}) {
    const pid_t pid = StartHdtrack(train + " --seed 9", log);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    ExitCode(pid);
    // The first run's file, or (when the second finished before the kill) the second's whole file.
    EXPECT_NO_THROW(LoadModel(model)) << "after " << delay_ms << " ms";
    EXPECT_FALSE(test::ReadFile(model).empty());
  }
}

}  // namespace
}  // namespace hdtrack
