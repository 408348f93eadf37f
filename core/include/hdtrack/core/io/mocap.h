#pragma once
// Motion-capture import: BVH parsing, forward kinematics, joint-name mapping to
// the 18 canonical landmarks, unit detection, conversion to the world frame,
// resampling, and body-centred heading-normalised poses for training.
//
// World frame (SPEC section 4): right-handed, z up, millimetres, ground z = 0.
// BVH is Y up; a BVH point (x, y, z) maps to world (z, x, y) * mm_per_unit. This
// is a cyclic permutation of the axes (determinant +1), so handedness is kept,
// BVH +Y becomes world +z, and a character facing BVH +Z faces world +x.
// Feet on the ground: when the capture floor is tilted (CMU cgspeed walks climb by
// about 1 degree) the clip is first rotated rigidly so that the plane fitted to the
// per-frame lowest foot points is level (tilts up to 5 degrees; see LevelFloor in
// mocap.cpp); then the whole clip is shifted vertically so that the lowest foot
// landmark (ankles and toes of both feet) over the whole clip is at z = 0 (one
// shift per clip, not per frame, so vertical motion such as a hop survives).
//
// Heading: forward = normalise(left_xy) x up, where left_xy is the sum of the unit
// horizontal vectors (l_hip - r_hip) and (l_shoulder - r_shoulder). Hips and
// shoulders counter-rotate during gait, so their average is steadier than either.
// The heading is the yaw of forward in the world xy plane: atan2(f_y, f_x); a
// person facing +x has heading 0, facing +y has heading +pi/2.
//
// Landmarks (which BVH joint gives each canonical landmark, for every convention):
//   pelvis   = the midpoint of the two hip joints. Not the root joint (Hips): where
//              skeletons put it differs by convention (Bandai's sits 22 mm above the hip
//              midpoint, CMU's 103 mm above and 36 mm behind), and a pelvis-aligned
//              error measured at such a point is mostly that offset.
//   l_hip    = the thigh joint (LeftUpLeg, UpperLeg_L)
//   l_knee   = the shin joint (LeftLeg, LowerLeg_L)
//   l_ankle  = the foot joint (LeftFoot, Foot_L)
//   l_toe    = the toe joint, i.e. the ball of the foot (LeftToeBase, Toes_L, LeftToe)
//   thorax   = the chest joint half-way up the spine (CMU Spine, Bandai Chest,
//              Mixamo/LAFAN1 Spine1)
//   neck     = the neck joint just above the shoulder line (Neck; for CMU Neck1, since
//              CMU's Neck sits at the top of Spine1, 50 mm below its shoulder joints,
//              where Bandai's Neck is 35 mm above its shoulders and CMU's Neck1 30 mm)
//   head     = a head-sphere centre: the Head joint moved along the head's own axis by
//              kHeadCentreFraction x stature. The head's axis is the direction of the
//              Head joint's End Site (or HeadTop_End child) when it has one of useful
//              length, else the direction of the Head joint's own offset (the neck-head
//              line of the rest pose), both expressed in the head's frame so the
//              point is rigid with the head.
//   l_shoulder = the upper-arm joint (LeftArm, UpperArm_L), not the clavicle
//   l_elbow  = the forearm joint (LeftForeArm, LowerArm_L)
//   l_wrist  = the hand joint (LeftHand, Hand_L)
//   and the mirror images for the right side. Left and right are the person's own.
// hdtrack's own BVH export (bvh_export.h, convention "hdtrack") has joints named
// after the landmarks and placed on them, head = head centre, already in the world
// frame. A user mapping file overrides the built-in tables (see LoadJointMapping).
//
// CMU cgspeed files start with a reference T-pose line (root position, then whole
// numbers of degrees), not part of the motion: it is recognised
// (HasReferenceFirstFrame) and dropped.
//
// Units: MocapOptions::mm_per_unit when given (> 0), else detected: a rough stature
// is measured in BVH units (median Head joint height above the lowest foot point,
// / 0.88) and the unit among mm, cm, inch, CMU's 1/0.45 inch (56.444 mm) and m that
// gives a stature in 1.4-2.1 m is chosen (neighbouring ratios exceed 2.1/1.4, so at
// most one fits). The stature is then measured from the skeleton in the world
// frame (see kHeadRadiusFraction); outside 1.4-2.1 m it is an Error naming the file and the
// stature found, never a silent guess.
#include "hdtrack/core/body/skeleton.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hdtrack {

// ---------------------------------------------------------------------------
// Raw BVH

enum class BvhChannel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };
std::string_view BvhChannelName(BvhChannel channel);

struct BvhJoint {
  std::string name;              // End Sites are named "<parent name>/End Site"
  int parent = -1;               // index into Bvh::joints; -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // in the parent's frame, BVH units
  std::vector<BvhChannel> channels;                  // in file order
  int first_channel = 0;         // column of channels[0] in a motion frame
  bool end_site = false;
  int line = 0;                  // line of the ROOT/JOINT/End Site keyword, for messages
};

struct Bvh {
  std::string path;              // as given, for messages
  std::vector<BvhJoint> joints;  // depth-first file order: a parent precedes its children
  int num_channels = 0;          // values per motion line
  int num_frames = 0;
  double frame_time = 0;         // seconds
  int motion_line = 0;           // line of the first motion frame
  std::vector<double> motion;    // num_frames x num_channels, row-major

  std::span<const double> Frame(int frame) const {
    return {motion.data() + static_cast<std::size_t>(frame) * num_channels,
            static_cast<std::size_t>(num_channels)};
  }
  // Index of the joint with this name, or -1.
  int FindJoint(std::string_view name) const;
};

// Reads a BVH file. Errors (hdtrack::Error, "file:line: what") for an unreadable
// file, bad hierarchy (unbalanced braces, unknown keyword or channel, wrong channel
// count), a non-number, a motion line with the wrong number of values, or fewer
// frames than declared. Extra motion lines beyond the declared count are ignored
// with a warning.
Bvh ParseBvh(const std::string& path);
// The same from text in memory; `name` is used in messages.
Bvh ParseBvhText(std::string_view text, const std::string& name);

// Per-joint global transforms of one frame, BVH units and axes. For each joint,
// local translation = offset with every position channel replacing its component
// (so position channels on non-root joints replace the offset, as in the Bandai
// Namco data); local rotation = product of the rotation channels in file order
// (channels "Zrotation Xrotation Yrotation" give Rz*Rx*Ry, degrees); a point in the
// joint's frame maps to its parent's as p_parent = t + R * p_child.
struct BvhPose {
  std::vector<Eigen::Vector3d> position;  // joint origins in the BVH world
  std::vector<Eigen::Matrix3d> rotation;  // joint frames' orientation in the BVH world
};
void BvhForwardKinematics(const Bvh& bvh, int frame, BvhPose& out);
// Rest pose (all channels zero except that position channels keep the offsets).
void BvhRestPose(const Bvh& bvh, BvhPose& out);

// ---------------------------------------------------------------------------
// Joint-name mapping

// For each canonical landmark, the BVH joint it comes from (index into Bvh::joints),
// and the convention that was detected ("cmu", "bandai-namco", "mixamo", "lafan1",
// "hdtrack", or "mapping file <path>").
// bvh_joint value of a landmark that is no joint of the file: the pelvis, placed at
// the midpoint of the hip joints.
inline constexpr int kHipMidpoint = -1;

struct JointMapping {
  std::string convention;
  std::array<int, kNumJoints> bvh_joint{};  // index into Bvh::joints, or kHipMidpoint
  // hdtrack's own export: the joints are the landmarks themselves (head = head centre)
  // and the clip is already in the calibrated world frame (no levelling, no ground shift).
  bool landmarks_at_joints = false;
};

// Detects the naming convention from the joint names ("hdtrack" for hdtrack's own
// export, bvh_export.h, whose joints carry the canonical names); a namespace prefix such as
// "mixamorig:" or "mixamorig1:" (or "mixamorig_") is ignored. Error naming the file, the closest
// convention and the joints it lacks when none matches.
JointMapping DetectJointMapping(const Bvh& bvh);
// Reads a mapping file: one `canonical_name bvh_joint_name` per line, '#' starts a
// comment, blank lines ignored; every canonical landmark must be mapped exactly once,
// except the pelvis, which is the hip midpoint unless a line names a joint for it.
// The BVH name is the rest of the line (it may contain spaces); an End Site is named
// "<its joint>/End Site" (e.g. "LeftFoot/End Site" for a skeleton without toes).
// The head is treated as a Head joint (moved to the head-sphere centre).
// Errors name the file and line (unknown landmark, joint not in the BVH, duplicate,
// missing landmarks).
JointMapping LoadJointMapping(const std::string& mapping_file, const Bvh& bvh);

// ---------------------------------------------------------------------------
// Clips in the world frame

// Stature is the standing height to the top of the head, from the skeleton rather
// than from the walking posture (a stooped walk has the same stature): ankle height
// + shank + thigh + pelvis above the hips + pelvis-thorax + thorax-neck + neck to
// head centre + head radius, segment lengths as medians over the clip (details in
// StatureMm, mocap.cpp). The head is a sphere of radius kHeadRadiusFraction x
// stature centred on the head landmark, which is the Head joint (top of the neck)
// moved kHeadCentreFraction x stature along the head's axis. Renderers that draw
// the head sphere with kHeadRadiusFraction reproduce the stature standing upright.
inline constexpr double kHeadCentreFraction = 0.06;
inline constexpr double kHeadRadiusFraction = 0.06;
inline constexpr double kMinStatureMm = 1400, kMaxStatureMm = 2100;

// Where the ankle height of the chain is measured from.
enum class StatureGround {
  Floor,     // the poses stand on z = 0 (a clip in the world frame): the 5th percentile of the
             // lower ankle's height, the foot flat
  EachPose,  // poses not placed on a floor (the model's component means, pelvis at 0, each a
             // different phase): the median of the lower ankle's height above that pose's
             // lowest foot landmark
};

// The one stature of a pose sequence (the chain above; world mm, z up). head_axis[f]: the
// head's axis in frame f (unused, may be empty, when landmarks_at_joints: the head column is
// then the head centre itself, as in the tracker's landmark poses).
double StatureMm(const PoseSequence& poses, const std::vector<Eigen::Vector3d>& head_axis, bool landmarks_at_joints,
                 StatureGround ground = StatureGround::Floor);

struct MocapOptions {
  double mm_per_unit = 0;        // 0 = detect from stature
  std::string mapping_file;      // empty = detect the convention from joint names
  double target_fps = 0;         // 0 = keep the file's rate
};

struct MocapClip {
  std::string source;            // file path
  std::string convention;        // detected convention or "mapping file <path>"
  double fps = 0;                // of `poses` (after resampling)
  double mm_per_unit = 0;        // given or detected
  std::string unit;              // "mm", "cm", "m", "inch", "cmu" (1/0.45 inch), "given"
  double stature_mm = 0;
  bool dropped_reference_frame = false;  // CMU cgspeed T-pose first line removed
  PoseSequence poses;            // world mm, feet on the ground
};

// BVH file -> canonical landmarks in the world frame. Errors name the file.
MocapClip LoadBvhClip(const std::string& path, const MocapOptions& options = {});
// Same from an already parsed BVH (e.g. text written by a test).
MocapClip BvhToClip(const Bvh& bvh, const MocapOptions& options = {});

// Recursive .bvh search (case-insensitive extension); files given directly are kept
// whatever their extension. Sorted, no duplicates. Error naming a missing path, or
// when no BVH is found at all.
std::vector<std::string> FindMocapFiles(const std::vector<std::string>& files_or_folders);

// True when frame 0 looks like the cgspeed reference pose: every rotation value is
// a whole number (and not all zero), while frame 1 is not.
bool HasReferenceFirstFrame(const Bvh& bvh);

// Linear interpolation of landmark positions at times k / target_fps, k = 0.. while
// k / target_fps <= (N - 1) / source_fps (+1e-9 s).
PoseSequence ResamplePoses(const PoseSequence& poses, double source_fps, double target_fps);

// ---------------------------------------------------------------------------
// Body-centred, heading-normalised poses (the training and tracking frame)

// Yaw (radians, (-pi, pi]) of the body's forward direction in the world xy plane,
// see the heading definition at the top of this file.
double PoseHeading(const Pose& pose);
// Yaw of the walking direction of a sequence: the pelvis displacement from the first to
// the last pose in the ground plane, or the middle pose's PoseHeading when the pelvis
// travels less than min_travel_mm. `poses` must not be empty.
double WalkingHeading(std::span<const Pose> poses, double min_travel_mm);
// Rotation about z by `heading` (counter-clockwise seen from above).
Eigen::Matrix3d HeadingRotation(double heading);
// Body-centred: pelvis at the origin, facing +x, z up:
//   normalised = Rz(-heading) * (pose - pelvis).
Pose NormalisePose(const Pose& world_pose);
// The exact inverse: world = Rz(heading) * normalised + pelvis.
Pose PlacePose(const Pose& normalised_pose, const Eigen::Vector3d& pelvis, double heading);
// Allocation-free version for hot loops (out may not alias normalised_pose).
void PlacePose(const Pose& normalised_pose, const Eigen::Vector3d& pelvis, double heading, Pose& out);
PoseSequence NormalisePoses(const PoseSequence& world_poses);

}  // namespace hdtrack
