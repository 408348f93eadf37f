// BVH export: fits a fixed canonical skeleton to landmark motion and writes it.
// Conventions and the fitting rules are described in bvh_export.h.
#include "hdtrack/core/io/bvh_export.h"

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/stats.h"

#include <Eigen/SVD>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace hdtrack {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// How a joint's world rotation is found.
enum class Fit {
  Root,        // Kabsch fit of the hips (and slightly the spine direction)
  Aim,         // aim at a landmark, twist from a hint direction
  LimbUpper,   // aim, twist from the limb's hinge axis
  LimbLower,   // aim, same hinge axis as its upper bone
  Leaf,        // parent's orientation
};

// Which direction fixes the twist for Fit::Aim.
enum class Hint { None, ShoulderLine, TorsoUp, KneeAxis };

struct ExportJoint {
  const char* name;
  int parent;          // index in kExportJoints
  Joint origin;        // landmark at the joint's origin
  Fit fit;
  Joint aim;           // landmark the bone points at (Aim, Limb*)
  Vector3d rest_dir;   // rest direction of the bone (BVH axes: X left, Y up, Z forward)
  Hint hint;
  Vector3d rest_hint;  // rest direction of the hint (Aim) or of the hinge axis (Limb*)
  double bend_side;    // Limb*: +1 the lower bone bends forward (arms), -1 backward (legs)
  Vector3d end_site;   // Leaf: end-site direction (length set from the skeleton)
};

const Vector3d kLeft = Vector3d::UnitX(), kUp = Vector3d::UnitY(), kForward = Vector3d::UnitZ();
const Vector3d kNone = Vector3d::Zero();

// Pre-order (file order). Hinge axes: legs (down) bending backward give +X; the
// left arm (+X) bending forward gives X x Z = -Y, the right arm (-X) gives +Y.
const std::vector<ExportJoint>& ExportJoints() {
  static const std::vector<ExportJoint> joints = {
      {"pelvis", -1, Joint::Pelvis, Fit::Root, Joint::Pelvis, kNone, Hint::None, kNone, 0, kNone},
      {"l_hip", 0, Joint::LHip, Fit::LimbUpper, Joint::LKnee, -kUp, Hint::None, kLeft, -1, kNone},
      {"l_knee", 1, Joint::LKnee, Fit::LimbLower, Joint::LAnkle, -kUp, Hint::None, kLeft, -1, kNone},
      {"l_ankle", 2, Joint::LAnkle, Fit::Aim, Joint::LToe, kForward, Hint::KneeAxis, kLeft, 0, kNone},
      {"l_toe", 3, Joint::LToe, Fit::Leaf, Joint::LToe, kNone, Hint::None, kNone, 0, kForward},
      {"r_hip", 0, Joint::RHip, Fit::LimbUpper, Joint::RKnee, -kUp, Hint::None, kLeft, -1, kNone},
      {"r_knee", 5, Joint::RKnee, Fit::LimbLower, Joint::RAnkle, -kUp, Hint::None, kLeft, -1, kNone},
      {"r_ankle", 6, Joint::RAnkle, Fit::Aim, Joint::RToe, kForward, Hint::KneeAxis, kLeft, 0, kNone},
      {"r_toe", 7, Joint::RToe, Fit::Leaf, Joint::RToe, kNone, Hint::None, kNone, 0, kForward},
      {"spine", 0, Joint::Pelvis, Fit::Aim, Joint::Thorax, kUp, Hint::ShoulderLine, kLeft, 0, kNone},
      {"thorax", 9, Joint::Thorax, Fit::Aim, Joint::Neck, kUp, Hint::ShoulderLine, kLeft, 0, kNone},
      {"neck", 10, Joint::Neck, Fit::Aim, Joint::Head, kUp, Hint::ShoulderLine, kLeft, 0, kNone},
      {"head", 11, Joint::Head, Fit::Leaf, Joint::Head, kNone, Hint::None, kNone, 0, kUp},
      {"l_collar", 10, Joint::Neck, Fit::Aim, Joint::LShoulder, kLeft, Hint::TorsoUp, kUp, 0, kNone},
      {"l_shoulder", 13, Joint::LShoulder, Fit::LimbUpper, Joint::LElbow, kLeft, Hint::None, -kUp, 1, kNone},
      {"l_elbow", 14, Joint::LElbow, Fit::LimbLower, Joint::LWrist, kLeft, Hint::None, -kUp, 1, kNone},
      {"l_wrist", 15, Joint::LWrist, Fit::Leaf, Joint::LWrist, kNone, Hint::None, kNone, 0, kLeft},
      {"r_collar", 10, Joint::Neck, Fit::Aim, Joint::RShoulder, -kLeft, Hint::TorsoUp, kUp, 0, kNone},
      {"r_shoulder", 17, Joint::RShoulder, Fit::LimbUpper, Joint::RElbow, -kLeft, Hint::None, kUp, 1, kNone},
      {"r_elbow", 18, Joint::RElbow, Fit::LimbLower, Joint::RWrist, -kLeft, Hint::None, kUp, 1, kNone},
      {"r_wrist", 19, Joint::RWrist, Fit::Leaf, Joint::RWrist, kNone, Hint::None, kNone, 0, -kLeft},
  };
  return joints;
}

Vector3d Col(const Pose& pose, Joint joint) { return pose.col(J(joint)); }

// Orthonormal frame [e1 e2 e3]: e1 along `primary`, e2 the part of `secondary`
// perpendicular to it, e3 = e1 x e2. A secondary parallel to the primary is
// replaced by the axis least aligned with it.
Matrix3d Frame(const Vector3d& primary, const Vector3d& secondary) {
  const Vector3d e1 = primary.normalized();
  Vector3d e2 = secondary - secondary.dot(e1) * e1;
  if (e2.norm() < 1e-9 * std::max(1.0, secondary.norm())) {
    Vector3d axis = Vector3d::Zero();
    int least = 0;
    e1.cwiseAbs().minCoeff(&least);
    axis[least] = 1.0;
    e2 = axis - axis.dot(e1) * e1;
  }
  e2.normalize();
  Matrix3d frame;
  frame << e1, e2, e1.cross(e2);
  return frame;
}

// Rotation taking the rest frame onto the observed one: G = F_obs * F_rest^T.
Matrix3d AlignFrames(const Matrix3d& observed, const Matrix3d& rest) { return observed * rest.transpose(); }

// Least-squares rotation R minimising sum w |R rest_k - observed_k|^2 (Kabsch).
Matrix3d Kabsch(std::span<const Vector3d> rest, std::span<const Vector3d> observed, std::span<const double> weights) {
  Matrix3d covariance = Matrix3d::Zero();
  for (std::size_t k = 0; k < rest.size(); ++k) covariance += weights[k] * rest[k] * observed[k].transpose();
  const Eigen::JacobiSVD<Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d correction = Matrix3d::Identity();
  correction(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * correction * svd.matrixU().transpose();
}

// Unit part of v perpendicular to unit u, or zero when v is (nearly) along u.
Vector3d PerpendicularUnit(const Vector3d& v, const Vector3d& u) {
  const Vector3d p = v - v.dot(u) * u;
  const double n = p.norm();
  return n > 1e-6 * std::max(1.0, v.norm()) ? Vector3d(p / n) : Vector3d::Zero();
}

// Hinge axis of a two-bone limb: upper x lower, signed like `reference` (a hinge
// does not flip: hyper-extension keeps the axis). As the limb straightens (sine of
// the bend from 5 to 25 degrees) it blends into the reference, so the twist stays
// smooth where the bend plane is undefined. The reference is the previous frame's
// axis carried along by the parent's rotation, or on the first frame the anatomical
// axis "upper x (bend_side x parent forward)".
Vector3d HingeAxis(const Vector3d& upper, const Vector3d& lower, const Vector3d& reference) {
  const Vector3d u = upper.normalized();
  const Vector3d fallback = PerpendicularUnit(reference, u);
  Vector3d bend = u.cross(lower.normalized());
  const double sine = bend.norm();
  if (fallback.isZero()) return sine > 1e-9 ? Vector3d(bend / sine) : Frame(u, Vector3d::UnitZ()).col(2);
  if (sine < 1e-12) return fallback;
  bend /= sine;
  if (bend.dot(fallback) < 0) bend = -bend;
  const double lo = std::sin(5.0 * std::numbers::pi / 180), hi = std::sin(25.0 * std::numbers::pi / 180);
  const double w = std::clamp((sine - lo) / (hi - lo), 0.0, 1.0);
  return (w * bend + (1.0 - w) * fallback).normalized();  // both unit, same side: never zero
}

// Euler angles (degrees) of R = Rz(a) Rx(b) Ry(c):
//   R(2,1) = sin b, R(0,1) = -sin a cos b, R(1,1) = cos a cos b,
//   R(2,0) = -cos b sin c, R(2,2) = cos b cos c.
Vector3d EulerZXY(const Matrix3d& r) {
  const double b = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  double a, c;
  if (std::abs(r(2, 1)) < 1.0 - 1e-12) {
    a = std::atan2(-r(0, 1), r(1, 1));
    c = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: put all yaw-like rotation in a
    a = std::atan2(r(1, 0), r(0, 0));
    c = 0.0;
  }
  constexpr double kDegrees = 180.0 / std::numbers::pi;
  return {a * kDegrees, b * kDegrees, c * kDegrees};
}

// Value equal to `angle` modulo 360 closest to `previous` (continuous curves in Blender).
double Unwrap(double angle, double previous) { return angle - 360.0 * std::round((angle - previous) / 360.0); }

Vector3d ComponentMedian(const std::vector<Vector3d>& vectors) {
  Vector3d median;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> values;
    values.reserve(vectors.size());
    for (const Vector3d& v : vectors) values.push_back(v[axis]);
    median[axis] = Median(std::move(values));
  }
  return median;
}

// World mm (x, y, z) -> BVH (y, z, x) in units.
Pose ToBvhAxes(const Pose& world, double mm_per_unit) {
  Pose bvh;
  bvh.row(0) = world.row(1);
  bvh.row(1) = world.row(2);
  bvh.row(2) = world.row(0);
  return bvh / mm_per_unit;
}

// Root frame from the hip line (rest +X) and the spine direction (rest +Y).
Matrix3d HipLineFrame(const Pose& p) {
  return Frame(Col(p, Joint::LHip) - Col(p, Joint::RHip), Col(p, Joint::Thorax) - Col(p, Joint::Pelvis));
}

struct Skeleton {
  std::vector<Vector3d> offset;     // per export joint, in rest (= parent) axes
  std::vector<double> end_length;   // leaf joints' end-site lengths
  Vector3d rest_spine_dir;          // median spine direction in the pelvis frame, for the root fit
  double hip_half_width = 0;
};

Skeleton MeasureSkeleton(const std::vector<Pose>& poses) {
  const std::vector<ExportJoint>& joints = ExportJoints();
  Skeleton skeleton;
  skeleton.offset.assign(joints.size(), Vector3d::Zero());
  skeleton.end_length.assign(joints.size(), 0.0);
  auto median_length = [&](Joint from, Joint to) {
    std::vector<double> lengths;
    lengths.reserve(poses.size());
    for (const Pose& p : poses) lengths.push_back((Col(p, to) - Col(p, from)).norm());
    return Median(std::move(lengths));
  };
  // Hips and spine direction in the pelvis frame (rest axes).
  std::vector<Vector3d> l_hip, r_hip, spine;
  std::vector<double> half_widths;
  for (const Pose& p : poses) {
    const Matrix3d to_rest = HipLineFrame(p).transpose();  // rest frame is the identity
    l_hip.push_back(to_rest * (Col(p, Joint::LHip) - Col(p, Joint::Pelvis)));
    r_hip.push_back(to_rest * (Col(p, Joint::RHip) - Col(p, Joint::Pelvis)));
    spine.push_back(to_rest * (Col(p, Joint::Thorax) - Col(p, Joint::Pelvis)).normalized());
    half_widths.push_back(0.5 * (Col(p, Joint::LHip) - Col(p, Joint::RHip)).norm());
  }
  skeleton.rest_spine_dir = ComponentMedian(spine).normalized();
  skeleton.hip_half_width = Median(half_widths);
  for (std::size_t j = 1; j < joints.size(); ++j) {
    const ExportJoint& joint = joints[j];
    const ExportJoint& parent = joints[joint.parent];
    if (joint.origin == Joint::LHip) skeleton.offset[j] = ComponentMedian(l_hip);
    else if (joint.origin == Joint::RHip) skeleton.offset[j] = ComponentMedian(r_hip);
    else if (joint.origin == parent.origin) skeleton.offset[j] = Vector3d::Zero();            // spine
    else skeleton.offset[j] = parent.rest_dir * median_length(parent.origin, parent.aim);     // parent aims here
  }
  // End sites: head top at 0.65 x neck-head (a head radius), hand 0.7 x forearm, toes 0.35 x foot.
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].fit != Fit::Leaf) continue;
    const Joint origin = joints[j].origin;
    if (origin == Joint::Head) skeleton.end_length[j] = 0.65 * median_length(Joint::Neck, Joint::Head);
    else if (origin == Joint::LWrist) skeleton.end_length[j] = 0.7 * median_length(Joint::LElbow, Joint::LWrist);
    else if (origin == Joint::RWrist) skeleton.end_length[j] = 0.7 * median_length(Joint::RElbow, Joint::RWrist);
    else if (origin == Joint::LToe) skeleton.end_length[j] = 0.35 * median_length(Joint::LAnkle, Joint::LToe);
    else skeleton.end_length[j] = 0.35 * median_length(Joint::RAnkle, Joint::RToe);
  }
  return skeleton;
}

// The direction that fixes an aimed bone's twist.
Vector3d HintDirection(const ExportJoint& joint, const Pose& p) {
  switch (joint.hint) {
    case Hint::ShoulderLine: return Col(p, Joint::LShoulder) - Col(p, Joint::RShoulder);
    case Hint::TorsoUp: return Col(p, Joint::Neck) - Col(p, Joint::Thorax);
    case Hint::KneeAxis:  // handled by FitRotations, which knows the knee's hinge axis
    case Hint::None: break;
  }
  return kUp;
}

// Hinge axes of the previous frame, in their limb's parent frame (indexed by the
// limb's upper export joint), for continuity from frame to frame.
struct HingeMemory {
  std::vector<Vector3d> local_axis;
  std::vector<char> valid;
};

// World rotations of every export joint for one pose (BVH axes).
void FitRotations(const Pose& p, const Skeleton& skeleton, HingeMemory& memory, std::vector<Matrix3d>& global) {
  const std::vector<ExportJoint>& joints = ExportJoints();
  global.resize(joints.size());
  memory.local_axis.resize(joints.size(), Vector3d::Zero());
  memory.valid.resize(joints.size(), 0);
  std::vector<Vector3d> hinge(joints.size(), Vector3d::Zero());  // world hinge axis per limb joint
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const ExportJoint& joint = joints[j];
    const Vector3d origin = Col(p, joint.origin);
    switch (joint.fit) {
      case Fit::Root: {
        const Vector3d spine = (Col(p, Joint::Thorax) - origin).normalized() * skeleton.hip_half_width;
        const std::array<Vector3d, 3> rest = {skeleton.offset[1], skeleton.offset[5],
                                              skeleton.rest_spine_dir * skeleton.hip_half_width};
        const std::array<Vector3d, 3> observed = {Col(p, Joint::LHip) - origin, Col(p, Joint::RHip) - origin, spine};
        const std::array<double, 3> weights = {1.0, 1.0, 0.05};
        global[j] = Kabsch(rest, observed, weights);
        break;
      }
      case Fit::Aim: {
        // The foot's twist follows the knee's hinge axis (ankle and knee flex about
        // nearly parallel axes), which stays defined when the foot points down.
        const Vector3d hint = joint.hint == Hint::KneeAxis ? hinge[joint.parent] : HintDirection(joint, p);
        global[j] = AlignFrames(Frame(Col(p, joint.aim) - origin, hint), Frame(joint.rest_dir, joint.rest_hint));
        break;
      }
      case Fit::LimbUpper: {
        const ExportJoint& lower = joints[j + 1];
        const Vector3d upper_bone = Col(p, joint.aim) - origin;
        const Vector3d lower_bone = Col(p, lower.aim) - Col(p, lower.origin);
        const Matrix3d& parent = global[joint.parent];
        const Vector3d reference = memory.valid[j]
                                       ? Vector3d(parent * memory.local_axis[j])
                                       : upper_bone.normalized().cross(joint.bend_side * (parent * kForward));
        hinge[j] = hinge[j + 1] = HingeAxis(upper_bone, lower_bone, reference);
        memory.local_axis[j] = parent.transpose() * hinge[j];
        memory.valid[j] = 1;
        [[fallthrough]];
      }
      case Fit::LimbLower: {
        // Frame(bone, axis x bone) has e3 = the hinge axis; the rest frame likewise.
        const Vector3d bone = Col(p, joint.aim) - origin;
        global[j] = AlignFrames(Frame(bone, hinge[j].cross(bone)),
                                Frame(joint.rest_dir, joint.rest_hint.cross(joint.rest_dir)));
        break;
      }
      case Fit::Leaf: global[j] = global[joint.parent]; break;
    }
  }
}

std::string FormatNumber(double value, int decimals = 6) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  std::string text(buffer, ec == std::errc() ? end : buffer);
  // Trim trailing zeros ("12.500000" -> "12.5", "3.000000" -> "3"), and "-0" -> "0".
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

void WriteJoint(std::ostream& out, const Bvh& bvh, const std::vector<std::vector<int>>& children, int j, int depth) {
  const std::string indent(static_cast<std::size_t>(depth), '\t');
  const BvhJoint& joint = bvh.joints[j];
  if (joint.end_site) {
    out << indent << "End Site\n" << indent << "{\n";
  } else {
    out << indent << (joint.parent < 0 ? "ROOT " : "JOINT ") << joint.name << "\n" << indent << "{\n";
  }
  out << indent << "\tOFFSET " << FormatNumber(joint.offset.x()) << " " << FormatNumber(joint.offset.y()) << " "
      << FormatNumber(joint.offset.z()) << "\n";
  if (!joint.end_site) {
    out << indent << "\tCHANNELS " << joint.channels.size();
    for (BvhChannel channel : joint.channels) out << " " << BvhChannelName(channel);
    out << "\n";
  }
  for (int child : children[j]) WriteJoint(out, bvh, children, child, depth + 1);
  out << indent << "}\n";
}

}  // namespace

Bvh FitBvh(const PoseSequence& world_poses_mm, double fps, const BvhExportOptions& options) {
  if (!(fps > 0)) throw Error("BVH export: the frame rate must be positive");
  if (!(options.mm_per_unit > 0)) throw Error("BVH export: mm per unit must be positive");
  // Only frames with an estimate are fitted; the others copy the previous written
  // row (leading gaps: the first estimate's row).
  std::vector<Pose> estimated;
  std::vector<int> source_row(world_poses_mm.size());  // row of `estimated` each frame shows
  for (std::size_t f = 0; f < world_poses_mm.size(); ++f) {
    if (world_poses_mm[f].allFinite()) estimated.push_back(ToBvhAxes(world_poses_mm[f], options.mm_per_unit));
    source_row[f] = std::max(0, static_cast<int>(estimated.size()) - 1);
  }
  if (estimated.empty()) throw Error("BVH export: no frame has an estimate");

  const std::vector<ExportJoint>& joints = ExportJoints();
  const Skeleton skeleton = MeasureSkeleton(estimated);
  Bvh bvh;
  bvh.path = "(fitted)";
  bvh.frame_time = 1.0 / fps;
  bvh.num_frames = static_cast<int>(world_poses_mm.size());
  std::vector<int> joint_index(joints.size());  // export joint -> index in bvh.joints
  for (std::size_t j = 0; j < joints.size(); ++j) {
    BvhJoint joint;
    joint.name = joints[j].name;
    joint.parent = joints[j].parent < 0 ? -1 : joint_index[joints[j].parent];
    joint.offset = skeleton.offset[j];
    joint.first_channel = bvh.num_channels;
    if (joints[j].parent < 0)
      joint.channels = {BvhChannel::Xposition, BvhChannel::Yposition, BvhChannel::Zposition};
    joint.channels.insert(joint.channels.end(), {BvhChannel::Zrotation, BvhChannel::Xrotation, BvhChannel::Yrotation});
    bvh.num_channels += static_cast<int>(joint.channels.size());
    joint_index[j] = static_cast<int>(bvh.joints.size());
    bvh.joints.push_back(std::move(joint));
    if (joints[j].fit == Fit::Leaf) {
      BvhJoint site;
      site.name = std::string(joints[j].name) + "/End Site";
      site.parent = joint_index[j];
      site.end_site = true;
      site.offset = joints[j].end_site * skeleton.end_length[j];
      bvh.joints.push_back(std::move(site));
    }
  }

  // Fit the estimated poses in order (hinge axes carry over from one to the next).
  const auto row_size = static_cast<std::size_t>(bvh.num_channels);
  std::vector<double> fitted(estimated.size() * row_size);
  std::vector<Matrix3d> global;
  HingeMemory memory;
  for (std::size_t e = 0; e < estimated.size(); ++e) {
    const Pose& p = estimated[e];
    FitRotations(p, skeleton, memory, global);
    double* values = fitted.data() + e * row_size;
    const double* previous = e > 0 ? values - row_size : nullptr;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      int column = bvh.joints[joint_index[j]].first_channel;
      if (joints[j].parent < 0)
        for (int axis = 0; axis < 3; ++axis) values[column++] = p(axis, J(Joint::Pelvis));
      const Matrix3d local = joints[j].parent < 0 ? global[j] : global[joints[j].parent].transpose() * global[j];
      const Vector3d euler = EulerZXY(local);
      for (int k = 0; k < 3; ++k, ++column)
        values[column] = previous ? Unwrap(euler[k], previous[column]) : euler[k];
    }
  }
  // A long track's poses, fitted rows and motion are each tens of MB: free the poses, and
  // when every frame has an estimate the fitted rows are the motion.
  std::vector<Pose>().swap(estimated);
  if (fitted.size() == static_cast<std::size_t>(bvh.num_frames) * row_size) {
    bvh.motion = std::move(fitted);
    return bvh;
  }
  bvh.motion.resize(static_cast<std::size_t>(bvh.num_frames) * row_size);
  for (int f = 0; f < bvh.num_frames; ++f)
    std::copy_n(fitted.data() + static_cast<std::size_t>(source_row[f]) * row_size, row_size,
                bvh.motion.data() + static_cast<std::size_t>(f) * row_size);
  return bvh;
}

void WriteBvh(const std::string& path, const Bvh& bvh) {
  std::vector<std::vector<int>> children(bvh.joints.size());
  for (std::size_t j = 0; j < bvh.joints.size(); ++j)
    if (bvh.joints[j].parent >= 0) children[bvh.joints[j].parent].push_back(static_cast<int>(j));
  // Channel columns in the order the hierarchy is written (depth first).
  std::vector<int> columns;
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    for (std::size_t c = 0; c < bvh.joints[j].channels.size(); ++c) columns.push_back(bvh.joints[j].first_channel + static_cast<int>(c));
    for (auto it = children[j].rbegin(); it != children[j].rend(); ++it) stack.push_back(*it);
  }

  // Streamed to the partial file line by line: the text of a long track (20 minutes at
  // 30 frames/s is about 20 MB) is never held in memory whole.
  const std::string partial = PartialPath(path);
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw Error(path + ": cannot write (" + partial + " cannot be created; does the folder exist?)");
    out << "HIERARCHY\n";
    WriteJoint(out, bvh, children, 0, 0);
    out << "MOTION\nFrames: " << bvh.num_frames << "\nFrame Time: " << FormatNumber(bvh.frame_time, 9) << "\n";
    std::string line;
    for (int f = 0; f < bvh.num_frames && out; ++f) {
      const std::span<const double> values = bvh.Frame(f);
      line.clear();
      for (std::size_t k = 0; k < columns.size(); ++k) {
        if (k) line += ' ';
        line += FormatNumber(values[columns[k]]);
      }
      line += '\n';
      out << line;
    }
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(partial, ignored);
      throw Error(path + ": writing failed (disk full?); " + partial + " removed");
    }
  }
  CommitPartialFile(partial, path);
}

void WriteBvh(const std::string& path, const PoseSequence& world_poses_mm, double fps, const BvhExportOptions& options) {
  WriteBvh(path, FitBvh(world_poses_mm, fps, options));
}

}  // namespace hdtrack
