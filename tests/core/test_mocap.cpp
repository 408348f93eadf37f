// core/mocap: BVH parsing and forward kinematics against hand-computed positions,
// malformed files, every real BVH in ../shared/data/mocap, units, heading, resampling.
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

namespace hdtrack {
namespace {

using test::SharedData;
using test::TempDir;

// Root with 6 channels (Z X Y rotation order), a chest with X Y Z order, an arm
// whose position channels replace its offset and whose channels are interleaved,
// and a hand with a single channel. CRLF line ends and tabs, as real files have.
// Line numbers (1-based): frame 0 is line 33, frame 1 line 34.
std::string SmallBvh(const std::string& frames_line = "Frames: 2",
                     const std::string& frame0 = "1 2 3 90 0 0\t90 0 0  0 4 1 0 90 0  -90",
                     const std::string& frame1 = "0 0 0 0 90 90  0 0 0  90 3 0 0 0 90  0",
                     bool drop_a_brace = false) {
  std::string text =
      "HIERARCHY\n"                                                         // 1
      "ROOT Hips\n"                                                         // 2
      "{\n"                                                                 // 3
      "\tOFFSET 0 0 0\n"                                                    // 4
      "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"  // 5
      "\tJOINT Chest\n"                                                     // 6
      "\t{\n"                                                               // 7
      "\t\tOFFSET 0 10 0\n"                                                 // 8
      "\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n"                      // 9
      "\t\tEnd Site\n"                                                      // 10
      "\t\t{\n"                                                             // 11
      "\t\t\tOFFSET 0 5 0\n"                                                // 12
      "\t\t}\n"                                                             // 13
      "\t}\n"                                                               // 14
      "\tJOINT Arm\n"                                                       // 15
      "\t{\n"                                                               // 16
      "\t\tOFFSET 3 0 0\n"                                                  // 17
      "\t\tCHANNELS 6 Yrotation Xposition Yposition Zposition Zrotation Xrotation\n"  // 18
      "\t\tJOINT Hand\n"                                                    // 19
      "\t\t{\n"                                                             // 20
      "\t\t\tOFFSET 2 0 0\n"                                                // 21
      "\t\t\tCHANNELS 1 Zrotation\n"                                        // 22
      "\t\t\tEnd Site\n"                                                    // 23
      "\t\t\t{\n"                                                           // 24
      "\t\t\t\tOFFSET 1 0 0\n"                                              // 25
      "\t\t\t}\n"                                                           // 26
      + std::string(drop_a_brace ? "" : "\t\t}\n") +                        // 27
      "\t}\n"                                                               // 28
      "}\n"                                                                 // 29
      "MOTION\n"                                                            // 30
      + frames_line + "\n"                                                  // 31
      "Frame Time: 0.5\n"                                                   // 32
      + frame0 + "\n"                                                       // 33
      + frame1 + "\n";                                                      // 34
  // CRLF line ends.
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  return crlf;
}

void ExpectNear(const Eigen::Vector3d& actual, const Eigen::Vector3d& expected, const std::string& what) {
  EXPECT_LT((actual - expected).norm(), 1e-6) << what << ": got " << actual.transpose() << ", expected "
                                              << expected.transpose();
}

TEST(Mocap, ParsesHierarchyAndChannels) {
  const Bvh bvh = ParseBvhText(SmallBvh(), "small.bvh");
  ASSERT_EQ(bvh.joints.size(), 6u);
  EXPECT_EQ(bvh.joints[0].name, "Hips");
  EXPECT_EQ(bvh.joints[2].name, "Chest/End Site");
  EXPECT_TRUE(bvh.joints[2].end_site);
  EXPECT_EQ(bvh.joints[4].parent, 3);
  EXPECT_EQ(bvh.num_channels, 16);
  EXPECT_EQ(bvh.joints[3].first_channel, 9);
  EXPECT_EQ(bvh.joints[4].first_channel, 15);
  EXPECT_EQ(bvh.num_frames, 2);
  EXPECT_DOUBLE_EQ(bvh.frame_time, 0.5);
  EXPECT_EQ(bvh.motion_line, 33);
  EXPECT_EQ(bvh.joints[3].channels[1], BvhChannel::Xposition);
  EXPECT_DOUBLE_EQ(bvh.Frame(1)[9], 90.0);
}

TEST(Mocap, ForwardKinematicsMatchesHandComputedPositions) {
  const Bvh bvh = ParseBvhText(SmallBvh(), "small.bvh");
  BvhPose pose;
  // Frame 0: root at (1,2,3) rotated Rz(90): x -> y, y -> -x.
  BvhForwardKinematics(bvh, 0, pose);
  ExpectNear(pose.position[0], {1, 2, 3}, "hips f0");
  ExpectNear(pose.position[1], {-9, 2, 3}, "chest f0");          // (1,2,3) + Rz90 (0,10,0)
  ExpectNear(pose.position[2], {-9, 2, 8}, "chest end f0");      // + Rz90 Rx90 (0,5,0) = (0,0,5)
  ExpectNear(pose.position[3], {0, 6, 3}, "arm f0");             // position channels (4,1,0) replace offset
  ExpectNear(pose.position[4], {-2, 6, 3}, "hand f0");           // arm frame Rz90 Rz90 = Rz180
  ExpectNear(pose.position[5], {-2, 7, 3}, "hand end f0");       // hand frame Rz180 Rz(-90) = Rz90
  // Frame 1: root rotation "Z X Y" = Rz(0) Rx(90) Ry(90); the order matters:
  // Rx90 Ry90 (0,10,0) = (0,0,10) whereas Ry90 Rx90 (0,10,0) = (10,0,0).
  BvhForwardKinematics(bvh, 1, pose);
  ExpectNear(pose.position[0], {0, 0, 0}, "hips f1");
  ExpectNear(pose.position[1], {0, 0, 10}, "chest f1");
  ExpectNear(pose.position[2], {0, 0, 15}, "chest end f1");
  ExpectNear(pose.position[3], {0, 3, 0}, "arm f1");             // Rx90 Ry90 (3,0,0)
  ExpectNear(pose.position[4], {-2, 3, 0}, "hand f1");           // arm frame Rx90 Ry90 Ry90 Rx90
  ExpectNear(pose.position[5], {-3, 3, 0}, "hand end f1");
  // Rest pose: offsets only.
  BvhRestPose(bvh, pose);
  ExpectNear(pose.position[5], {6, 0, 0}, "hand end rest");
}

// The message names the file and the line: "small.bvh:<line>:".
void ExpectParseError(const std::string& text, int line, const std::string& words) {
  try {
    ParseBvhText(text, "small.bvh");
    ADD_FAILURE() << "no error for a malformed BVH (expected line " << line << ", " << words << ")";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("small.bvh:" + std::to_string(line) + ":"), std::string::npos) << message;
    EXPECT_NE(message.find(words), std::string::npos) << message;
  }
}

TEST(Mocap, MalformedBvhNamesFileAndLine) {
  // Fewer frames than declared: reported at the end of the file.
  ExpectParseError(SmallBvh("Frames: 3"), 35, "truncated: found 2 of 3");
  // Wrong number of values on a line.
  ExpectParseError(SmallBvh("Frames: 2", "1 2 3 90 0 0 90 0 0 0 4 1 0 90 0"), 33, "has 15 values, expected 16");
  ExpectParseError(SmallBvh("Frames: 2", "1 2 3 90 0 0 90 0 0 0 4 1 0 90 0 0 7"), 33, "more than the expected 16");
  // A non-number.
  ExpectParseError(SmallBvh("Frames: 2", "1 2 3 90 0 0 90 0 0 0 4 1 0 9O 0 -90"), 33, "found '9O'");
  ExpectParseError(SmallBvh("Frames: 2", "1 2 3 90 0 0 90 0 0 0 4 1 0 90 0 -90", "0 0 0 0 90 90 0 0 0 90 3 0 0 0 nan? 0"),
                   34, "a number");
  // Bad hierarchy: with a brace missing, MOTION arrives inside the root joint.
  ExpectParseError(SmallBvh("Frames: 2", "1 2 3 90 0 0\t90 0 0  0 4 1 0 90 0  -90",
                            "0 0 0 0 90 90  0 0 0  90 3 0 0 0 90  0", true),
                   29, "missing '}' closing joint 'Hips' (line 2)");
  ExpectParseError(SmallBvh("Frames: 2", "1 2 3 90 0 0 90 0 0 0 4 1 0 nan 0 -90"), 33, "finite");
  ExpectParseError(SmallBvh("Frames: lots"), 31, "frame count");
  std::string bad_channel = SmallBvh();
  bad_channel.replace(bad_channel.find("Xrotation Yrotation Zrotation"), 9, "Wrotation");
  ExpectParseError(bad_channel, 9, "unknown channel 'Wrotation'");
}

// Random edits (insert, delete, replace, truncate) of a valid file: the reader either
// parses it or throws hdtrack::Error naming the file; any other exception or a crash fails.
TEST(Mocap, MutatedFilesParseOrFailCleanly) {
  std::mt19937 rng(20240611);
  const std::string base = SmallBvh();
  const std::string alphabet = "{}0123456789.-+eE \t\r\nXYZrotaionpsJOINTEnd Site:#nainf";
  int parsed = 0, rejected = 0;
  BvhPose pose;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = base;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % (text.size() + 1);
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 4) {
        case 0: text.insert(text.begin() + static_cast<std::ptrdiff_t>(at), c); break;
        case 1: if (at < text.size()) text.erase(at, 1); break;
        case 2: if (at < text.size()) text[at] = c; break;
        default: text.resize(at); break;
      }
    }
    try {
      const Bvh bvh = ParseBvhText(text, "fuzz.bvh");
      for (int f = 0; f < bvh.num_frames; ++f) BvhForwardKinematics(bvh, f, pose);
      ++parsed;
    } catch (const Error& error) {
      ++rejected;
      ASSERT_EQ(std::string(error.what()).rfind("fuzz.bvh", 0), 0u) << error.what();
    }
  }
  EXPECT_GT(parsed, 100);
  EXPECT_GT(rejected, 1000);
}

TEST(Mocap, MissingFileIsAnError) {
  try {
    ParseBvh("/nonexistent/walk.bvh");
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/walk.bvh"), std::string::npos);
  }
  EXPECT_THROW(FindMocapFiles({"/nonexistent/folder"}), Error);
}

TEST(Mocap, FindMocapFilesIsRecursiveAndSorted) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "b" / "c");
  for (const char* name : {"b/c/z.bvh", "a.BVH", "b/notes.txt", "b/m.bvh"}) std::ofstream(dir / name) << "x";
  const std::vector<std::string> files = FindMocapFiles({dir.path().string(), dir / "a.BVH"});
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], dir / "a.BVH");
  EXPECT_EQ(files[1], dir / "b/c/z.bvh");
  EXPECT_EQ(files[2], dir / "b/m.bvh");
  std::filesystem::remove(dir / "a.BVH");
  std::filesystem::remove(dir / "b/c/z.bvh");
  std::filesystem::remove(dir / "b/m.bvh");
  EXPECT_THROW(FindMocapFiles({dir.path().string()}), Error);  // nothing found
}

// ---------------------------------------------------------------------------
// Real data

std::filesystem::path MocapData() { return SharedData() / "mocap"; }
std::string BandaiWalk() { return (MocapData() / "bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh").string(); }

double LowestFoot(const Pose& pose) {
  return std::min({pose(2, J(Joint::LAnkle)), pose(2, J(Joint::LToe)), pose(2, J(Joint::RAnkle)),
                   pose(2, J(Joint::RToe))});
}

// Bones whose two landmarks come from BVH joints joined by a single rigid offset in
// every built-in convention; the others (neck-shoulder through the clavicle, the
// spine and neck chains) legitimately change length a little (up to 17 mm in CMU 02_02).
bool RigidBone(const Bone& bone) {
  const Joint child = static_cast<Joint>(bone.child);
  return child != Joint::Thorax && child != Joint::Neck && child != Joint::Head && child != Joint::LShoulder &&
         child != Joint::RShoulder;
}

TEST(MocapData, EveryFileLoadsWithPlausibleLandmarks) {
  HDTRACK_REQUIRE_DATA("mocap");
  const std::vector<std::string> files = FindMocapFiles({MocapData().string()});
  EXPECT_GE(files.size(), 61u);
  std::vector<double> bandai_statures;
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const MocapClip clip = LoadBvhClip(file);
    ASSERT_GT(clip.poses.size(), 20u);
    const bool cmu = file.find("/cmu/") != std::string::npos;
    EXPECT_EQ(clip.convention, cmu ? "cmu" : "bandai-namco");
    EXPECT_EQ(clip.dropped_reference_frame, cmu);
    EXPECT_EQ(clip.unit, cmu ? "cmu" : "cm");
    EXPECT_DOUBLE_EQ(clip.fps, cmu ? 120.0 : 30.0);
    EXPECT_GE(clip.stature_mm, 1400);
    EXPECT_LE(clip.stature_mm, 2100);
    if (!cmu) bandai_statures.push_back(clip.stature_mm);

    int frames_on_ground = 0;
    double lowest = 1e9;
    for (const Pose& pose : clip.poses) {
      ASSERT_TRUE(pose.allFinite());
      const double foot = LowestFoot(pose);
      lowest = std::min(lowest, foot);
      // CMU's feet ride higher while walking than standing (10_04: 5-10 mm standing,
      // 30-58 mm walking, the ground being the lowest point of the clip).
      if (foot < (cmu ? 60.0 : 30.0)) ++frames_on_ground;
      // Upright: head above thorax above pelvis.
      EXPECT_GT(pose(2, J(Joint::Head)), pose(2, J(Joint::Thorax)));
      EXPECT_GT(pose(2, J(Joint::Thorax)), pose(2, J(Joint::Pelvis)));
    }
    EXPECT_NEAR(lowest, 0.0, 1e-6);
    EXPECT_GE(frames_on_ground, 0.9 * static_cast<double>(clip.poses.size()));

    for (const Bone& bone : Bones()) {
      double shortest = 1e18, longest = 0;
      for (const Pose& pose : clip.poses) {
        const double length = (pose.col(bone.child) - pose.col(bone.parent)).norm();
        shortest = std::min(shortest, length);
        longest = std::max(longest, length);
      }
      const std::string name = std::string(JointName(bone.parent)) + "-" + std::string(JointName(bone.child));
      EXPECT_GT(shortest, 40.0) << name;
      EXPECT_LT(longest - shortest, RigidBone(bone) ? 1.0 : 20.0) << name;
    }
  }
  // The Bandai Namco actors share one skeleton: the stature must not depend on the
  // walking style (stooped "old" and "tired" walks included).
  ASSERT_FALSE(bandai_statures.empty());
  const auto [lo, hi] = std::minmax_element(bandai_statures.begin(), bandai_statures.end());
  EXPECT_LT(*hi - *lo, 0.02 * *lo) << "Bandai statures from " << *lo << " to " << *hi << " mm";
}

// The same on a real file, through the whole import (mapping, units, floor).
TEST(MocapData, MutatedRealFileImportsOrFailsCleanly) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  std::ifstream in(BandaiWalk(), std::ios::binary);
  const std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t motion = base.find("MOTION");
  ASSERT_NE(motion, std::string::npos);
  std::mt19937 rng(7);
  const std::string alphabet = "{}0123456789.-e \n9999999999JOINT";
  int imported = 0, rejected = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::string text = base;
    for (int e = 0; e < 3; ++e) {
      // Mostly the hierarchy and the first frames, where the structure is.
      const std::size_t at = rng() % (trial % 2 ? motion + 2000 : text.size());
      text[at] = alphabet[rng() % alphabet.size()];
    }
    try {
      const MocapClip clip = BvhToClip(ParseBvhText(text, "fuzz.bvh"));
      for (const Pose& pose : clip.poses) ASSERT_TRUE(pose.allFinite());
      ++imported;
    } catch (const Error& error) {
      ++rejected;
      ASSERT_EQ(std::string(error.what()).rfind("fuzz.bvh", 0), 0u) << error.what();
    }
  }
  EXPECT_GT(imported + rejected, 59);
}

TEST(MocapData, CmuReferencePoseIsDroppedAndResampled) {
  HDTRACK_REQUIRE_DATA("mocap/cmu/07_01.bvh");
  const std::string file = (MocapData() / "cmu/07_01.bvh").string();
  const Bvh bvh = ParseBvh(file);
  EXPECT_TRUE(HasReferenceFirstFrame(bvh));
  const MocapClip full = LoadBvhClip(file);
  EXPECT_EQ(full.poses.size(), static_cast<std::size_t>(bvh.num_frames - 1));
  MocapOptions options;
  options.target_fps = 30;
  const MocapClip resampled = LoadBvhClip(file, options);
  EXPECT_DOUBLE_EQ(resampled.fps, 30.0);
  EXPECT_EQ(resampled.poses.size(), (full.poses.size() - 1) / 4 + 1);
  for (std::size_t k = 0; k < resampled.poses.size(); ++k)
    ASSERT_LT((resampled.poses[k] - full.poses[4 * k]).cwiseAbs().maxCoeff(), 1e-9) << "frame " << k;
}

// The landmarks name the same anatomical points whatever the skeleton: the pelvis
// is the hip midpoint, and the neck lies just above the shoulder line (CMU's Neck
// joint sits at the top of Spine1, 50 mm below its shoulders; Neck1 is the match).
TEST(MocapData, LandmarksAreTheSamePointsInBandaiAndCmu) {
  HDTRACK_REQUIRE_DATA("mocap/cmu/07_01.bvh");
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  for (const std::string& file : {BandaiWalk(), (MocapData() / "cmu/07_01.bvh").string()}) {
    SCOPED_TRACE(file);
    const MocapClip clip = LoadBvhClip(file);
    double neck_above_shoulders = 0;
    for (const Pose& pose : clip.poses) {
      ASSERT_LT((pose.col(J(Joint::Pelvis)) - HipMidpoint(pose)).norm(), 1e-9);
      neck_above_shoulders += pose(2, J(Joint::Neck)) - 0.5 * (pose(2, J(Joint::LShoulder)) + pose(2, J(Joint::RShoulder)));
    }
    neck_above_shoulders /= static_cast<double>(clip.poses.size());
    EXPECT_GT(neck_above_shoulders, 15.0);
    EXPECT_LT(neck_above_shoulders, 60.0);
  }
}

// Scales lengths (offsets and position channels) of a parsed BVH.
Bvh ScaledBvh(Bvh bvh, double factor) {
  for (BvhJoint& joint : bvh.joints) {
    joint.offset *= factor;
    for (std::size_t c = 0; c < joint.channels.size(); ++c)
      if (static_cast<int>(joint.channels[c]) < 3)
        for (int f = 0; f < bvh.num_frames; ++f)
          bvh.motion[static_cast<std::size_t>(f) * bvh.num_channels + joint.first_channel + c] *= factor;
  }
  return bvh;
}

TEST(MocapData, UnitsAreDetectedFromStature) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  const Bvh bvh = ParseBvh(BandaiWalk());
  const MocapClip cm = BvhToClip(bvh);
  EXPECT_EQ(cm.unit, "cm");
  const MocapClip mm = BvhToClip(ScaledBvh(bvh, 10.0));
  EXPECT_EQ(mm.unit, "mm");
  EXPECT_NEAR(mm.stature_mm, cm.stature_mm, 1e-6 * cm.stature_mm);
  EXPECT_LT((mm.poses[100] - cm.poses[100]).cwiseAbs().maxCoeff(), 1e-6);
  const MocapClip m = BvhToClip(ScaledBvh(bvh, 0.01));
  EXPECT_EQ(m.unit, "m");
  EXPECT_NEAR(m.stature_mm, cm.stature_mm, 1e-6 * cm.stature_mm);
  const MocapClip inches = BvhToClip(ScaledBvh(bvh, 1.0 / 2.54));
  EXPECT_EQ(inches.unit, "inch");
  EXPECT_NEAR(inches.stature_mm, cm.stature_mm, 1e-6 * cm.stature_mm);

  // Given scale: used as is.
  MocapOptions given;
  given.mm_per_unit = 10.0;
  EXPECT_NEAR(BvhToClip(bvh, given).stature_mm, cm.stature_mm, 1e-9);
  // Implausible statures are errors naming the file and the stature.
  given.mm_per_unit = 1.0;
  try {
    BvhToClip(bvh, given);
    ADD_FAILURE() << "no error for a 15 cm person";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(BandaiWalk()), std::string::npos) << message;
    EXPECT_NE(message.find("implausible stature 15"), std::string::npos) << message;
  }
  try {
    BvhToClip(ScaledBvh(bvh, 3.0));
    ADD_FAILURE() << "no error for a stature fitting no unit";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find(BandaiWalk()), std::string::npos) << message;
    EXPECT_NE(message.find("implausible stature"), std::string::npos) << message;
  }
}

// Renames the Bandai joints to another convention's names (signature joints are
// taken from joints that map to no landmark).
Bvh Renamed(Bvh bvh, const std::vector<std::pair<std::string, std::string>>& renames) {
  for (const auto& [from, to] : renames) {
    const int joint = bvh.FindJoint(from);
    EXPECT_GE(joint, 0) << from;
    if (joint >= 0) bvh.joints[joint].name = to;
  }
  return bvh;
}

TEST(MocapData, ConventionsAreDetected) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  const Bvh bandai = ParseBvh(BandaiWalk());
  EXPECT_EQ(DetectJointMapping(bandai).convention, "bandai-namco");
  std::vector<std::pair<std::string, std::string>> mixamo = {
      {"Spine", "Spine"}, {"Chest", "Spine1"}, {"joint_Root", "Spine2"}, {"Hips", "Hips"}};
  for (const char* side : {"L", "R"}) {
    const std::string s = side, full = s == "L" ? "Left" : "Right";
    mixamo.insert(mixamo.end(), {{"UpperLeg_" + s, full + "UpLeg"}, {"LowerLeg_" + s, full + "Leg"},
                                 {"Foot_" + s, full + "Foot"}, {"Toes_" + s, full + "ToeBase"},
                                 {"Shoulder_" + s, full + "Shoulder"}, {"UpperArm_" + s, full + "Arm"},
                                 {"LowerArm_" + s, full + "ForeArm"}, {"Hand_" + s, full + "Hand"}});
  }
  std::vector<std::pair<std::string, std::string>> prefixed;
  for (const auto& [from, to] : mixamo) prefixed.push_back({from, "mixamorig1:" + to});
  prefixed.push_back({"Neck", "mixamorig1:Neck"});
  prefixed.push_back({"Head", "mixamorig1:Head"});
  const Bvh as_mixamo = Renamed(bandai, prefixed);
  const JointMapping mapping = DetectJointMapping(as_mixamo);
  EXPECT_EQ(mapping.convention, "mixamo");
  EXPECT_EQ(as_mixamo.joints[mapping.bvh_joint[J(Joint::Thorax)]].name, "mixamorig1:Spine1");
  EXPECT_EQ(as_mixamo.joints[mapping.bvh_joint[J(Joint::RToe)]].name, "mixamorig1:RightToeBase");
  EXPECT_EQ(as_mixamo.joints[mapping.bvh_joint[J(Joint::LWrist)]].name, "mixamorig1:LeftHand");
  // The same clip, whatever the names: landmarks identical to the Bandai reading.
  const MocapClip a = BvhToClip(bandai), b = BvhToClip(as_mixamo);
  EXPECT_EQ(b.convention, "mixamo");
  EXPECT_LT((a.poses[50] - b.poses[50]).cwiseAbs().maxCoeff(), 1e-9);

  auto lafan = mixamo;
  for (auto& [from, to] : lafan)
    if (to.ends_with("ToeBase")) to = to.substr(0, to.size() - 4);
  const JointMapping lafan_mapping = DetectJointMapping(Renamed(bandai, lafan));
  EXPECT_EQ(lafan_mapping.convention, "lafan1");

  const Bvh unknown = Renamed(bandai, {{"Head", "Skull"}});
  try {
    DetectJointMapping(unknown);
    ADD_FAILURE() << "no error for unknown joint names";
  } catch (const Error& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("closest is bandai-namco, which lacks Head"), std::string::npos) << message;
  }
}

TEST(MocapData, MappingFile) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  const Bvh bvh = ParseBvh(BandaiWalk());
  TempDir dir;
  const std::string path = dir / "mapping.txt";
  const JointMapping builtin = DetectJointMapping(bvh);
  {
    std::ofstream out(path);
    out << "# Bandai Namco, written out by hand\n\n";
    for (int j = 0; j < kNumJoints; ++j)  // no pelvis line: the hip midpoint, as built in
      if (builtin.bvh_joint[j] != kHipMidpoint)
        out << JointName(j) << "\t " << bvh.joints[builtin.bvh_joint[j]].name << "   # landmark " << j << "\n";
  }
  MocapOptions options;
  options.mapping_file = path;
  const MocapClip mapped = BvhToClip(bvh, options);
  EXPECT_EQ(mapped.convention, "mapping file " + path);
  EXPECT_LT((mapped.poses[10] - BvhToClip(bvh).poses[10]).cwiseAbs().maxCoeff(), 1e-9);
  // A pelvis line puts the pelvis on that joint instead (Bandai's Hips: 22 mm above
  // the hip midpoint); the joints stay, and the head centre, placed by the stature,
  // within a millimetre.
  std::ofstream(path, std::ios::app) << "pelvis Hips\n";
  const MocapClip rooted = BvhToClip(bvh, options);
  const Pose difference = rooted.poses[10] - mapped.poses[10];
  for (int j = 0; j < kNumJoints; ++j) {
    const double moved = difference.col(j).norm();
    if (j == J(Joint::Pelvis)) EXPECT_NEAR(moved, 22.0, 3.0);
    else EXPECT_LT(moved, j == J(Joint::Head) ? 1.0 : 1e-9) << JointName(j);
  }

  auto expect_error = [&](const std::string& content, const std::string& words) {
    std::ofstream(path) << content;
    try {
      LoadJointMapping(path, bvh);
      ADD_FAILURE() << "no error for mapping " << content;
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find(words), std::string::npos) << error.what();
    }
  };
  expect_error("pelvis Hips\n# comment\nbelly Chest\n", path + ":3: unknown landmark 'belly'");
  expect_error("pelvis Hips\nthorax Ribcage\n", path + ":2: joint 'Ribcage' is not in");
  expect_error("pelvis Hips\npelvis Spine\n", path + ":2: landmark 'pelvis' already mapped at line 1");
  expect_error("pelvis\n", path + ":1: expected `canonical_name bvh_joint_name`");
  expect_error("pelvis Hips\n", path + ": landmarks not mapped: l_hip");
  expect_error("thorax Chest\n", path + ": landmarks not mapped: l_hip");  // the pelvis may be left out
}

// ---------------------------------------------------------------------------
// Heading and resampling

TEST(MocapHeading, PlaceAndNormaliseAreExactInverses) {
  Pose pose = Pose::Zero();
  // A person facing +y: their left is -x.
  pose.col(J(Joint::LHip)) << -100, 0, 900;
  pose.col(J(Joint::RHip)) << 100, 0, 900;
  pose.col(J(Joint::LShoulder)) << -180, 0, 1400;
  pose.col(J(Joint::RShoulder)) << 180, 0, 1400;
  pose.col(J(Joint::Pelvis)) << 0, 0, 950;
  pose.col(J(Joint::Head)) << 0, 30, 1600;
  EXPECT_NEAR(PoseHeading(pose), std::numbers::pi / 2, 1e-12);
  const Pose normalised = NormalisePose(pose);
  EXPECT_NEAR(PoseHeading(normalised), 0.0, 1e-12);
  EXPECT_LT(normalised.col(J(Joint::Pelvis)).norm(), 1e-12);
  EXPECT_NEAR(normalised(0, J(Joint::Head)), 30.0, 1e-12);  // in front of the pelvis: +x
  EXPECT_NEAR(normalised(1, J(Joint::LHip)), 100.0, 1e-12);  // left is +y

  const Eigen::Vector3d where(1234.5, -678.9, 950.0);
  for (double heading : {0.0, 0.3, -2.5, 3.1, std::numbers::pi}) {
    const Pose placed = PlacePose(normalised, where, heading);
    EXPECT_NEAR(std::remainder(PoseHeading(placed) - heading, 2 * std::numbers::pi), 0.0, 1e-12);
    EXPECT_LT((placed.col(J(Joint::Pelvis)) - where).norm(), 1e-9);
    EXPECT_LT((NormalisePose(placed) - normalised).cwiseAbs().maxCoeff(), 1e-9) << heading;
    Pose out;
    PlacePose(normalised, where, heading, out);
    EXPECT_EQ(out, placed);
  }
  EXPECT_LT((PlacePose(normalised, pose.col(J(Joint::Pelvis)), std::numbers::pi / 2) - pose).cwiseAbs().maxCoeff(),
            1e-9);
}

TEST(MocapHeading, BandaiWalkHeadingFollowsPelvisMotion) {
  HDTRACK_REQUIRE_DATA("mocap/bandai-namco");
  const MocapClip clip = LoadBvhClip(BandaiWalk());
  // Walking direction from the pelvis over one second (30 frames), compared with the
  // heading at the middle frame; skip the start and stop.
  const int half = 15;
  double total = 0;
  int count = 0;
  for (std::size_t f = 30; f + 30 < clip.poses.size(); ++f) {
    const Eigen::Vector3d motion = clip.poses[f + half].col(0) - clip.poses[f - half].col(0);
    if (motion.head<2>().norm() < 300) continue;  // not walking
    const double direction = std::atan2(motion.y(), motion.x());
    const double error = std::remainder(PoseHeading(clip.poses[f]) - direction, 2 * std::numbers::pi);
    EXPECT_LT(std::abs(error), 20 * std::numbers::pi / 180) << "frame " << f;
    total += std::abs(error);
    ++count;
  }
  ASSERT_GT(count, 100);
  EXPECT_LT(total / count, 10 * std::numbers::pi / 180);
  // The walk goes along BVH Z, i.e. world x.
  const Eigen::Vector3d path = clip.poses.back().col(0) - clip.poses.front().col(0);
  EXPECT_GT(std::abs(path.x()), 5 * std::abs(path.y()));
  // Normalised training poses: pelvis at the origin, facing +x.
  for (const Pose& pose : NormalisePoses(clip.poses)) {
    ASSERT_LT(pose.col(0).norm(), 1e-9);
    ASSERT_NEAR(PoseHeading(pose), 0.0, 1e-9);
  }
}

TEST(MocapResample, LinearInterpolationGivesRightCountAndTimes) {
  PoseSequence poses(121);  // 1 s at 120 fps, values = frame index
  for (std::size_t f = 0; f < poses.size(); ++f) poses[f].setConstant(static_cast<double>(f));
  const PoseSequence to30 = ResamplePoses(poses, 120, 30);
  ASSERT_EQ(to30.size(), 31u);
  for (std::size_t k = 0; k < to30.size(); ++k) EXPECT_DOUBLE_EQ(to30[k](1, 5), 4.0 * k);
  const PoseSequence to25 = ResamplePoses(poses, 120, 25);  // t = k / 25 s -> source frame 4.8 k
  ASSERT_EQ(to25.size(), 26u);
  for (std::size_t k = 0; k < to25.size(); ++k) EXPECT_NEAR(to25[k](2, 17), 4.8 * k, 1e-9);
  const PoseSequence up = ResamplePoses(PoseSequence(poses.begin(), poses.begin() + 3), 120, 240);
  ASSERT_EQ(up.size(), 5u);
  EXPECT_NEAR(up[3](0, 0), 1.5, 1e-12);
}

}  // namespace
}  // namespace hdtrack
