// Bad input for every reader: each case is refused with hdtrack::Error naming the
// file, the line or key, and what was expected (never another exception or a crash).
#include <gtest/gtest.h>
#include <gtest/gtest-spi.h>

#include <fstream>
#include <functional>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/calibration/calibrate.h"
#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/video.h"
#include "test_support.h"

namespace hdtrack {
namespace {

// Runs `load` and expects an hdtrack::Error whose message holds every one of `words`.
void ExpectRefused(const std::function<void()>& load, const std::vector<std::string>& words) {
  try {
    load();
    ADD_FAILURE() << "accepted; expected an error with '" << words.front() << "'";
  } catch (const Error& e) {
    const std::string message = e.what();
    for (const std::string& w : words) EXPECT_NE(message.find(w), std::string::npos) << "'" << w << "' not in: " << message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an hdtrack::Error: " << e.what();
  }
}

// ------------------------------------------------------------------ camera.yml

// A valid camera.yml, key by key; a test removes or replaces keys.
std::map<std::string, std::string> CameraKeys() {
  const auto mat = [](int rows, int cols, const std::string& data) {
    return "!!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " + std::to_string(cols) +
           "\n   dt: d\n   data: [ " + data + " ]";
  };
  return {{"image_width", "640"},
          {"image_height", "480"},
          {"camera_matrix", mat(3, 3, "500., 0., 320., 0., 500., 240., 0., 0., 1.")},
          {"distortion_coefficients", mat(1, 5, "0., 0., 0., 0., 0.")},
          {"rotation", mat(3, 3, "1., 0., 0., 0., 0., -1., 0., 1., 0.")},
          {"translation", mat(3, 1, "0., 1000., 4000.")}};
}

std::string CameraYaml(const std::map<std::string, std::string>& keys) {
  std::string text = "%YAML:1.0\n---\n";
  for (const auto& [key, value] : keys) text += key + ": " + value + "\n";
  return text;
}

class CameraFile : public ::testing::Test {
 protected:
  // Writes the keys as camera.yml and expects LoadCamera to refuse it with `words` (and the path).
  void ExpectCameraRefused(const std::map<std::string, std::string>& keys, std::vector<std::string> words) {
    test::WriteFile(path_, CameraYaml(keys));
    words.push_back(path_);
    ExpectRefused([&] { LoadCamera(path_); }, words);
  }
  test::TempDir dir_;
  const std::string path_ = dir_ / "camera.yml";
};

TEST_F(CameraFile, TheValidFileLoads) {
  test::WriteFile(path_, CameraYaml(CameraKeys()));
  const Camera c = LoadCamera(path_);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.fx, 500);
  EXPECT_EQ(c.translation.z(), 4000);
}

TEST_F(CameraFile, MissingKeysAreNamed) {
  for (const char* key :
       {"image_width", "image_height", "camera_matrix", "distortion_coefficients", "rotation", "translation"}) {
    auto keys = CameraKeys();
    keys.erase(key);
    ExpectCameraRefused(keys, {"missing key '" + std::string(key) + "'", "expected"});
  }
}

TEST_F(CameraFile, WrongMatrixSizesAreNamed) {
  auto keys = CameraKeys();
  keys["camera_matrix"] = "!!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [ 500., 0., 0., 500. ]";
  ExpectCameraRefused(keys, {"key 'camera_matrix' is 2x2", "expected a 3x3 opencv-matrix"});
  // rows x cols disagreeing with the data: OpenCV itself would assert.
  keys["camera_matrix"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 0., 500. ]";
  ExpectCameraRefused(keys, {"key 'camera_matrix'", "'data' must list rows x cols = 9 numbers"});
  keys = CameraKeys();
  keys["translation"] = "!!opencv-matrix\n   rows: 1\n   cols: 2\n   dt: d\n   data: [ 0., 1. ]";
  ExpectCameraRefused(keys, {"key 'translation' is 1x2", "expected a 3x1"});
  keys = CameraKeys();
  keys["distortion_coefficients"] = "!!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [ 0., 0., 0. ]";
  ExpectCameraRefused(keys, {"key 'distortion_coefficients' is 1x3", "4, 5, 8, 12 or 14 values"});
  keys = CameraKeys();
  keys["rotation"] = "!!opencv-matrix\n   rows: 100000\n   cols: 100000\n   dt: d\n   data: [ 0. ]";
  ExpectCameraRefused(keys, {"key 'rotation'", "'rows' must be a whole number from 1 to 64"});
}

TEST_F(CameraFile, WrongTypesAreNamed) {
  auto keys = CameraKeys();
  keys["camera_matrix"] = "500";
  ExpectCameraRefused(keys, {"key 'camera_matrix' is not an opencv-matrix"});
  keys["camera_matrix"] = "[ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]";
  ExpectCameraRefused(keys, {"key 'camera_matrix' is not an opencv-matrix"});
  keys["camera_matrix"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: \"3d\"\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]";
  ExpectCameraRefused(keys, {"key 'camera_matrix'", "'dt' is '3d'", "one-channel"});
  keys = CameraKeys();
  keys["image_width"] = "wide";
  ExpectCameraRefused(keys, {"key 'image_width' is not a number"});
  keys["image_width"] = "1e12";
  ExpectCameraRefused(keys, {"key 'image_width'", "whole number of pixels"});
  keys["image_width"] = "640.5";
  ExpectCameraRefused(keys, {"key 'image_width'", "whole number of pixels"});
  keys = CameraKeys();
  keys["camera_matrix"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 2., 320., 0., 500., 240., 0., 0., 1. ]";
  ExpectCameraRefused(keys, {"key 'camera_matrix' must be [fx 0 cx; 0 fy cy; 0 0 1]"});
  keys["camera_matrix"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ -500., 0., 320., 0., 500., 240., 0., 0., 1. ]";
  ExpectCameraRefused(keys, {"positive focal lengths"});
}

TEST_F(CameraFile, NonFiniteValuesAreNamed) {
  auto keys = CameraKeys();
  keys["camera_matrix"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., .nan, 0., 500., 240., 0., 0., 1. ]";
  ExpectCameraRefused(keys, {"key 'camera_matrix': entry (0, 2) is not a finite number"});
  keys = CameraKeys();
  keys["translation"] = "!!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ 0., .inf, 4000. ]";
  ExpectCameraRefused(keys, {"key 'translation': entry (1, 0) is not a finite number"});
  keys = CameraKeys();
  keys["distortion_coefficients"] = "!!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., -.inf, 0., 0., 0. ]";
  ExpectCameraRefused(keys, {"key 'distortion_coefficients': entry (0, 1) is not a finite number"});
  keys = CameraKeys();
  keys["reprojection_rms_px"] = ".nan";
  ExpectCameraRefused(keys, {"key 'reprojection_rms_px' is not a finite number"});
}

TEST_F(CameraFile, ARotationThatIsNotARotationIsNamed) {
  auto keys = CameraKeys();
  keys["rotation"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 2., 0., 0., 0., 2., 0., 0., 0., 2. ]";
  ExpectCameraRefused(keys, {"key 'rotation' is not a rotation matrix", "orthonormal, determinant 1"});
  keys["rotation"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ -1., 0., 0., 0., 1., 0., 0., 0., 1. ]";
  ExpectCameraRefused(keys, {"key 'rotation' is not a rotation matrix"});  // a reflection
}

TEST_F(CameraFile, IncompleteTsaiParametersAreNamed) {
  auto keys = CameraKeys();
  keys["tsai_f_mm"] = "8.";
  ExpectCameraRefused(keys, {"missing key 'tsai_kappa1'"});
  for (const char* k : {"tsai_kappa1", "tsai_cx", "tsai_cy", "tsai_sx", "tsai_ncx", "tsai_nfx", "tsai_dx", "tsai_dy",
                        "tsai_dpx", "tsai_dpy"})
    keys[k] = "1.";
  keys["tsai_kappa1"] = ".nan";
  ExpectCameraRefused(keys, {"key 'tsai_kappa1' is not a finite number"});
}

TEST_F(CameraFile, NotYamlIsNamed) {
  test::WriteFile(path_, std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  ExpectRefused([&] { LoadCamera(path_); }, {path_});
  test::WriteFile(path_, "");
  ExpectRefused([&] { LoadCamera(path_); }, {path_, "empty file"});
  test::WriteFile(path_, "%YAML:1.0\n---\nimage_width: 640\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   dt: 3d\n");
  ExpectRefused([&] { LoadCamera(path_); }, {path_ + ": not a readable OpenCV YAML camera file: line 6: "});
  test::WriteFile(path_, "%YAML:1.0\n---\n- 1\n- 2\n");
  ExpectRefused([&] { LoadCamera(path_); }, {path_});
  ExpectRefused([&] { LoadCamera(dir_.path().string()); }, {dir_.path().string(), "not a regular file"});
  // Found by fuzz_camera: a key starting with ':' made OpenCV's parser throw std::length_error.
  test::WriteFile(path_, "%YAML:1.0\n---\nimage_width: 640\ntranslation: !!opencv-matrix\n   rows: 3\n   :td d\n");
  ExpectRefused([&] { LoadCamera(path_); }, {path_ + ": not a readable OpenCV YAML camera file"});
  // Found by fuzz_camera: text after the document marker on its line kept OpenCV 4.6's parser
  // busy without end (this input, reduced from the fuzzer's, hung for over a minute).
  test::WriteFile(path_, "%YAML:1.0\n---h: 0\nicv-\n");
  ExpectRefused([&] { LoadCamera(path_); }, {path_ + ": not a readable OpenCV YAML camera file: line 2: '---'"});
  test::WriteFile(path_, "%YAML:1.0\n---\nimage_width: 640\n...x\n");
  ExpectRefused([&] { LoadCamera(path_); }, {path_, "line 4: '...'"});
}

// A child's sanitizer report (scripts/sanitize.sh gives it exit code 97) fails the test even
// where the test expects the child to fail, and quotes the child's log; other codes pass through.
TEST(SanitizerReports, AChildsReportFailsTheTestWithItsLog) {
  static test::TempDir dir;
  static const std::string log = (dir.path() / "child.txt").string();
  EXPECT_NONFATAL_FAILURE(test::RunChild("sh -c 'echo runtime error: overflow >&2; exit 97'", log),
                          "runtime error: overflow");
  EXPECT_EQ(test::RunChild("sh -c 'exit 1'", log), 1);
  EXPECT_EQ(test::RunChild("true"), 0);
}

// Through the command: a bad camera file is an error (exit 1), never an internal error (exit 2).
TEST_F(CameraFile, CommandsReportABadCameraAsAnError) {
  auto keys = CameraKeys();
  keys["camera_matrix"] = "!!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 0., 500. ]";
  test::WriteFile(path_, CameraYaml(keys));
  const std::string video = dir_ / "clip.avi", log = dir_ / "log.txt";
  {
    VideoWriter writer(video, 25, {640, 480});
    for (int i = 0; i < 3; ++i) writer.Write(cv::Mat(480, 640, CV_8UC3, cv::Scalar(30, 60, 90)));
    writer.Close();
  }
  EXPECT_EQ(test::RunHdtrack("segment --video '" + video + "' --camera '" + path_ + "' --stature-mm 1700 --out '" +
                             (dir_ / "seg") + "'", log), 1);
  const std::string message = test::ReadFile(log);
  EXPECT_NE(message.find("camera_matrix"), std::string::npos) << message;
  EXPECT_EQ(message.find("internal error"), std::string::npos) << message;
}

TEST_F(CameraFile, SegmentWithACameraSaysTheStatureIsNeeded) {
  test::WriteFile(path_, CameraYaml(CameraKeys()));
  const std::string video = dir_ / "clip.avi", log = dir_ / "log.txt";
  {
    VideoWriter writer(video, 25, {640, 480});
    for (int i = 0; i < 3; ++i) writer.Write(cv::Mat(480, 640, CV_8UC3, cv::Scalar(30, 60, 90)));
    writer.Close();
  }
  EXPECT_EQ(test::RunHdtrack("segment --video '" + video + "' --camera '" + path_ + "' --out '" + (dir_ / "seg") + "'",
                             log), 1);
  const std::string message = test::ReadFile(log);
  EXPECT_NE(message.find("--camera needs --stature-mm"), std::string::npos) << message;
  EXPECT_EQ(message.find("0.000000"), std::string::npos) << message;
}

// ------------------------------------------------------------------ BVH

// One root with six channels and one child with three; `frames` motion lines.
std::string TinyBvh(const std::string& frames_line, const std::string& time_line, const std::string& motion,
                    const std::string& extra_brace = "") {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
         "Yrotation\n  JOINT Knee\n  {\n    OFFSET 0 -40 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
         "    End Site\n    {\n      OFFSET 0 -40 0\n    }\n  }\n" +
         extra_brace + "}\nMOTION\n" + frames_line + "\n" + time_line + "\n" + motion;
}

void ExpectBvhRefused(const std::string& text, int line, const std::string& words) {
  ExpectRefused([&] { ParseBvhText(text, "walk.bvh"); }, {"walk.bvh:" + std::to_string(line) + ":", words});
}

TEST(BvhFile, TheValidFileParses) {
  const Bvh bvh = ParseBvhText(TinyBvh("Frames: 2", "Frame Time: 0.01", "1 2 3 0 0 0 0 0 0\n1 2 3 0 0 0 0 0 10\n"), "walk.bvh");
  EXPECT_EQ(bvh.num_frames, 2);
  EXPECT_EQ(bvh.num_channels, 9);
}

TEST(BvhFile, TruncatedFilesAreRefused) {
  const std::string full = TinyBvh("Frames: 2", "Frame Time: 0.01", "1 2 3 0 0 0 0 0 0\n1 2 3 0 0 0 0 0 10\n");
  ExpectBvhRefused(full.substr(0, full.find("JOINT Knee") + 6), 6, "expected a joint name");
  ExpectBvhRefused(full.substr(0, full.find("MOTION")), 16, "expected 'MOTION', found end of file");
  ExpectBvhRefused(full.substr(0, full.find("Frame Time")), 18, "expected 'Frame'");
  ExpectBvhRefused(full.substr(0, full.size() - 12), 20, "frame 1 has 4 values, expected 9");
}

TEST(BvhFile, UnbalancedBracesAreRefused) {
  ExpectBvhRefused(TinyBvh("Frames: 1", "Frame Time: 0.01", "0 0 0 0 0 0 0 0 0\n", "}\n"), 16, "unbalanced '}'");
  std::string missing = TinyBvh("Frames: 1", "Frame Time: 0.01", "0 0 0 0 0 0 0 0 0\n");
  missing.erase(missing.find("\n  }\n") + 1, 4);  // the knee's closing brace
  ExpectBvhRefused(missing, 15, "missing '}' closing joint 'Hips'");
}

TEST(BvhFile, ChannelCountsNotMatchingTheMotionLinesAreRefused) {
  ExpectBvhRefused(TinyBvh("Frames: 2", "Frame Time: 0.01", "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0\n"), 20,
                   "frame 1 has 8 values, expected 9");
  ExpectBvhRefused(TinyBvh("Frames: 1", "Frame Time: 0.01", "0 0 0 0 0 0 0 0 0 0\n"), 19, "more than the expected 9");
  std::string wrong = TinyBvh("Frames: 1", "Frame Time: 0.01", "0 0 0 0 0 0 0 0 0\n");
  wrong.replace(wrong.find("CHANNELS 3"), 10, "CHANNELS 4");
  ExpectBvhRefused(wrong, 9, "CHANNELS declares 4 channels but lists 3");
}

TEST(BvhFile, NonFiniteValuesAreRefused) {
  for (const char* value : {"nan", "inf", "-inf", "1e999", "NaN"})
    ExpectBvhRefused(TinyBvh("Frames: 1", "Frame Time: 0.01", std::string("0 0 0 0 ") + value + " 0 0 0 0\n"), 19,
                     "a channel value");
  std::string offset = TinyBvh("Frames: 1", "Frame Time: 0.01", "0 0 0 0 0 0 0 0 0\n");
  offset.replace(offset.find("OFFSET 0 0 0") + 7, 1, "inf");
  ExpectBvhRefused(offset, 4, "an OFFSET value (a finite number)");
}

TEST(BvhFile, ZeroFramesAndAbsurdFrameTimesAreRefused) {
  ExpectBvhRefused(TinyBvh("Frames: 0", "Frame Time: 0.01", ""), 17, "frame count 0: expected at least one frame");
  ExpectBvhRefused(TinyBvh("Frames: -3", "Frame Time: 0.01", ""), 17, "expected at least one frame");
  ExpectBvhRefused(TinyBvh("Frames: 99999999999", "Frame Time: 0.01", ""), 17, "the frame count");
  for (const char* time : {"0", "-0.01", "1e-9", "3600"})
    ExpectBvhRefused(TinyBvh("Frames: 1", std::string("Frame Time: ") + time, "0 0 0 0 0 0 0 0 0\n"), 18,
                     "expected seconds per frame, 0.0001 to 10");
}

// ------------------------------------------------------------------ landmark and track CSVs

TEST(CsvFiles, LandmarkRowsWithMissingColumnsNonNumbersOrOutOfOrderAreRefused) {
  test::TempDir dir;
  const std::string path = dir / "landmarks.csv";
  const std::string header = "frame,head_u,head_v,pelvis_u,pelvis_v\n";
  test::WriteFile(path, header + "0,1,2,3,4\n1,1,2,3\n");
  ExpectRefused([&] { ReadLandmarksCsv(path); }, {path + ":3:", "row has 4 columns, expected 5"});
  test::WriteFile(path, header + "0,1,2,3,4\n1,1,2,3,four\n");
  ExpectRefused([&] { ReadLandmarksCsv(path); }, {path + ":3:", "column 'pelvis_v': expected a number, found 'four'"});
  test::WriteFile(path, header + "0,1,2,3,nan\n");
  ExpectRefused([&] { ReadLandmarksCsv(path); }, {path + ":2:", "column 'pelvis_v': expected a number"});
  test::WriteFile(path, header + "5,1,2,3,4\n3,1,2,3,4\n");
  ExpectRefused([&] { ReadLandmarksCsv(path); }, {path + ":3:", "frame 3 does not follow frame 5"});
  test::WriteFile(path, header + "5,1,2,3,4\n5,1,2,3,4\n");
  ExpectRefused([&] { ReadLandmarksCsv(path); }, {path + ":3:", "frame 5 does not follow frame 5"});
  test::WriteFile(path, "frame\n0\n");
  ExpectRefused([&] { ReadLandmarksCsv(path); }, {path + ":1:", "<joint>_u,<joint>_v pairs"});
  test::WriteFile(path, "");
  ExpectRefused([&] { ReadLandmarksCsv(path); }, {path, "empty file", "expected the header"});
}

TEST(CsvFiles, TrackRowsWithMissingColumnsNonNumbersOrOutOfOrderAreRefused) {
  test::TempDir dir;
  const std::string path = dir / "track.csv";
  std::string coords;
  for (int i = 0; i < 3 * kNumJoints; ++i) coords += ",1";
  const std::string header = TrackCsvHeader() + "\n";
  test::WriteFile(path, "frame,time_s,status,fitness\n");
  ExpectRefused([&] { ReadTrackCsv(path); }, {path + ":1:", "header has 4 columns, expected 58"});
  test::WriteFile(path, header + "0,0,ok,1" + coords.substr(2) + "\n");
  ExpectRefused([&] { ReadTrackCsv(path); }, {path + ":2:", "row has 57 columns, expected 58"});
  test::WriteFile(path, header + "0,zero,ok,1" + coords + "\n");
  ExpectRefused([&] { ReadTrackCsv(path); }, {path + ":2:", "column 'time_s': expected a number, found 'zero'"});
  test::WriteFile(path, header + "0,0,ok,inf" + coords + "\n");
  ExpectRefused([&] { ReadTrackCsv(path); }, {path + ":2:", "column 'fitness': expected a number"});
  test::WriteFile(path, header + "1,0,ok,1" + coords + "\n0,0,ok,1" + coords + "\n");
  ExpectRefused([&] { ReadTrackCsv(path); }, {path + ":3:", "frame 0 does not follow frame 1"});
  test::WriteFile(path, header + "-1,0,ok,1" + coords + "\n");
  ExpectRefused([&] { ReadTrackCsv(path); }, {path + ":2:", "expected a frame index (integer >= 0)"});
}

// ------------------------------------------------------------------ Willson point files

TEST(PointFiles, MalformedLinesAreRefusedWithTheLine) {
  test::TempDir dir;
  const std::string path = dir / "cd.dat";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"0 0 0 10 20\n1 2 3 4\n", ":2:"},            // a number short
      {"0 0 0 10 20\n1 2 3 4 5 6\n", ":2:"},        // one too many
      {"# header\n0 0 0 10 x\n", ":2:"},            // not a number
      {"0 0 0 10 20\n\n1 2 nan 4 5\n", ":3:"},      // not finite
      {"0 0 0 10 20\n1 2 3 4 1e999\n", ":2:"},      // out of range
  };
  for (const auto& [text, line] : cases) {
    test::WriteFile(path, text);
    ExpectRefused([&] { calib::LoadPointPairs(path); }, {path + line, "expected 5 numbers 'x y z Xf Yf'"});
  }
  test::WriteFile(path, "# only comments\n\n");
  ExpectRefused([&] { calib::LoadPointPairs(path); }, {path, "no point pairs", "expected lines 'x y z Xf Yf'"});
  test::WriteFile(path, "");
  ExpectRefused([&] { calib::LoadPointPairs(path); }, {path, "no point pairs"});
}

// ------------------------------------------------------------------ videos

cv::Mat Frame(int width, int height, int i) {
  cv::Mat f(height, width, CV_8UC3, cv::Scalar(20, 40, 60));
  cv::rectangle(f, cv::Rect(5 + 3 * i, 10, 12, 30), cv::Scalar(250, 250, 250), cv::FILLED);
  return f;
}

TEST(VideoFiles, NotAVideoIsRefused) {
  test::TempDir dir;
  const std::string path = dir / "walk.mp4";
  test::WriteFile(path, "HIERARCHY\nROOT Hips\n");
  ExpectRefused([&] { VideoReader reader(path); }, {path, "expected a video file"});
  cv::imwrite(dir / "still.png", Frame(160, 120, 0));
  std::filesystem::rename(dir / "still.png", dir / "still.avi");
  try {  // one PNG under a video's name: FFmpeg may decode it as one frame; a bad file must not throw anything else
    VideoReader reader(dir / "still.avi");
    cv::Mat frame;
    while (reader.Read(frame)) EXPECT_EQ(frame.cols, 160);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("still.avi"), std::string::npos) << e.what();
  }
}

TEST(VideoFiles, ZeroFramesIsRefused) {
  test::TempDir dir;
  const std::string path = dir / "empty.avi";
  {
    VideoWriter writer(path, 25, {160, 120});
    writer.Close();
  }
  ExpectRefused([&] { VideoReader reader(path); }, {path, "frame 0", "no decodable frame"});
}

TEST(VideoFiles, TruncatedMidStreamIsReported) {
  test::TempDir dir;
  const std::string path = dir / "clip.avi";
  {
    VideoWriter writer(path, 25, {160, 120});
    for (int i = 0; i < 40; ++i) writer.Write(Frame(160, 120, i));
    writer.Close();
  }
  const std::string bytes = test::ReadFile(path);
  test::WriteFile(path, bytes.substr(0, bytes.size() / 2));
  VideoReader reader(path);
  cv::Mat frame;
  int frames = 0;
  while (reader.Read(frame)) ++frames;
  EXPECT_GT(frames, 5);
  EXPECT_LT(frames, 40);
  // The AVI header still says 40 frames: the reader knows the file ended early.
  EXPECT_TRUE(reader.EndedEarly()) << frames << " frames read";
}

// OpenCV 4.6's FFmpeg backend does not pass a changed frame size on: its scaler
// refuses the new size and the frame comes back at the first size. The reader's
// guarantee is what the tracker relies on: every frame it returns has the first
// frame's size (a backend that does deliver the new size gets an error naming the frame).
TEST(VideoFiles, AFrameSizeThatChangesKeepsTheFirstSize) {
  // Concatenated JPEGs are an MJPEG stream FFmpeg reads frame by frame; the third is larger.
  test::TempDir dir;
  const std::string path = dir / "clip.mjpeg";
  std::string stream;
  for (int i = 0; i < 4; ++i) {
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", i == 2 ? Frame(200, 150, i) : Frame(160, 120, i), jpeg);
    stream.append(jpeg.begin(), jpeg.end());
  }
  test::WriteFile(path, stream);
  int frames = 0;
  try {
    VideoReader reader(path);
    cv::Mat frame;
    while (reader.Read(frame)) {
      EXPECT_EQ(frame.size(), cv::Size(160, 120)) << "frame " << frames;
      ++frames;
    }
    EXPECT_EQ(frames, 4);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": frame 2: "), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------ checkerboard images

TEST(CheckerboardImages, NoneFoundAndAllRejectedNameEveryImage) {
  test::TempDir dir;
  cv::imwrite(dir / "blank.png", cv::Mat(120, 160, CV_8UC1, cv::Scalar(128)));
  test::WriteFile(dir / "corrupt.png", "\x89PNG not really");
  ExpectRefused([&] { calib::DetectBoards({dir / "blank.png", dir / "corrupt.png", dir / "gone.png"}, {9, 6}, 25); },
                {"no checkerboard with 9x6 inner corners in any of the 3 images",
                 dir / "blank.png" + ": no 9x6 inner-corner checkerboard found",
                 dir / "corrupt.png" + ": cannot read the image", dir / "gone.png" + ": file not found"});
  ExpectRefused([&] { calib::DetectBoards({}, {9, 6}, 25); }, {"no images given"});
}

}  // namespace
}  // namespace hdtrack
