// `hdtrack segment`: masks per frame, the table, errors naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/io/video.h"
#include "seg_clip.h"
#include "test_support.h"

namespace hdtrack {
namespace {

// ---- hdtrack segment ----

// A short clip: empty frames first, then the figure walking; MJPG AVI keeps it small and exact enough.
// The truth masks go to DIR/truth/.
std::string WriteClip(const test::TempDir& dir, int frames, int empty_frames) {
  return test::WriteWalkClip(dir.path().string(), frames, 2, [&](int i) { return i >= empty_frames; }, true);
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

TEST(SegCommand, ScoresAgainstTruthMasksBesideMog2) {
  test::TempDir dir;
  const std::string clip = WriteClip(dir, 14, 5);
  const std::string log = dir / "log.txt";
  ASSERT_EQ(test::RunHdtrack("-q segment --video '" + clip + "' --bg-frames 5 --out '" + (dir / "m") +
                                 "' --truth-masks '" + (dir / "truth") + "'",
                             log),
            0);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream lines(text);
  std::string line;
  double horprasert_f = -1;
  bool mog2 = false;
  while (std::getline(lines, line)) {
    char method[64];
    double precision, recall, f;
    if (std::sscanf(line.c_str(), "horprasert (cleaned) %lf %lf %lf", &precision, &recall, &f) == 3) horprasert_f = f;
    if (std::sscanf(line.c_str(), "%63s (cleaned) %lf %lf %lf", method, &precision, &recall, &f) == 4 &&
        std::string(method) == "mog2")
      mog2 = true;
  }
  EXPECT_GT(horprasert_f, 0.85) << text;  // a 90 px figure in a 160x120 MJPG clip: edges dominate
  EXPECT_TRUE(mog2) << text;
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
