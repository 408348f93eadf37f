#pragma once
// BVH export of tracked motion (SPEC section 4: loadable in Blender).
//
// Skeleton: fixed, named after the canonical landmarks (Blender mirrors "l_"/"r_"
// prefixes), plus three helper joints so that every landmark is reached by a bone
// of its own with a free rotation (so each bone direction is matched exactly):
//   pelvis (root, 6 channels: position then Zrotation Xrotation Yrotation)
//     l_hip - l_knee - l_ankle - l_toe - End Site         (and r_ the same)
//     spine (at the pelvis) - thorax - neck - head - End Site
//                             thorax - l_collar (at the neck) - l_shoulder - l_elbow - l_wrist - End Site
//                             thorax - r_collar ...
// Every other joint has 3 rotation channels, Zrotation Xrotation Yrotation (Rz*Rx*Ry).
// Bone lengths are the medians of the tracked bone lengths; the pelvis-to-hip
// offsets are the median hip positions in the pelvis frame.
// Rest pose (all rotations zero): a T-pose facing +Z, Y up, left = +X — legs down,
// feet forward, spine, neck and head up, collars and arms straight out sideways.
//
// Rotations, per frame, are fitted to the landmarks: the pelvis by a least-squares
// (Kabsch) fit of its hip offsets (the spine direction weighs in only slightly, to
// settle a pelvis lying on the hip line); every other bone by the rotation that
// aligns its rest direction with the tracked bone direction, with the twist about
// the bone taken from a plane where there is one: torso, neck and head from the
// shoulder line; collars from the torso's up direction; arms and legs from the
// limb's bend plane (hinge axis = upper x lower bone, its sign kept from frame to
// frame; near a straight limb it blends into the previous frame's axis carried by
// the parent, so the twist stays smooth); feet from the knee's hinge axis. Head,
// toes and wrists keep their parent's orientation.
//
// Units: centimetres by default (as in most BVH files; in Blender import with
// Scale 0.01 to get metres). World (x, y, z) mm maps to BVH (y, z, x) / mm_per_unit,
// the inverse of the import mapping in mocap.h, so a person walking along world +x
// faces BVH +Z and stands up along +Y. Frames without an estimate (any NaN) repeat the
// previous written pose (the first estimated pose for leading gaps). Read back by
// LoadBvhClip as convention "hdtrack": landmarks exactly at the joints, no floor
// levelling or ground shift (the world frame is already calibrated).
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/body/skeleton.h"

#include <string>

namespace hdtrack {

struct BvhExportOptions {
  double mm_per_unit = 10.0;  // centimetres
};

// The fitted skeleton and motion; Error when no frame has an estimate.
Bvh FitBvh(const PoseSequence& world_poses_mm, double fps, const BvhExportOptions& options = {});
// Writes any Bvh (as parsed or fitted) to `path` through a temporary file that is
// renamed when complete. Error naming the file when it cannot be written.
void WriteBvh(const std::string& path, const Bvh& bvh);
// FitBvh + WriteBvh.
void WriteBvh(const std::string& path, const PoseSequence& world_poses_mm, double fps,
              const BvhExportOptions& options = {});

}  // namespace hdtrack
