// hdtrack track through the binary: 2D-landmark mode (no renderer needed), the
// same seed giving the same bytes, and a run stopped by SIGINT keeping its rows.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/tracking/joint_angles.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/body/projection.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/trc_export.h"
#include "test_support.h"

namespace hdtrack {
namespace {

// A model of procedural walkers saved to `path`.
void SaveProceduralModel(const std::string& path) {
  std::vector<TrainingClip> clips;
  for (int person = 0; person < 5; ++person)
    clips.push_back({"walker " + std::to_string(person), NormalisePoses(SynthesizeWalk(RandomGait(200 + person), 70, 30))});
  ModelOptions options;
  options.clusters = 10;
  SaveModel(HierarchicalModel::Train(clips, options), path);
}

// Parallel side view landmarks and truth of a procedural walker; returns px per mm.
double WriteSideLandmarks(const PoseSequence& walk, const std::string& landmarks_path, const std::string& truth_path) {
  const double px_per_mm = 0.1;
  const ImageProjection side = ImageProjection::Parallel(ParallelView::Side, px_per_mm, {100, 400});
  LandmarksCsvWriter landmarks(landmarks_path);
  TrackCsvWriter truth(truth_path);
  for (long f = 0; f < static_cast<long>(walk.size()); ++f) {
    LandmarkRow row;
    row.frame = f;
    side.ProjectPose(walk[f], row.uv);
    landmarks.Write(row);
    truth.Write({f, f / 30.0, TrackStatus::Ok, 1.0, walk[f]});
  }
  landmarks.Close();
  truth.Close();
  return px_per_mm;
}

class TrackCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    SaveProceduralModel(dir_ / "model.hdm");
    gait_ = RandomGait(42);
    walk_ = SynthesizeWalk(gait_, 60, 30);
    px_per_mm_ = WriteSideLandmarks(walk_, dir_ / "lm.csv", dir_ / "truth.csv");
  }
  std::string LandmarkArgs(const std::string& out, int particles = 100) const {
    return "track --model " + (dir_ / "model.hdm") + " --landmarks " + (dir_ / "lm.csv") +
           " --parallel side --px-per-mm " + std::to_string(px_per_mm_) + " --origin-px 100,400 --stature-mm " +
           std::to_string(gait_.stature_mm) + " --particles " + std::to_string(particles) + " --out " + out;
  }
  test::TempDir dir_;
  GaitParams gait_;
  PoseSequence walk_;
  double px_per_mm_ = 0;
};

TEST_F(TrackCommand, LandmarkModeTracksAndEvalReportsTheError) {
  const std::string out = dir_ / "track.csv";
  ASSERT_EQ(test::RunHdtrack(LandmarkArgs(out) + " --bvh " + (dir_ / "track.bvh"), dir_ / "log"), 0)
      << test::ReadFile(dir_ / "log");
  const auto rows = ReadTrackCsv(out);
  ASSERT_EQ(rows.size(), walk_.size());
  for (const TrackRow& row : rows) EXPECT_EQ(row.status, TrackStatus::Ok) << row.frame;
  EXPECT_FALSE(std::filesystem::exists(PartialPath(out)));
  // The BVH export loads back with one frame per row.
  EXPECT_EQ(LoadBvhClip(dir_ / "track.bvh").poses.size(), walk_.size());

  ASSERT_EQ(test::RunHdtrack("eval --truth " + (dir_ / "truth.csv") + " --estimate " + out +
                                 " --parallel side --figure-px 160 --json",
                             dir_ / "eval.json"),
            0);
  const std::string json = test::ReadFile(dir_ / "eval.json");
  const auto at = json.find("\"percent_of_figure_height\"");
  ASSERT_NE(at, std::string::npos) << json;
  const double percent = std::stod(json.substr(json.find(':', at) + 1));
  EXPECT_LT(percent, 2.5);
}

TEST_F(TrackCommand, SameSeedGivesAnIdenticalCsv) {
  ASSERT_EQ(test::RunHdtrack(LandmarkArgs(dir_ / "a.csv", 60) + " --seed 3"), 0);
  ASSERT_EQ(test::RunHdtrack(LandmarkArgs(dir_ / "b.csv", 60) + " --seed 3"), 0);
  ASSERT_EQ(test::RunHdtrack(LandmarkArgs(dir_ / "c.csv", 60) + " --seed 4"), 0);
  EXPECT_EQ(test::ReadFile(dir_ / "a.csv"), test::ReadFile(dir_ / "b.csv"));
  EXPECT_NE(test::ReadFile(dir_ / "a.csv"), test::ReadFile(dir_ / "c.csv"));
}

TEST_F(TrackCommand, SigintMidwayKeepsAParseableRowForEveryFinishedFrame) {
  // A long landmark file (the walk repeated) so the run is still going when interrupted.
  const PoseSequence long_walk = SynthesizeWalk(gait_, 6000, 30);
  WriteSideLandmarks(long_walk, dir_ / "lm.csv", dir_ / "truth.csv");
  const std::string out = dir_ / "track.csv";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string command = std::string(HDTRACK_BINARY) + " " + LandmarkArgs(out, 250) + " > " +
                                (dir_ / "log") + " 2>&1";
    execl("/bin/sh", "sh", "-c", ("exec " + command).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until some rows are on disk, then interrupt.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (std::filesystem::exists(PartialPath(out)) && std::filesystem::file_size(PartialPath(out)) > 20000) break;
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << test::ReadFile(dir_ / "log");
  EXPECT_EQ(WEXITSTATUS(status), 130) << test::ReadFile(dir_ / "log");
  EXPECT_NE(test::ReadFile(dir_ / "log").find("interrupted"), std::string::npos) << test::ReadFile(dir_ / "log");
  // Every finished frame, in order, under the final name.
  const auto rows = ReadTrackCsv(out);
  ASSERT_GT(rows.size(), 10u);
  EXPECT_LT(rows.size(), long_walk.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].frame, static_cast<long>(i));
    EXPECT_TRUE(rows[i].pose.has_value());
  }
  EXPECT_FALSE(std::filesystem::exists(PartialPath(out)));
}

TEST_F(TrackCommand, BadInputIsAnErrorNamingTheProblem) {
  EXPECT_EQ(test::RunHdtrack("track --model " + (dir_ / "model.hdm") + " --landmarks " + (dir_ / "lm.csv") +
                                 " --parallel side --out " + (dir_ / "x.csv"),
                             dir_ / "log"),
            1);
  EXPECT_NE(test::ReadFile(dir_ / "log").find("--px-per-mm"), std::string::npos) << test::ReadFile(dir_ / "log");
  std::ofstream(dir_ / "bad.hdm") << "not a model";
  EXPECT_EQ(test::RunHdtrack("track --model " + (dir_ / "bad.hdm") + " --landmarks " + (dir_ / "lm.csv") +
                                 " --parallel side --px-per-mm 0.1 --out " + (dir_ / "x.csv"),
                             dir_ / "log"),
            1);
  EXPECT_NE(test::ReadFile(dir_ / "log").find("bad.hdm"), std::string::npos) << test::ReadFile(dir_ / "log");
}

// The gait-lab files beside the track: the TRC's markers are the track's joints (m, Y
// up), the angles CSV the angles of its rows, and eval's angle errors those of the
// two angle sets. From exact side-view landmarks the tracked angles stay near the
// truth's: measured mean absolute errors 1.2 (trunk) to 4.8 (ankle) degrees; bound 8.
TEST_F(TrackCommand, WritesTheTrcAndTheJointAnglesOfTheTrack) {
  const std::string out = dir_ / "track.csv", trc_path = dir_ / "track.trc", angles_path = dir_ / "angles.csv";
  ASSERT_EQ(test::RunHdtrack(LandmarkArgs(out) + " --trc " + trc_path + " --angles " + angles_path +
                                 " --angles-plot " + (dir_ / "angles.png"),
                             dir_ / "log"),
            0)
      << test::ReadFile(dir_ / "log");
  const auto rows = ReadTrackCsv(out);
  const TrcFile trc = ReadTrc(trc_path);
  EXPECT_EQ(trc.units, "m");
  EXPECT_EQ(trc.data_rate, 30);
  EXPECT_EQ(trc.markers.size(), static_cast<size_t>(kNumJoints));
  ASSERT_EQ(trc.rows.size(), rows.size());
  const auto angle_rows = ReadGaitAnglesCsv(angles_path);
  ASSERT_EQ(angle_rows.size(), rows.size());
  for (size_t f = 0; f < rows.size(); ++f) {
    ASSERT_TRUE(rows[f].pose) << f;
    EXPECT_EQ(trc.rows[f].frame, rows[f].frame + 1);
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_LT((trc.rows[f].xyz.col(j) - WorldMmToTrc(rows[f].pose->col(j))).cwiseAbs().maxCoeff(), 1.5e-6);
    const GaitAngles expected = ComputeGaitAngles(*rows[f].pose);
    EXPECT_EQ(angle_rows[f].frame, rows[f].frame);
    for (int a = 0; a < kNumGaitAngles; ++a) EXPECT_NEAR(angle_rows[f].angles[a], expected[a], 2e-3) << f;
  }
  EXPECT_FALSE(cv::imread(dir_ / "angles.png").empty());

  ASSERT_EQ(test::RunHdtrack("eval --truth " + (dir_ / "truth.csv") + " --estimate " + out + " --json",
                             dir_ / "eval.json"),
            0);
  const auto json = nlohmann::json::parse(test::ReadFile(dir_ / "eval.json"));
  const auto& errors = json.at("gait_angles_mean_abs_error_deg");
  EXPECT_EQ(errors.at("frames").get<long>(), static_cast<long>(rows.size()));
  const auto truth = ReadTrackCsv(dir_ / "truth.csv");
  for (int a = 0; a < kNumGaitAngles; ++a) {
    double sum = 0;
    for (size_t f = 0; f < rows.size(); ++f)
      sum += std::abs(ComputeGaitAngles(*truth[f].pose)[a] - ComputeGaitAngles(*rows[f].pose)[a]);
    const double mean = sum / rows.size();
    EXPECT_NEAR(errors.at(std::string(GaitAngleName(a))).get<double>(), mean, 1e-6) << GaitAngleName(a);
    EXPECT_LT(mean, 8.0) << GaitAngleName(a);
  }
}

}  // namespace
}  // namespace hdtrack
