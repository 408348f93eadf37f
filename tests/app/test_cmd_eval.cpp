#include <gtest/gtest.h>

#include <array>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/io/track_csv.h"
#include "test_support.h"

namespace hdtrack {
namespace {

std::vector<TrackRow> WalkRows(int frames) {
  const PoseSequence poses = SynthesizeWalk(GaitParams{}, frames, 30);
  std::vector<TrackRow> rows;
  for (int i = 0; i < frames; ++i) rows.push_back({i, i / 30.0, TrackStatus::Ok, 1.0, poses[i]});
  return rows;
}

TEST(EvalCommand, PrintsFiguresAsTextAndJsonAndWritesAPlot) {
  test::TempDir dir;
  const auto truth = WalkRows(30);
  auto estimate = truth;
  for (auto& row : estimate) *row.pose = row.pose->colwise() + Eigen::Vector3d(0, 0, 25);
  estimate[10] = {10, truth[10].time_s, TrackStatus::Lost, std::nullopt, std::nullopt};
  for (auto [name, rows] : std::initializer_list<std::pair<const char*, const std::vector<TrackRow>*>>{{"truth.csv", &truth}, {"track.csv", &estimate}}) {
    TrackCsvWriter writer(dir / name);
    for (const TrackRow& row : *rows) writer.Write(row);
    writer.Close();
  }
  const std::string args = "eval --truth " + (dir / "truth.csv") + " --estimate " + (dir / "track.csv");
  ASSERT_EQ(test::RunHdtrack(args + " --parallel side --plot " + (dir / "error.png"), dir / "text.log"), 0)
      << test::ReadFile(dir / "text.log");
  const std::string text = test::ReadFile(dir / "text.log");
  EXPECT_NE(text.find("29 of 30 = 96.7 %"), std::string::npos) << text;
  EXPECT_NE(text.find("absolute                 25.0"), std::string::npos) << text;
  EXPECT_NE(text.find("% of figure height"), std::string::npos) << text;
  const cv::Mat plot = cv::imread(dir / "error.png");
  ASSERT_FALSE(plot.empty());
  EXPECT_EQ(plot.cols, 1000);

  ASSERT_EQ(test::RunHdtrack(args + " --json", dir / "json.log"), 0);
  const auto json = nlohmann::json::parse(test::ReadFile(dir / "json.log"));
  EXPECT_NEAR(json["mpjpe_mm"]["mean"].get<double>(), 25.0, 1e-3);
  EXPECT_NEAR(json["mpjpe_pelvis_aligned_mm"]["mean"].get<double>(), 0.0, 1e-3);
  EXPECT_EQ(json["frames"]["tracked"].get<int>(), 29);
  EXPECT_EQ(json["per_frame"].size(), 30u);
  EXPECT_TRUE(json["per_frame"][10]["mpjpe_mm"].is_null());
  EXPECT_NEAR(json["parts"]["left_leg"]["mpjpe_mm"]["mean"].get<double>(), 25.0, 1e-3);
}

// Frames whose legs are exchanged (each leg's joints in the other's columns) are
// counted and marked per frame, in the text table and the JSON.
TEST(EvalCommand, MarksTheFramesWithTheLegsSwapped) {
  test::TempDir dir;
  const auto truth = WalkRows(20);
  auto estimate = truth;
  constexpr std::array<std::pair<Joint, Joint>, 4> kLegs = {{{Joint::LHip, Joint::RHip},
                                                            {Joint::LKnee, Joint::RKnee},
                                                            {Joint::LAnkle, Joint::RAnkle},
                                                            {Joint::LToe, Joint::RToe}}};
  for (int f = 5; f < 9; ++f)
    for (auto [left, right] : kLegs) estimate[f].pose->col(J(left)).swap(estimate[f].pose->col(J(right)));
  for (auto [name, rows] : std::initializer_list<std::pair<const char*, const std::vector<TrackRow>*>>{{"truth.csv", &truth}, {"track.csv", &estimate}}) {
    TrackCsvWriter writer(dir / name);
    for (const TrackRow& row : *rows) writer.Write(row);
    writer.Close();
  }
  const std::string args = "eval --truth " + (dir / "truth.csv") + " --estimate " + (dir / "track.csv");
  ASSERT_EQ(test::RunHdtrack(args + " --per-frame", dir / "text.log"), 0) << test::ReadFile(dir / "text.log");
  const std::string text = test::ReadFile(dir / "text.log");
  EXPECT_NE(text.find("legs swapped (left and right the wrong way round): 4 of 20 frames"), std::string::npos) << text;
  ASSERT_EQ(test::RunHdtrack(args + " --json", dir / "json.log"), 0);
  const auto json = nlohmann::json::parse(test::ReadFile(dir / "json.log"));
  ASSERT_EQ(json["per_frame"].size(), 20u);
  for (int f = 0; f < 20; ++f)
    EXPECT_EQ(json["per_frame"][f]["legs_swapped"].get<bool>(), f >= 5 && f < 9) << "frame " << f;
  int marked = 0;
  for (std::size_t at = text.find(" swap\n"); at != std::string::npos; at = text.find(" swap\n", at + 1)) ++marked;
  EXPECT_EQ(marked, 4) << text;
}

TEST(EvalCommand, BadTruthFileIsAnErrorNamingFileAndLine) {
  test::TempDir dir;
  std::ofstream(dir / "truth.csv") << TrackCsvHeader() << "\n0,0,ok,1,2\n";
  std::ofstream(dir / "track.csv") << TrackCsvHeader() << "\n";
  EXPECT_EQ(test::RunHdtrack("eval --truth " + (dir / "truth.csv") + " --estimate " + (dir / "track.csv"),
                             dir / "log"),
            1);
  EXPECT_NE(test::ReadFile(dir / "log").find("truth.csv:2:"), std::string::npos) << test::ReadFile(dir / "log");
}

}  // namespace
}  // namespace hdtrack
