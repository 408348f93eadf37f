// The files gait labs read: the OpenSim marker file (TRC, Pose2Sim's layout) and
// the sagittal joint angles (core/tracking/joint_angles.h), through the library and through
// `hdtrack track --trc --angles --angles-plot`, `hdtrack eval --truth-angles`.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "hdtrack/core/io/bvh_export.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/tracking/joint_angles.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/body/projection.h"
#include "hdtrack/core/io/trc_export.h"
#include "test_support.h"

namespace hdtrack {
namespace {

constexpr double kDegPerRad = 180 / M_PI;

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

size_t Count(const std::string& text, char c) { return std::count(text.begin(), text.end(), c); }

std::vector<TrackRow> WalkRows(const PoseSequence& walk, double fps) {
  std::vector<TrackRow> rows;
  for (long f = 0; f < static_cast<long>(walk.size()); ++f) rows.push_back({f, f / fps, TrackStatus::Ok, 1.0, walk[f]});
  return rows;
}

TEST(Trc, ReadsPose2SimsOwnFile) {
  HDTRACK_REQUIRE_DATA("formats/trc/pose2sim-example.trc");
  const TrcFile trc = ReadTrc((test::SharedData() / "formats/trc/pose2sim-example.trc").string());
  EXPECT_EQ(trc.data_rate, 60);
  EXPECT_EQ(trc.units, "m");
  EXPECT_EQ(trc.markers.size(), 21u);
  EXPECT_EQ(trc.markers.front(), "RHip");
  ASSERT_EQ(trc.rows.size(), 100u);
  EXPECT_NEAR(trc.rows[0].xyz(1, 0), 0.9015045550714222, 1e-12);  // RHip Y of frame 1
}

TEST(Trc, WritesPose2SimsLayoutWithTheTrackInMetresYUp) {
  test::TempDir dir;
  const PoseSequence walk = SynthesizeWalk(RandomGait(7), 40, 30);
  std::vector<TrackRow> rows = WalkRows(walk, 30);
  rows[5].status = TrackStatus::NoPerson;
  rows[5].pose.reset();
  rows[5].fitness.reset();
  const std::string path = dir / "walk.trc";
  TrcWriter writer(path, 30);
  for (const TrackRow& row : rows) writer.Write(row);
  writer.Close();

  // The header lines as Pose2Sim writes them (tabs, the empty cells after each marker name).
  const std::vector<std::string> lines = Lines(path);
  ASSERT_EQ(lines.size(), 5 + rows.size());
  EXPECT_EQ(lines[0], "PathFileType\t4\t(X/Y/Z)\twalk.trc");
  EXPECT_EQ(lines[1], "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames");
  EXPECT_EQ(lines[2], "30\t30\t40\t18\tm\t30\t1\t40");
  EXPECT_TRUE(lines[3].starts_with("Frame#\tTime\tHip\t\t\tLHip\t\t\tLKnee")) << lines[3];
  EXPECT_TRUE(lines[3].ends_with("RWrist\t\t")) << lines[3];
  EXPECT_TRUE(lines[4].starts_with("\t\tX1\tY1\tZ1\tX2")) << lines[4];
  EXPECT_TRUE(lines[4].ends_with("X18\tY18\tZ18")) << lines[4];
  for (size_t i = 3; i < lines.size(); ++i) EXPECT_EQ(Count(lines[i], '\t'), 1 + 3u * kNumJoints) << "line " << i + 1;

  const TrcFile trc = ReadTrc(path);
  EXPECT_EQ(trc.data_rate, 30);
  EXPECT_EQ(trc.camera_rate, 30);
  EXPECT_EQ(trc.num_frames, 40);
  EXPECT_EQ(trc.units, "m");
  ASSERT_EQ(trc.markers.size(), static_cast<size_t>(kNumJoints));
  EXPECT_EQ(trc.markers[J(Joint::RKnee)], "RKnee");
  ASSERT_EQ(trc.rows.size(), rows.size());
  for (size_t f = 0; f < rows.size(); ++f) {
    EXPECT_EQ(trc.rows[f].frame, static_cast<long>(f) + 1);
    EXPECT_NEAR(trc.rows[f].time_s, f / 30.0, 1e-6);
    if (!rows[f].pose) {
      EXPECT_TRUE(trc.rows[f].xyz.array().isNaN().all()) << "frame " << f;
      continue;
    }
    const Pose& p = *rows[f].pose;
    for (int j = 0; j < kNumJoints; ++j) {
      // X = world x, Y = world z (up), Z = -world y; mm -> m.
      EXPECT_NEAR(trc.rows[f].xyz(0, j), p(0, j) / 1000, 1e-6);
      EXPECT_NEAR(trc.rows[f].xyz(1, j), p(2, j) / 1000, 1e-6);
      EXPECT_NEAR(trc.rows[f].xyz(2, j), -p(1, j) / 1000, 1e-6);
    }
    // Y is up: the head above the neck above the pelvis above the ankles, all in metres.
    const auto y = trc.rows[f].xyz.row(1);
    EXPECT_GT(y(J(Joint::Head)), y(J(Joint::Neck)));
    EXPECT_GT(y(J(Joint::Neck)), y(J(Joint::Pelvis)));
    EXPECT_GT(y(J(Joint::Pelvis)), std::max(y(J(Joint::LAnkle)), y(J(Joint::RAnkle))));
    EXPECT_GT(y(J(Joint::Head)), 1.2);
    EXPECT_LT(y(J(Joint::Head)), 2.2);
  }
}

TEST(Trc, BadFileIsAnErrorNamingTheLine) {
  test::TempDir dir;
  const std::string path = dir / "bad.trc";
  TrcWriter writer(path, 30);
  for (const TrackRow& row : WalkRows(SynthesizeWalk(RandomGait(3), 3, 30), 30)) writer.Write(row);
  writer.Close();
  std::vector<std::string> lines = Lines(path);
  lines[6] += "\t0.5";  // a cell too many on the second data row
  std::ofstream out(path);
  for (const std::string& line : lines) out << line << "\n";
  out.close();
  try {
    ReadTrc(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":7:"), std::string::npos) << e.what();
  }
}

// The angle code on a procedural walker against the angles that drive it (gait.h):
// the generator builds the thigh at `hip` from straight down and the shank at
// hip - knee in the body's x-z plane, the flat foot from the ankle 0.13 x stature
// forward and 0.039 x stature down, rolled by `foot`; the trunk leans by torso_lean
// about the body origin, with the neck 0.32 x stature above it and the pelvis 0.02 x
// stature below. The angle code takes the sagittal plane from the hip line, which
// the generator turns by up to 4 degrees of pelvis yaw while the legs stay in the
// x-z plane: projecting a segment at angle a on a plane turned by 4 degrees gives
// atan(cos 4deg tan a), within (1 - cos 4deg) / 2 rad = 0.07 degrees of a, twice that
// for the knee (two segments), and the foot's 0.01 x stature sideways offset adds up to
// sin 4deg x 0.01 / 0.136 rad = 0.3 degrees. Bound: 0.5 degrees (measured largest
// differences: ankle 0.19, knee 0.09, hip 0.04, trunk 0.01).
struct ExpectedAngles {
  GaitAngles deg;
};
ExpectedAngles ExpectedWalkAngles(const GaitParams& g, double t) {
  const double lean = std::atan2(0.32 * std::sin(g.torso_lean_deg / kDegPerRad), 0.32 * std::cos(g.torso_lean_deg / kDegPerRad) + 0.02);
  const double foot_rest = std::atan2(-0.039, 0.13);
  ExpectedAngles e;
  e.deg[static_cast<int>(GaitAngle::TrunkLean)] = lean * kDegPerRad;
  for (bool left : {true, false}) {
    const WalkLegAngles a = WalkLegAnglesAt(g, t, left);
    const int first = static_cast<int>(left ? GaitAngle::LHipFlexion : GaitAngle::RHipFlexion);
    e.deg[first] = (a.hip + lean) * kDegPerRad;
    e.deg[first + 1] = a.knee * kDegPerRad;
    e.deg[first + 2] = (foot_rest + a.foot - (a.hip - a.knee)) * kDegPerRad;
  }
  return e;
}

void ExpectAnglesNear(const GaitAngles& actual, const GaitAngles& expected, const std::string& where) {
  for (int a = 0; a < kNumGaitAngles; ++a) EXPECT_NEAR(actual[a], expected[a], 0.5) << GaitAngleName(a) << " " << where;
}

TEST(GaitAngles, MatchTheAnglesDrivingAProceduralWalker) {
  for (std::uint64_t seed : {1, 2, 3}) {
    GaitParams gait = RandomGait(seed);
    gait.heading_rad = 0.3 * static_cast<double>(seed);  // any walking direction
    for (int f = 0; f < 60; f += 3) {
      const double t = f / 30.0;
      ExpectAnglesNear(ComputeGaitAngles(WalkPose(gait, t)), ExpectedWalkAngles(gait, t).deg,
                       "seed " + std::to_string(seed) + " frame " + std::to_string(f));
    }
  }
}

TEST(GaitAngles, SignsFollowTheHeaderDefinitions) {
  // A hand-built pose facing +x (left = +y): thigh 30 deg forward, shank straight down,
  // foot horizontal forward, trunk upright.
  Pose p = Pose::Zero();
  p.col(J(Joint::LHip)) = Eigen::Vector3d(0, 100, 900);
  p.col(J(Joint::RHip)) = Eigen::Vector3d(0, -100, 900);
  p.col(J(Joint::Pelvis)) = Eigen::Vector3d(0, 0, 900);
  p.col(J(Joint::Neck)) = Eigen::Vector3d(0, 0, 1400);
  for (int side : {0, 1}) {
    const int hip = side ? J(Joint::RHip) : J(Joint::LHip);
    p.col(hip + 1) = p.col(hip) + 400 * Eigen::Vector3d(std::sin(30 / kDegPerRad), 0, -std::cos(30 / kDegPerRad));
    p.col(hip + 2) = p.col(hip + 1) + Eigen::Vector3d(0, 0, -400);
    p.col(hip + 3) = p.col(hip + 2) + Eigen::Vector3d(150, 0, 0);
  }
  GaitAngles a = ComputeGaitAngles(p);
  EXPECT_NEAR(a[static_cast<int>(GaitAngle::LHipFlexion)], 30, 1e-9);
  EXPECT_NEAR(a[static_cast<int>(GaitAngle::RKneeFlexion)], 30, 1e-9);
  EXPECT_NEAR(a[static_cast<int>(GaitAngle::LAnkleDorsiflexion)], 0, 1e-9);
  EXPECT_NEAR(a[static_cast<int>(GaitAngle::TrunkLean)], 0, 1e-9);
  // Lean the trunk forward 10 degrees: +10 lean, and the hip flexion grows by as much.
  p.col(J(Joint::Neck)) = p.col(J(Joint::Pelvis)) + 500 * Eigen::Vector3d(std::sin(10 / kDegPerRad), 0, std::cos(10 / kDegPerRad));
  // Toes up 20 degrees: dorsiflexion +20.
  p.col(J(Joint::LToe)) = p.col(J(Joint::LAnkle)) + 150 * Eigen::Vector3d(std::cos(20 / kDegPerRad), 0, std::sin(20 / kDegPerRad));
  a = ComputeGaitAngles(p);
  EXPECT_NEAR(a[static_cast<int>(GaitAngle::TrunkLean)], 10, 1e-9);
  EXPECT_NEAR(a[static_cast<int>(GaitAngle::RHipFlexion)], 40, 1e-9);
  EXPECT_NEAR(a[static_cast<int>(GaitAngle::LAnkleDorsiflexion)], 20, 1e-9);
  // Turned to face -x: the same angles (forward comes from the hips, not the world).
  Pose turned = p;
  turned.row(0) *= -1;
  turned.row(1) *= -1;
  const GaitAngles b = ComputeGaitAngles(turned);
  for (int k = 0; k < kNumGaitAngles; ++k) EXPECT_NEAR(b[k], a[k], 1e-9) << GaitAngleName(k);
}

// hdtrack synth's truth of a walker written as BVH (as `hdtrack demo` writes them),
// through `hdtrack eval --truth-angles`: the angles match the ones driving the walker
// within the bound above plus the BVH round trip (joint rotations written with 6
// decimals, positions re-derived by forward kinematics: well under 0.01 degrees).
TEST(GaitAngles, OfASynthWalkTruthMatchTheWalkersOwnAngles) {
  test::TempDir dir;
  GaitParams gait = RandomGait(11);
  gait.start_x_mm = -1200;
  const int frames = 45;
  WriteBvh(dir / "walk.bvh", SynthesizeWalk(gait, frames, 30), 30);
  ASSERT_EQ(test::RunHdtrack("synth --mocap " + (dir / "walk.bvh") + " --view side --size 160x120 --antialias 1 --out " +
                                 (dir / "walk.mp4") + " --truth " + (dir / "truth.csv"),
                             dir / "synth.log"),
            0);
  ASSERT_EQ(test::RunHdtrack("eval --truth " + (dir / "truth.csv") + " --estimate " + (dir / "truth.csv") +
                                 " --truth-angles " + (dir / "angles.csv"),
                             dir / "eval.log"),
            0);
  const std::vector<GaitAnglesRow> rows = ReadGaitAnglesCsv(dir / "angles.csv");
  ASSERT_EQ(rows.size(), static_cast<size_t>(frames));
  for (const GaitAnglesRow& row : rows)
    ExpectAnglesNear(row.angles, ExpectedWalkAngles(gait, row.time_s).deg, "frame " + std::to_string(row.frame));
}

}  // namespace
}  // namespace hdtrack
