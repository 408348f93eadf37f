#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/video.h"
#include "test_support.h"

namespace hdtrack {
namespace {

cv::Mat NumberedFrame(int i) {
  cv::Mat f(120, 160, CV_8UC3, cv::Scalar(20, 40, 60));
  cv::rectangle(f, cv::Rect(10 + 5 * i, 30, 20, 50), cv::Scalar(250, 250, 250), cv::FILLED);
  return f;
}

TEST(Video, WritesMp4AndReadsEveryFrameBack) {
  test::TempDir dir;
  const std::string path = dir / "clip.mp4";
  {
    VideoWriter writer(path, 25, {160, 120});
    for (int i = 0; i < 12; ++i) writer.Write(NumberedFrame(i));
    writer.Close();
    EXPECT_EQ(writer.FinalPath(), path);
  }
  VideoReader reader(path);
  EXPECT_EQ(reader.Width(), 160);
  EXPECT_NEAR(reader.Fps(), 25, 1e-6);
  cv::Mat frame;
  int n = 0;
  while (reader.Read(frame)) {
    // The moving white box is where it was drawn (lossy codec: compare coarsely).
    cv::Mat gray;
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    EXPECT_GT(gray.at<uchar>(55, 20 + 5 * n), 200) << "frame " << n;
    EXPECT_LT(gray.at<uchar>(55, 150), 100) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 12);
  EXPECT_FALSE(reader.EndedEarly());
}

TEST(Video, PartialFileIsNotAtTheFinalNameUntilClosed) {
  test::TempDir dir;
  const std::string path = dir / "clip.avi";
  {
    VideoWriter writer(path, 25, {160, 120});
    writer.Write(NumberedFrame(0));
    EXPECT_FALSE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Video, UnreadableFilesNameThemselves) {
  test::TempDir dir;
  const std::string garbage = dir / "garbage.mp4";
  std::ofstream(garbage) << "this is not a video";
  for (const std::string& p : {garbage, dir / "absent.mp4"}) {
    try {
      VideoReader reader(p);
      FAIL() << "expected an error for " << p;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }
}

TEST(Video, WrongFrameSizeIsAnError) {
  test::TempDir dir;
  VideoWriter writer(dir / "clip.mp4", 25, {160, 120});
  EXPECT_THROW(writer.Write(cv::Mat(100, 100, CV_8UC3)), Error);
}

}  // namespace
}  // namespace hdtrack
