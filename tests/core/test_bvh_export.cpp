// core/bvh_export: fitted canonical skeleton, written and read back with our own
// reader and forward kinematics.
#include "hdtrack/core/io/bvh_export.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

namespace hdtrack {
namespace {

using test::SharedData;
using test::TempDir;

std::string BandaiWalkFile() {
  return (SharedData() / "mocap/bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh").string();
}

struct Errors { double max_mm = 0, mean_mm = 0; };

Errors CompareClips(const PoseSequence& a, const PoseSequence& b) {
  Errors errors;
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < std::min(a.size(), b.size()); ++f)
    for (int j = 0; j < kNumJoints; ++j) {
      const double e = (a[f].col(j) - b[f].col(j)).norm();
      errors.max_mm = std::max(errors.max_mm, e);
      sum += e;
      ++count;
    }
  errors.mean_mm = count ? sum / static_cast<double>(count) : 0;
  return errors;
}

void ExpectRoundTrip(const MocapClip& clip, double max_mm, double mean_mm) {
  TempDir dir;
  const std::string path = dir / "track.bvh";
  WriteBvh(path, clip.poses, clip.fps);
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  const std::string text = test::ReadFile(path);
  EXPECT_NE(text.find("Frames: " + std::to_string(clip.poses.size()) + "\n"), std::string::npos);
  const Bvh bvh = ParseBvh(path);
  EXPECT_EQ(bvh.num_frames, static_cast<int>(clip.poses.size()));
  EXPECT_NEAR(bvh.frame_time, 1.0 / clip.fps, 1e-9);
  EXPECT_EQ(bvh.num_channels, 6 + 3 * 20);

  const MocapClip back = LoadBvhClip(path);
  EXPECT_EQ(back.convention, "hdtrack");
  EXPECT_EQ(back.unit, "cm");
  EXPECT_DOUBLE_EQ(back.fps, clip.fps);
  EXPECT_NEAR(back.stature_mm, clip.stature_mm, 0.01 * clip.stature_mm);
  ASSERT_EQ(back.poses.size(), clip.poses.size());
  const Errors errors = CompareClips(clip.poses, back.poses);
  std::cout << "  " << clip.source << ": landmark error after export max " << errors.max_mm << " mm, mean "
            << errors.mean_mm << " mm\n";
  EXPECT_LT(errors.max_mm, max_mm);
  EXPECT_LT(errors.mean_mm, mean_mm);
}

TEST(BvhExport, BandaiWalkRoundTripsWithinAFewMillimetres) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  ExpectRoundTrip(LoadBvhClip(BandaiWalkFile()), 10.0, 2.0);
}

TEST(BvhExport, CmuWalkRoundTripsWithinAFewMillimetres) {
  HDTRACK_REQUIRE_DATA("mocap/cmu/07_01.bvh");
  MocapOptions options;
  options.target_fps = 30;
  ExpectRoundTrip(LoadBvhClip((SharedData() / "mocap/cmu/07_01.bvh").string(), options), 10.0, 2.0);
}

TEST(BvhExport, MissingFramesRepeatThePreviousPose) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  PoseSequence poses = LoadBvhClip(BandaiWalkFile()).poses;
  poses.resize(40);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  poses[0].col(3).setConstant(nan);  // leading gap: written as the first estimate
  poses[1].setConstant(nan);
  for (int f = 10; f <= 12; ++f) poses[f](2, 7) = nan;
  TempDir dir;
  WriteBvh(dir / "gaps.bvh", poses, 30);
  const MocapClip back = LoadBvhClip(dir / "gaps.bvh");
  ASSERT_EQ(back.poses.size(), 40u);
  EXPECT_EQ(back.poses[0], back.poses[2]);
  EXPECT_EQ(back.poses[1], back.poses[2]);
  for (int f = 10; f <= 12; ++f) EXPECT_EQ(back.poses[f], back.poses[9]) << f;
  EXPECT_NE(back.poses[13], back.poses[9]);
  EXPECT_LT(CompareClips({poses[13]}, {back.poses[13]}).max_mm, 10.0);

  for (Pose& pose : poses) pose.setConstant(nan);
  EXPECT_THROW(WriteBvh(dir / "none.bvh", poses, 30), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "none.bvh"));
}

TEST(BvhExport, JointRotationsDoNotDependOnWhereThePersonIs) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  PoseSequence poses = LoadBvhClip(BandaiWalkFile()).poses;
  poses.resize(60);
  PoseSequence moved;
  for (const Pose& pose : poses)
    moved.push_back(PlacePose(pose, Eigen::Vector3d(500, -2000, 0), 2.0));  // turned 2 rad about z, shifted
  const Bvh a = FitBvh(poses, 30), b = FitBvh(moved, 30);
  ASSERT_EQ(a.num_channels, b.num_channels);
  // Bone offsets equal; non-root joint rotations equal (root: 6 channels differ).
  for (std::size_t j = 0; j < a.joints.size(); ++j)
    EXPECT_LT((a.joints[j].offset - b.joints[j].offset).norm(), 1e-6) << a.joints[j].name;
  for (int f = 0; f < a.num_frames; ++f)
    for (int c = 6; c < a.num_channels; ++c) {
      const double difference = std::remainder(a.Frame(f)[c] - b.Frame(f)[c], 360.0);
      ASSERT_LT(std::abs(difference), 1e-5) << "frame " << f << " channel " << c;
    }
}

// Joint rotations change smoothly, also for the "musical" walk whose arms swing high
// (where a hinge axis taken frame by frame flips and the upper arm spins by 180 degrees).
TEST(BvhExport, JointRotationsAreContinuous) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  for (const char* walk : {"dataset-1/dataset-1_walk_musical_001.bvh", "dataset-2/dataset-2_walk_normal_001.bvh"}) {
    const std::string path = (SharedData() / "mocap/bandai-namco" / walk).string();
    const Bvh bvh = FitBvh(LoadBvhClip(path).poses, 30);
    double largest = 0;
    for (int f = 1; f < bvh.num_frames; ++f)
      for (int c = 3; c < bvh.num_channels; ++c)
        largest = std::max(largest, std::abs(bvh.Frame(f)[c] - bvh.Frame(f - 1)[c]));
    EXPECT_LT(largest, 60.0) << walk << ": largest change of a joint angle between frames (degrees)";
  }
}

TEST(BvhExport, RestPoseIsAnUprightTPoseFacingZ) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  const Bvh bvh = FitBvh(LoadBvhClip(BandaiWalkFile()).poses, 30);
  BvhPose rest;
  BvhRestPose(bvh, rest);
  auto at = [&](const char* name) { return rest.position[bvh.FindJoint(name)]; };
  EXPECT_GT(at("head").y(), at("neck").y());
  EXPECT_GT(at("neck").y(), at("pelvis").y());
  EXPECT_LT(at("l_ankle").y(), at("l_knee").y());
  EXPECT_GT(at("l_toe").z(), at("l_ankle").z());            // feet forward (+Z)
  EXPECT_GT(at("l_wrist").x(), at("l_elbow").x());          // left arm along +X
  EXPECT_LT(at("r_wrist").x(), at("r_elbow").x());
  EXPECT_NEAR(at("l_wrist").y(), at("l_shoulder").y(), 1e-9);  // arms horizontal
  // Frame 100 in BVH axes: upright along +Y, walking along +Z or -Z (world x).
  BvhPose frame;
  BvhForwardKinematics(bvh, 100, frame);
  EXPECT_GT(frame.position[bvh.FindJoint("head")].y(), frame.position[bvh.FindJoint("pelvis")].y() + 40);
}

TEST(BvhExport, WriterRoundTripsAParsedFile) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  const Bvh original = ParseBvh(BandaiWalkFile());
  TempDir dir;
  WriteBvh(dir / "copy.bvh", original);
  const Bvh copy = ParseBvh(dir / "copy.bvh");
  ASSERT_EQ(copy.joints.size(), original.joints.size());
  for (std::size_t j = 0; j < copy.joints.size(); ++j) {
    EXPECT_EQ(copy.joints[j].name, original.joints[j].name);
    EXPECT_EQ(copy.joints[j].channels, original.joints[j].channels);
    EXPECT_LT((copy.joints[j].offset - original.joints[j].offset).norm(), 1e-6);
  }
  ASSERT_EQ(copy.motion.size(), original.motion.size());
  for (std::size_t k = 0; k < copy.motion.size(); ++k) ASSERT_NEAR(copy.motion[k], original.motion[k], 1e-6);
}

TEST(BvhExport, UnwritablePathIsAnError) {
  PoseSequence poses(3, Pose::Random() * 500);
  try {
    WriteBvh("/nonexistent/folder/track.bvh", poses, 30);
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/folder/track.bvh"), std::string::npos);
  }
}

}  // namespace
}  // namespace hdtrack
