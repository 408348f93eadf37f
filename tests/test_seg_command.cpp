// `hdtrack segment`: masks per frame, the table, errors naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/video.h"
#include "seg_scene.h"
#include "test_support.h"

namespace hdtrack {
namespace {

// ---- hdtrack segment ----

// A short clip: empty frames first, then the figure walking; MJPG AVI keeps it small and exact enough.
std::string WriteClip(const test::TempDir& dir, int frames, int empty_frames) {
  std::mt19937 rng(2);
  const cv::Size size(160, 120);
  const cv::Mat background = test::TexturedBackground(size, 4);
  VideoWriter writer(dir / "clip.avi", 25, size);
  for (int i = 0; i < frames; ++i) {
    const bool figure = i >= empty_frames;
    writer.Write(test::MakeScene(background, rng, 2.0, figure, figure, {30 + 8 * i, 112}, 90).frame);
  }
  writer.Close();
  return writer.FinalPath();
}

TEST(SegCommand, WritesOneMaskPerFrameAndTheForegroundTable) {
  test::TempDir dir;
  const std::string clip = WriteClip(dir, 12, 5);
  const std::string out = dir / "masks";
  ASSERT_EQ(test::RunHdtrack("segment --video '" + clip + "' --bg-frames 5 --classes --out '" + out + "'",
                             dir / "log.txt"),
            0);
  for (int i = 0; i < 12; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    const cv::Mat mask = cv::imread(out + "/" + name, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << name;
    EXPECT_EQ(mask.type(), CV_8U);
    EXPECT_EQ(mask.size(), cv::Size(160, 120));
    if (i >= 8) EXPECT_GT(cv::countNonZero(mask), 300) << name;
    EXPECT_TRUE(std::filesystem::exists(out + "/classes/" + name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/000012.png"));
  std::ifstream table(out + "/foreground.csv");
  std::string line;
  int rows = 0;
  std::getline(table, line);
  EXPECT_EQ(line.rfind("frame,fraction,person,", 0), 0u) << line;
  while (std::getline(table, line)) ++rows;
  EXPECT_EQ(rows, 12);
}

TEST(SegCommand, MissingVideoIsAnErrorNamingIt) {
  test::TempDir dir;
  const std::string log = dir / "log.txt";
  EXPECT_NE(test::RunHdtrack("segment --video /nonexistent/walk.mp4 --bg-frames 5 --out '" + (dir / "m") + "'", log), 0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("/nonexistent/walk.mp4"), std::string::npos) << text;
}

}  // namespace
}  // namespace hdtrack
