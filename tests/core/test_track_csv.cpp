#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/tracking/track_smoother.h"
#include "test_support.h"

namespace hdtrack {
namespace {

namespace fs = std::filesystem;

Pose RampPose(double offset) {
  Pose pose;
  for (int j = 0; j < kNumJoints; ++j) pose.col(j) = Eigen::Vector3d(j * 10.5 + offset, -j * 3.25, 900 + j + offset);
  return pose;
}

// Expects ReadTrackCsv(path) to throw an Error whose message contains every fragment.
template <typename Reader>
void ExpectError(Reader reader, const std::string& path, std::initializer_list<std::string> fragments) {
  try {
    reader(path);
    FAIL() << "no error for " << path;
  } catch (const Error& e) {
    for (const std::string& fragment : fragments) EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message '" << e.what() << "' lacks '" << fragment << "'";
  }
}

TEST(TrackCsv, HeaderListsEveryJointInSkeletonOrder) {
  const std::string header = TrackCsvHeader();
  EXPECT_TRUE(header.starts_with("frame,time_s,status,fitness,pelvis_x,pelvis_y,pelvis_z,l_hip_x"));
  EXPECT_TRUE(header.ends_with("r_wrist_x,r_wrist_y,r_wrist_z"));
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 4 + 54 - 1);
  EXPECT_TRUE(LandmarksCsvHeader().starts_with("frame,pelvis_u,pelvis_v,l_hip_u"));
}

TEST(TrackCsv, RoundTripsEveryStatusAndEmptyEstimates) {
  test::TempDir dir;
  const std::string path = dir / "track.csv";
  std::vector<TrackRow> written;
  written.push_back({0, 0.0, TrackStatus::Ok, 0.75, RampPose(0)});
  written.push_back({1, 1 / 30.0, TrackStatus::Lost, std::nullopt, RampPose(1)});
  written.push_back({2, 2 / 30.0, TrackStatus::Lost, std::nullopt, std::nullopt});
  written.push_back({5, 5 / 30.0, TrackStatus::NoPerson, std::nullopt, std::nullopt});
  {
    TrackCsvWriter writer(path);
    for (const TrackRow& row : written) writer.Write(row);
    writer.Close();
  }
  EXPECT_FALSE(fs::exists(PartialPath(path)));
  const std::vector<TrackRow> read = ReadTrackCsv(path);
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].frame, written[i].frame);
    EXPECT_NEAR(read[i].time_s, written[i].time_s, 1e-6);
    EXPECT_EQ(read[i].status, written[i].status);
    EXPECT_EQ(read[i].fitness.has_value(), written[i].fitness.has_value());
    ASSERT_EQ(read[i].pose.has_value(), written[i].pose.has_value());
    if (read[i].pose) {
      EXPECT_LT((*read[i].pose - *written[i].pose).cwiseAbs().maxCoeff(), 5e-4);
    }
  }
  EXPECT_DOUBLE_EQ(*read[0].fitness, 0.75);
  // Empty coordinates are empty cells, not zeros.
  const std::string text = test::ReadFile(path);
  EXPECT_NE(text.find("5,0.166667,no_person,,,,"), std::string::npos) << text;
}

TEST(TrackCsv, EveryRowIsOnDiskAsSoonAsItIsWritten) {
  test::TempDir dir;
  const std::string path = dir / "track.csv";
  TrackCsvWriter writer(path);
  writer.Write({0, 0.0, TrackStatus::Ok, 0.5, RampPose(0)});
  writer.Write({1, 0.04, TrackStatus::Ok, 0.5, RampPose(2)});
  // Before Close: nothing at the final name, the partial file parses with both rows.
  EXPECT_FALSE(fs::exists(path));
  ASSERT_TRUE(fs::exists(PartialPath(path)));
  EXPECT_EQ(ReadTrackCsv(PartialPath(path)).size(), 2u);
  writer.Close();
  EXPECT_EQ(ReadTrackCsv(path).size(), 2u);
  writer.Close();  // idempotent
}

TEST(TrackCsv, WriterDestroyedWithoutCloseKeepsThePartialFile) {
  test::TempDir dir;
  const std::string path = dir / "track.csv";
  try {
    TrackCsvWriter writer(path);
    writer.Write({0, 0.0, TrackStatus::Ok, 0.5, RampPose(0)});
    writer.Write({1, 0.04, TrackStatus::NoPerson, std::nullopt, std::nullopt});
    throw std::runtime_error("a fault midway");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(path));
  const auto rows = ReadTrackCsv(PartialPath(path));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].status, TrackStatus::NoPerson);
}

TEST(TrackCsv, WriterRefusesFramesOutOfOrder) {
  test::TempDir dir;
  TrackCsvWriter writer(dir / "track.csv");
  writer.Write({3, 0.1, TrackStatus::Ok, 0.5, RampPose(0)});
  EXPECT_THROW(writer.Write({3, 0.1, TrackStatus::Ok, 0.5, RampPose(0)}), Error);
  writer.Close();
}

TEST(TrackCsv, SameRowsGiveIdenticalBytes) {
  test::TempDir dir;
  for (const char* name : {"a.csv", "b.csv"}) {
    TrackCsvWriter writer(dir / name);
    Pose pose = RampPose(0);
    pose(0, 3) = -0.0001;  // rounds to "-0.000": written as 0.000
    writer.Write({0, 0.0, TrackStatus::Ok, 0.123456789, pose});
    writer.Close();
  }
  EXPECT_EQ(test::ReadFile(dir / "a.csv"), test::ReadFile(dir / "b.csv"));
  EXPECT_EQ(test::ReadFile(dir / "a.csv").find("-0.000"), std::string::npos);
}

TEST(TrackCsv, ReaderErrorsNameFileLineAndWhatWasExpected) {
  test::TempDir dir;
  const std::string header = TrackCsvHeader() + "\n";
  std::string coords;
  for (int i = 0; i < 54; ++i) coords += ",1.5";
  std::string empty_coords(54, ',');

  const std::string bad_header = dir / "bad_header.csv";
  test::WriteFile(bad_header, "frame,time,status\n");
  ExpectError(ReadTrackCsv, bad_header, {bad_header + ":1:", "'time'", "'time_s'"});

  const std::string bad_count = dir / "bad_count.csv";
  test::WriteFile(bad_count, header + "0,0,ok,1" + coords + "\n1,0.1,ok,1,2,3\n");
  ExpectError(ReadTrackCsv, bad_count, {bad_count + ":3:", "6 columns", "expected 58"});

  const std::string bad_number = dir / "bad_number.csv";
  test::WriteFile(bad_number, header + "0,0,ok,1" + coords.substr(0, coords.size() - 3) + "abc\n");
  ExpectError(ReadTrackCsv, bad_number, {":2:", "r_wrist_z", "expected a number", "'abc'"});

  const std::string bad_status = dir / "bad_status.csv";
  test::WriteFile(bad_status, header + "0,0,fine,1" + coords + "\n");
  ExpectError(ReadTrackCsv, bad_status, {":2:", "ok, lost or no_person", "'fine'"});

  const std::string half_empty = dir / "half_empty.csv";
  test::WriteFile(half_empty, header + "0,0,lost," + coords.substr(0, 30) + std::string(46, ',') + "\n");
  ExpectError(ReadTrackCsv, half_empty, {":2:", "coordinates are empty"});

  const std::string ok_without = dir / "ok_without.csv";
  test::WriteFile(ok_without, header + "0,0,ok," + empty_coords + "\n");
  ExpectError(ReadTrackCsv, ok_without, {":2:", "ok row without coordinates"});

  const std::string no_person_with = dir / "no_person_with.csv";
  test::WriteFile(no_person_with, header + "0,0,no_person," + coords + "\n");
  ExpectError(ReadTrackCsv, no_person_with, {":2:", "no_person row has coordinates"});

  const std::string decreasing = dir / "decreasing.csv";
  test::WriteFile(decreasing, header + "4,0,no_person," + empty_coords + "\n\n2,0,no_person," + empty_coords + "\n");
  ExpectError(ReadTrackCsv, decreasing, {":4:", "frame 2 does not follow frame 4"});

  ExpectError(ReadTrackCsv, dir / "missing.csv", {"missing.csv", "not found"});
}

TEST(TrackCsv, ReaderAcceptsCrlfAndBom) {
  test::TempDir dir;
  const std::string path = dir / "windows.csv";
  std::string coords;
  for (int i = 0; i < 54; ++i) coords += ",2";
  test::WriteFile(path, "\xEF\xBB\xBF" + TrackCsvHeader() + "\r\n0,0,ok,0.5" + coords + "\r\n");
  const auto rows = ReadTrackCsv(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_DOUBLE_EQ((*rows[0].pose)(2, 17), 2.0);
}

TEST(LandmarksCsv, RoundTripsWithMissingLandmarks) {
  test::TempDir dir;
  const std::string path = dir / "lm.csv";
  LandmarkRow a, b;
  a.frame = 0;
  b.frame = 1;
  for (int j = 0; j < kNumJoints; ++j) {
    a.uv.col(j) = Eigen::Vector2d(100 + j, 200.25 - j);
    if (j % 3 != 0) b.uv.col(j) = Eigen::Vector2d(50 + j, 60 + j);
  }
  {
    LandmarksCsvWriter writer(path);
    writer.Write(a);
    writer.Write(b);
    writer.Close();
  }
  const auto rows = ReadLandmarksCsv(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows[0].uv.isApprox(a.uv));
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(rows[1].Has(j), j % 3 != 0) << j;
    if (j % 3 != 0) {
      EXPECT_TRUE(rows[1].uv.col(j).isApprox(b.uv.col(j)));
    }
  }
}

TEST(LandmarksCsv, ReaderTakesASubsetOfJointsInAnyOrder) {
  test::TempDir dir;
  const std::string path = dir / "right_side.csv";
  test::WriteFile(path, "frame,r_knee_u,r_knee_v,head_u,head_v\n0,10,20,30,40\n1,11,21,,\n");
  const auto rows = ReadLandmarksCsv(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[0].uv(1, J(Joint::RKnee)), 20);
  EXPECT_DOUBLE_EQ(rows[0].uv(0, J(Joint::Head)), 30);
  EXPECT_FALSE(rows[0].Has(J(Joint::Pelvis)));
  EXPECT_FALSE(rows[1].Has(J(Joint::Head)));
}

TEST(LandmarksCsv, ReaderErrorsNameFileLineAndWhatWasExpected) {
  test::TempDir dir;
  const std::string unknown = dir / "unknown.csv";
  test::WriteFile(unknown, "frame,nose_u,nose_v\n0,1,2\n");
  ExpectError(ReadLandmarksCsv, unknown, {unknown + ":1:", "unknown joint 'nose'"});

  const std::string unpaired = dir / "unpaired.csv";
  test::WriteFile(unpaired, "frame,head_u,neck_v\n0,1,2\n");
  ExpectError(ReadLandmarksCsv, unpaired, {":1:", "expected a pair"});

  const std::string twice = dir / "twice.csv";
  test::WriteFile(twice, "frame,head_u,head_v,head_u,head_v\n");
  ExpectError(ReadLandmarksCsv, twice, {":1:", "appears twice"});

  const std::string half = dir / "half.csv";
  test::WriteFile(half, "frame,head_u,head_v\n0,1,\n");
  ExpectError(ReadLandmarksCsv, half, {":2:", "'head'", "both or neither"});

  const std::string bad = dir / "bad.csv";
  test::WriteFile(bad, "frame,head_u,head_v\n0,1,2\nx,1,2\n");
  ExpectError(ReadLandmarksCsv, bad, {":3:", "frame index"});
}

}  // namespace
}  // namespace hdtrack

namespace hdtrack {
namespace {

TrackRow SmootherRow(long frame, TrackStatus status, std::optional<Pose> pose) {
  return {frame, frame / 30.0, status, 0.9, std::move(pose)};
}

TEST(TrackSmoother, RemovesAZigzagKeepsALineAndComesOutOneFrameLate) {
  TrackSmoother smoother(1);
  const Pose base = Pose::Constant(100), step = Pose::Constant(10);
  std::vector<TrackRow> out;
  for (long f = 0; f < 8; ++f) {
    // A line plus a +-5 mm zigzag, the kind of jitter the smoother is for.
    const Pose pose = base + f * step + Pose::Constant(f % 2 == 0 ? 5.0 : -5.0);
    const auto ready = smoother.Push(SmootherRow(f, TrackStatus::Ok, pose));
    EXPECT_EQ(ready.has_value(), f >= 1) << f;
    if (ready) {
      EXPECT_EQ(ready->frame, f - 1);
      out.push_back(*ready);
    }
  }
  for (const TrackRow& row : smoother.Flush()) out.push_back(row);
  ASSERT_EQ(out.size(), 8u);
  for (long f = 1; f < 7; ++f)  // (p - 1 + 2 p + p + 1) / 4: the line exactly, no zigzag
    EXPECT_TRUE(out[f].pose->isApprox(base + f * step, 1e-12)) << f << "\n" << *out[f].pose;
  // The ends use the neighbour they have: (2 p0 + p1) / 3.
  const Pose first = (2 * (base + Pose::Constant(5)) + (base + step - Pose::Constant(5))) / 3;
  EXPECT_TRUE(out[0].pose->isApprox(first, 1e-12));
}

TEST(TrackSmoother, NeverMixesAcrossLostOrNoPersonRows) {
  TrackSmoother smoother(2);
  std::vector<TrackRow> in = {
      SmootherRow(0, TrackStatus::Ok, Pose::Constant(0)),      SmootherRow(1, TrackStatus::Ok, Pose::Constant(4)),
      SmootherRow(2, TrackStatus::Lost, Pose::Constant(1000)), SmootherRow(3, TrackStatus::Ok, Pose::Constant(8)),
      SmootherRow(4, TrackStatus::NoPerson, std::nullopt),     SmootherRow(6, TrackStatus::Ok, Pose::Constant(16)),
      SmootherRow(7, TrackStatus::Ok, Pose::Constant(16)),
  };
  std::vector<TrackRow> out;
  for (const TrackRow& row : in)
    if (const auto ready = smoother.Push(row)) out.push_back(*ready);
  for (const TrackRow& row : smoother.Flush()) out.push_back(row);
  ASSERT_EQ(out.size(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].frame, in[i].frame);
    EXPECT_EQ(out[i].status, in[i].status);
  }
  // Frame 0 sees only frame 1 (frame 2 is lost): (6 * 0 + 4 * 4) / 10.
  EXPECT_DOUBLE_EQ((*out[0].pose)(0, 0), 1.6);
  EXPECT_DOUBLE_EQ((*out[1].pose)(0, 0), (4 * 0 + 6 * 4) / 10.0);
  EXPECT_DOUBLE_EQ((*out[2].pose)(0, 0), 1000);  // lost rows pass unchanged
  EXPECT_DOUBLE_EQ((*out[3].pose)(0, 0), 8);     // alone between a lost and a no_person row
  EXPECT_FALSE(out[4].pose.has_value());
  EXPECT_DOUBLE_EQ((*out[5].pose)(0, 0), 16);    // frame 5 is missing: 6 and 7 join, 3 does not
  TrackSmoother ordered(1);
  ordered.Push(SmootherRow(7, TrackStatus::Ok, Pose::Zero()));
  EXPECT_THROW(ordered.Push(SmootherRow(7, TrackStatus::Ok, Pose::Zero())), Error) << "frames must increase";
}

TEST(TrackSmoother, LagZeroPassesRowsThrough) {
  TrackSmoother smoother(0);
  const auto ready = smoother.Push(SmootherRow(3, TrackStatus::Ok, Pose::Constant(7)));
  ASSERT_TRUE(ready.has_value());
  EXPECT_EQ(*ready->pose, Pose::Constant(7));
  EXPECT_TRUE(smoother.Flush().empty());
}

}  // namespace
}  // namespace hdtrack
