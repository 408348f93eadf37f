// Forward kinematics, joint-name mapping, units, world frame, resampling and the
// body-centred heading-normalised pose frame. Conventions: see mocap.h.
#include "hdtrack/core/io/mocap.h"

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/util/stats.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <Eigen/Eigenvalues>
#include <sstream>

namespace hdtrack {
namespace {

// ---------------------------------------------------------------------------
// Forward kinematics

Eigen::Matrix3d AxisRotation(int axis, double degrees) {
  const double radians = degrees * (std::numbers::pi / 180.0);
  const double c = std::cos(radians), s = std::sin(radians);
  Eigen::Matrix3d r;
  switch (axis) {
    case 0: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case 1: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

// Local transform of one joint: t = offset with position channels replacing their
// component; R = product of the rotation channels in file order. `values` points at
// the joint's first channel, or is null for the rest pose.
void LocalTransform(const BvhJoint& joint, const double* values, Eigen::Vector3d& t, Eigen::Matrix3d& r) {
  t = joint.offset;
  r.setIdentity();
  if (!values) return;
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    const int kind = static_cast<int>(joint.channels[c]);
    if (kind < 3) t[kind] = values[c];
    else r = r * AxisRotation(kind - 3, values[c]);
  }
}

void ChainTransforms(const Bvh& bvh, std::span<const double> frame, BvhPose& out) {
  const std::size_t n = bvh.joints.size();
  out.position.resize(n);
  out.rotation.resize(n);
  Eigen::Vector3d t;
  Eigen::Matrix3d r;
  for (std::size_t j = 0; j < n; ++j) {
    const BvhJoint& joint = bvh.joints[j];
    LocalTransform(joint, frame.empty() ? nullptr : frame.data() + joint.first_channel, t, r);
    if (joint.parent < 0) {
      out.position[j] = t;
      out.rotation[j] = r;
    } else {
      const Eigen::Matrix3d& parent_rotation = out.rotation[joint.parent];
      out.position[j] = out.position[joint.parent] + parent_rotation * t;
      out.rotation[j] = parent_rotation * r;
    }
  }
}

// ---------------------------------------------------------------------------
// Joint-name conventions

struct Convention {
  std::string_view name;
  bool landmarks_at_joints;
  std::array<std::string_view, kNumJoints> joints;  // in Joint order, names without namespace prefix;
                                                    // "" = the hip midpoint (pelvis only)
  std::vector<std::string_view> signature;          // further names that tell it apart
};

// Joint order: pelvis, l_hip, l_knee, l_ankle, l_toe, r_hip, r_knee, r_ankle, r_toe,
// thorax, neck, head, l_shoulder, l_elbow, l_wrist, r_shoulder, r_elbow, r_wrist.
const std::array<Convention, 5>& Conventions() {
  static const std::array<Convention, 5> conventions = {{
      // hdtrack's own BVH export (bvh_export.h): joints named after the landmarks.
      {"hdtrack", true,
       {"pelvis", "l_hip", "l_knee", "l_ankle", "l_toe", "r_hip", "r_knee", "r_ankle", "r_toe", "thorax", "neck",
        "head", "l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist"},
       {"spine", "l_collar", "r_collar"}},
      {"bandai-namco", false,
       {"", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L", "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R",
        "Chest", "Neck", "Head", "UpperArm_L", "LowerArm_L", "Hand_L", "UpperArm_R", "LowerArm_R", "Hand_R"},
       {"Hips", "Shoulder_L", "Shoulder_R"}},
      {"cmu", false,
       {"", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg", "RightLeg", "RightFoot",
        "RightToeBase", "Spine", "Neck1", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm",
        "RightHand"},
       {"Hips", "LHipJoint", "LowerBack", "Neck"}},
      {"mixamo", false,
       {"", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg", "RightLeg", "RightFoot",
        "RightToeBase", "Spine1", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm",
        "RightHand"},
       {"Hips", "Spine2"}},
      {"lafan1", false,
       {"", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToe", "RightUpLeg", "RightLeg", "RightFoot", "RightToe",
        "Spine1", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm", "RightHand"},
       {"Hips", "Spine2"}},
  }};
  return conventions;
}

// "mixamorig1:LeftArm" -> "LeftArm"; also "mixamorig_LeftArm", as some tools
// rewrite the ':' of Mixamo names.
std::string_view WithoutNamespace(std::string_view name) {
  const std::size_t colon = name.rfind(':');
  if (colon != std::string_view::npos) return name.substr(colon + 1);
  if (name.starts_with("mixamorig")) {
    const std::size_t underscore = name.find('_');
    if (underscore != std::string_view::npos) return name.substr(underscore + 1);
  }
  return name;
}

int FindJointIgnoringNamespace(const Bvh& bvh, std::string_view name) {
  for (std::size_t j = 0; j < bvh.joints.size(); ++j)
    if (!bvh.joints[j].end_site && WithoutNamespace(bvh.joints[j].name) == name) return static_cast<int>(j);
  return -1;
}

// ---------------------------------------------------------------------------
// Landmarks in BVH units and axes, before units and the world frame are known

struct RawLandmarks {
  std::vector<Pose> poses;                    // head column holds the Head joint itself
  std::vector<Eigen::Vector3d> head_axis;     // unit head axis in the BVH world, per frame
};

// Unit direction, in the head joint's frame, along which the head-sphere centre
// lies: towards a child of useful length (End Site or HeadTop_End), else the
// continuation of the head's own bone (its offset, or an ancestor's when zero).
Eigen::Vector3d HeadAxisInHeadFrame(const Bvh& bvh, int head) {
  double own_length = bvh.joints[head].offset.norm();
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    const BvhJoint& child = bvh.joints[j];
    if (child.parent == head && child.offset.norm() > 0.25 * own_length && child.offset.norm() > 0)
      return child.offset.normalized();
  }
  for (int j = head; j >= 0; j = bvh.joints[j].parent)
    if (bvh.joints[j].offset.norm() > 0) return bvh.joints[j].offset.normalized();
  return Eigen::Vector3d::UnitY();
}

RawLandmarks ExtractRawLandmarks(const Bvh& bvh, const JointMapping& mapping, int first_frame) {
  RawLandmarks raw;
  const int head = mapping.bvh_joint[J(Joint::Head)];
  const Eigen::Vector3d head_axis = HeadAxisInHeadFrame(bvh, head);
  const int frames = std::max(0, bvh.num_frames - first_frame);
  raw.poses.resize(frames);
  raw.head_axis.resize(frames);
  BvhPose fk;
  for (int f = 0; f < frames; ++f) {
    BvhForwardKinematics(bvh, first_frame + f, fk);
    for (int j = 0; j < kNumJoints; ++j)
      if (mapping.bvh_joint[j] != kHipMidpoint) raw.poses[f].col(j) = fk.position[mapping.bvh_joint[j]];
    if (mapping.bvh_joint[J(Joint::Pelvis)] == kHipMidpoint)
      raw.poses[f].col(J(Joint::Pelvis)) = HipMidpoint(raw.poses[f]);
    // Absurd values would turn into inf/NaN further on (and NaN breaks sorting).
    if (!(raw.poses[f].cwiseAbs().maxCoeff() < 1e9))
      throw ErrorAt(bvh.path, bvh.motion_line + first_frame + f,
                    "joint positions out of range (beyond 1e9 units) in frame " + std::to_string(first_frame + f));
    raw.head_axis[f] = fk.rotation[head] * head_axis;
  }
  return raw;
}

constexpr std::array<Joint, 4> kFootJoints = {Joint::LAnkle, Joint::LToe, Joint::RAnkle, Joint::RToe};

double LowestFootHeight(const std::vector<Pose>& poses, int up_axis) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Pose& pose : poses)
    for (Joint foot : kFootJoints) lowest = std::min(lowest, pose(up_axis, J(foot)));
  return lowest;
}

// Rough stature in BVH units (Y up), only to choose the unit: the median height of
// the head landmark above the clip's lowest foot point over its usual share of
// stature (a Head joint sits at about 1 - 2 x 0.06 = 0.88 of stature).
double RoughStatureUnits(const RawLandmarks& raw, bool landmarks_at_joints) {
  constexpr int kBvhUp = 1;
  const double ground = LowestFootHeight(raw.poses, kBvhUp);
  std::vector<double> head_heights;
  head_heights.reserve(raw.poses.size());
  for (const Pose& pose : raw.poses) head_heights.push_back(pose(kBvhUp, J(Joint::Head)) - ground);
  const double share = landmarks_at_joints ? 1.0 - kHeadRadiusFraction
                                           : 1.0 - kHeadRadiusFraction - kHeadCentreFraction;
  return Median(std::move(head_heights)) / share;
}

double MedianDistance(const PoseSequence& poses, Joint a, Joint b) {
  std::vector<double> lengths;
  lengths.reserve(poses.size());
  for (const Pose& pose : poses) lengths.push_back((pose.col(J(a)) - pose.col(J(b))).norm());
  return Median(std::move(lengths));
}


struct Unit { std::string_view name; double mm; };
constexpr std::array<Unit, 5> kCandidateUnits = {{
    {"mm", 1.0}, {"cm", 10.0}, {"inch", 25.4}, {"cmu", 25.4 / 0.45}, {"m", 1000.0}}};

std::string FormatMm(double mm) {
  std::ostringstream text;
  text.setf(std::ios::fixed);
  text.precision(0);
  text << mm << " mm";
  return text.str();
}

bool PlausibleStature(double mm) { return mm >= kMinStatureMm && mm <= kMaxStatureMm; }

// Chooses mm per unit (given, or detected from the rough stature); Error when no
// candidate unit gives a plausible stature.
void ChooseUnits(const std::string& path, double rough_stature_units, double given_mm_per_unit, MocapClip& clip) {
  if (!(rough_stature_units > 0) || !std::isfinite(rough_stature_units))
    throw Error(path + ": cannot measure the stature (head not above the feet)");
  if (given_mm_per_unit > 0) {
    clip.mm_per_unit = given_mm_per_unit;
    clip.unit = "given";
    return;
  }
  for (const Unit& unit : kCandidateUnits) {
    if (PlausibleStature(rough_stature_units * unit.mm)) {
      clip.mm_per_unit = unit.mm;
      clip.unit = std::string(unit.name);
      return;
    }
  }
  std::ostringstream message;
  message << path << ": implausible stature: " << rough_stature_units << " BVH units is not "
          << FormatMm(kMinStatureMm) << " to " << FormatMm(kMaxStatureMm)
          << " in any of mm, cm, inches, CMU units (1/0.45 inch) or metres; give the scale in MocapOptions::mm_per_unit";
  throw Error(message.str());
}

void CheckStature(const std::string& path, const MocapClip& clip) {
  if (PlausibleStature(clip.stature_mm)) return;
  std::ostringstream message;
  message << path << ": implausible stature " << FormatMm(clip.stature_mm) << " with " << clip.mm_per_unit
          << " mm per unit (" << clip.unit << "); expected " << FormatMm(kMinStatureMm) << " to "
          << FormatMm(kMaxStatureMm) << (clip.unit == "given" ? "; check MocapOptions::mm_per_unit" : "");
  throw Error(message.str());
}

// Frame rates are written rounded (".0083333"); snap to a whole rate when within 0.01 %.
double FrameRate(double frame_time) {
  const double fps = 1.0 / frame_time;
  const double whole = std::round(fps);
  return (whole > 0 && std::abs(fps - whole) < 1e-4 * whole) ? whole : fps;
}

// The capture floor is not always level (CMU cgspeed walks climb ~1 degree). Fits
// z = a + b s + c t to each frame's lowest foot point, with (s, t) the horizontal
// coordinates along the principal axes of those points; a slope is fitted only
// along an axis the points span by more than 1 m (across a straight walk the left
// and right feet alternate, and their different joint heights would fake a tilt).
// Refitted on the lower half of the residuals (frames where that foot really is on
// the floor); the clip is then rotated rigidly (bone lengths kept) so the plane is
// horizontal. Tilts above 5 degrees are left alone (a ramp, not a calibration error).
// Returns the rotation applied (identity when none).
Eigen::Matrix3d LevelFloor(PoseSequence& poses, const std::string& path) {
  const Eigen::Matrix3d none = Eigen::Matrix3d::Identity();
  if (poses.size() < 10) return none;
  std::vector<Eigen::Vector3d> lowest;
  lowest.reserve(poses.size());
  for (const Pose& pose : poses) {
    int best = J(kFootJoints[0]);
    for (Joint foot : kFootJoints)
      if (pose(2, J(foot)) < pose(2, best)) best = J(foot);
    lowest.push_back(pose.col(best));
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& q : lowest) centroid += q;
  centroid /= static_cast<double>(lowest.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& q : lowest) scatter += (q - centroid).head<2>() * (q - centroid).head<2>().transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> axes(scatter);
  std::array<Eigen::Vector2d, 2> axis = {axes.eigenvectors().col(1), axes.eigenvectors().col(0)};
  std::array<bool, 2> fit_slope{};
  for (int a = 0; a < 2; ++a) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3d& q : lowest) {
      const double s = axis[a].dot((q - centroid).head<2>());
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    fit_slope[a] = hi - lo > 1000.0;
  }
  if (!fit_slope[0] && !fit_slope[1]) return none;

  auto design = [&](const Eigen::Vector3d& q) {
    const Eigen::Vector2d d = (q - centroid).head<2>();
    return Eigen::Vector3d(1.0, fit_slope[0] ? axis[0].dot(d) : 0.0, fit_slope[1] ? axis[1].dot(d) : 0.0);
  };
  std::vector<char> used(lowest.size(), 1);
  Eigen::Vector3d plane = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Identity() * 1e-9;
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < lowest.size(); ++i) {
      if (!used[i]) continue;
      const Eigen::Vector3d row = design(lowest[i]);
      normal += row * row.transpose();
      rhs += row * lowest[i].z();
    }
    plane = normal.ldlt().solve(rhs);
    std::vector<double> residuals(lowest.size());
    for (std::size_t i = 0; i < lowest.size(); ++i) residuals[i] = lowest[i].z() - design(lowest[i]).dot(plane);
    const double median = Median(residuals);
    for (std::size_t i = 0; i < lowest.size(); ++i) used[i] = residuals[i] <= median;
  }
  // Gradient of the floor height in world xy, then its upward normal.
  const Eigen::Vector2d gradient = plane[1] * axis[0] + plane[2] * axis[1];
  const Eigen::Vector3d up = Eigen::Vector3d(-gradient.x(), -gradient.y(), 1.0).normalized();
  const double tilt_degrees = std::acos(std::clamp(up.z(), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  if (tilt_degrees > 5.0) {
    LogVerbose(path + ": floor not levelled (tilt " + std::to_string(tilt_degrees) + " degrees looks like a slope)");
    return none;
  }
  const Eigen::Matrix3d level = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (Pose& pose : poses) pose = (level * (pose.colwise() - centroid)).colwise() + centroid;
  LogVerbose(path + ": floor levelled by " + std::to_string(tilt_degrees) + " degrees");
  return level;
}

bool IsWhole(double value) { return std::abs(value - std::round(value)) < 1e-9; }

std::string TrimmedCopy(std::string_view text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return std::string(text.substr(begin, end - begin));
}

}  // namespace

// Standing height from the skeleton, independent of the walking style (a stooped
// "old" or "tired" walk gives the same stature as an upright one):
//   H = ankle height + shank + thigh + pelvis above the hip joints (0 but when a
//       mapping file names a pelvis joint)
//       + pelvis-thorax + thorax-neck + neck-head centre + head radius (r H),
// with segment lengths as medians over the clip (legs: mean of both sides), the
// ankle height as the 5th percentile of the lower ankle's height (foot flat; poses
// not on a floor: the median height above each pose's lowest foot landmark), and
// the head centre = Head joint + c H along the head axis, so
//   H = (chain + median |head_joint + c H a - neck|) / (1 - r),
// solved by fixed-point iteration (a contraction with factor c / (1 - r) ~ 0.06).
// Poses: world mm, feet on the ground, head column = Head joint (or the head
// centre itself when landmarks_at_joints).
double StatureMm(const PoseSequence& poses, const std::vector<Eigen::Vector3d>& head_axis, bool landmarks_at_joints,
                 StatureGround ground) {
  std::vector<double> ankle_heights, pelvis_above_hips;
  for (const Pose& p : poses) {
    double ground_z = 0;  // StatureGround::Floor
    if (ground == StatureGround::EachPose)
      ground_z = std::min({p(2, J(Joint::LAnkle)), p(2, J(Joint::LToe)), p(2, J(Joint::RAnkle)), p(2, J(Joint::RToe))});
    ankle_heights.push_back(std::min(p(2, J(Joint::LAnkle)), p(2, J(Joint::RAnkle))) - ground_z);
    pelvis_above_hips.push_back(p(2, J(Joint::Pelvis)) - 0.5 * (p(2, J(Joint::LHip)) + p(2, J(Joint::RHip))));
  }
  const double legs = 0.5 * (MedianDistance(poses, Joint::LAnkle, Joint::LKnee) + MedianDistance(poses, Joint::LKnee, Joint::LHip) +
                             MedianDistance(poses, Joint::RAnkle, Joint::RKnee) + MedianDistance(poses, Joint::RKnee, Joint::RHip));
  const double ankle_height =
      ground == StatureGround::Floor ? Quantile(ankle_heights, 0.05) : Median(ankle_heights);
  const double chain = ankle_height + legs + Median(pelvis_above_hips) +
                       MedianDistance(poses, Joint::Pelvis, Joint::Thorax) + MedianDistance(poses, Joint::Thorax, Joint::Neck);
  std::vector<double> neck_to_head(poses.size());
  auto neck_to_head_centre = [&](double stature) {
    const double shift = landmarks_at_joints ? 0.0 : kHeadCentreFraction * stature;
    for (std::size_t f = 0; f < poses.size(); ++f) {
      const Eigen::Vector3d head = landmarks_at_joints ? Eigen::Vector3d(poses[f].col(J(Joint::Head)))
                                                       : Eigen::Vector3d(poses[f].col(J(Joint::Head)) + shift * head_axis[f]);
      neck_to_head[f] = (head - poses[f].col(J(Joint::Neck))).norm();
    }
    return Median(neck_to_head);
  };
  double stature = (chain + neck_to_head_centre(0.0)) / (1.0 - kHeadRadiusFraction - kHeadCentreFraction);
  for (int iteration = 0; iteration < (landmarks_at_joints ? 1 : 8); ++iteration)
    stature = (chain + neck_to_head_centre(stature)) / (1.0 - kHeadRadiusFraction);
  return stature;
}

// ---------------------------------------------------------------------------

void BvhForwardKinematics(const Bvh& bvh, int frame, BvhPose& out) {
  if (frame < 0 || frame >= bvh.num_frames)
    throw Error(bvh.path + ": frame " + std::to_string(frame) + " out of range (0.." +
                std::to_string(bvh.num_frames - 1) + ")");
  ChainTransforms(bvh, bvh.Frame(frame), out);
}

void BvhRestPose(const Bvh& bvh, BvhPose& out) { ChainTransforms(bvh, {}, out); }

JointMapping DetectJointMapping(const Bvh& bvh) {
  std::string_view closest;
  std::vector<std::string_view> closest_missing;
  std::size_t fewest_missing = std::numeric_limits<std::size_t>::max();
  for (const Convention& convention : Conventions()) {
    JointMapping mapping;
    mapping.convention = std::string(convention.name);
    mapping.landmarks_at_joints = convention.landmarks_at_joints;
    std::vector<std::string_view> missing;
    for (int j = 0; j < kNumJoints; ++j) {
      if (convention.joints[j].empty()) {
        mapping.bvh_joint[j] = kHipMidpoint;
        continue;
      }
      mapping.bvh_joint[j] = FindJointIgnoringNamespace(bvh, convention.joints[j]);
      if (mapping.bvh_joint[j] < 0) missing.push_back(convention.joints[j]);
    }
    for (std::string_view name : convention.signature)
      if (FindJointIgnoringNamespace(bvh, name) < 0) missing.push_back(name);
    if (missing.empty()) return mapping;
    if (missing.size() < fewest_missing) {
      fewest_missing = missing.size();
      closest = convention.name;
      closest_missing = std::move(missing);
    }
  }
  std::string message = bvh.path + ": unknown joint naming (not CMU, Bandai Namco, Mixamo or LAFAN1); closest is " +
                        std::string(closest) + ", which lacks";
  for (std::string_view name : closest_missing) message += " " + std::string(name);
  message += "; give a mapping file (lines `canonical_name bvh_joint_name`)";
  throw Error(message);
}

JointMapping LoadJointMapping(const std::string& mapping_file, const Bvh& bvh) {
  std::ifstream in(mapping_file);
  if (!in) throw Error(mapping_file + ": cannot open joint mapping file");
  JointMapping mapping;
  mapping.convention = "mapping file " + mapping_file;
  mapping.bvh_joint.fill(-1);
  std::array<int, kNumJoints> defined_at{};
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    const std::string content = TrimmedCopy(std::string_view(line).substr(0, line.find('#')));
    if (content.empty()) continue;
    const std::size_t split = content.find_first_of(" \t");
    if (split == std::string::npos)
      throw ErrorAt(mapping_file, line_number, "expected `canonical_name bvh_joint_name`, found '" + content + "'");
    const std::string canonical = content.substr(0, split);
    const std::string bvh_name = TrimmedCopy(std::string_view(content).substr(split));
    const int joint = JointFromName(canonical);
    if (joint < 0) {
      std::string names;
      for (int j = 0; j < kNumJoints; ++j) names += (j ? ", " : "") + std::string(JointName(j));
      throw ErrorAt(mapping_file, line_number, "unknown landmark '" + canonical + "' (expected one of " + names + ")");
    }
    if (mapping.bvh_joint[joint] >= 0)
      throw ErrorAt(mapping_file, line_number,
                    "landmark '" + canonical + "' already mapped at line " + std::to_string(defined_at[joint]));
    int index = bvh.FindJoint(bvh_name);
    if (index < 0) index = FindJointIgnoringNamespace(bvh, bvh_name);
    if (index < 0) throw ErrorAt(mapping_file, line_number, "joint '" + bvh_name + "' is not in " + bvh.path);
    mapping.bvh_joint[joint] = index;
    defined_at[joint] = line_number;
  }
  if (mapping.bvh_joint[J(Joint::Pelvis)] < 0) mapping.bvh_joint[J(Joint::Pelvis)] = kHipMidpoint;
  std::string missing;
  for (int j = 0; j < kNumJoints; ++j)
    if (mapping.bvh_joint[j] < 0 && j != J(Joint::Pelvis)) missing += " " + std::string(JointName(j));
  if (!missing.empty()) throw Error(mapping_file + ": landmarks not mapped:" + missing);
  return mapping;
}

bool HasReferenceFirstFrame(const Bvh& bvh) {
  if (bvh.num_frames < 2) return false;
  auto rotations_whole = [&](int frame, bool& any_nonzero) {
    const std::span<const double> values = bvh.Frame(frame);
    any_nonzero = false;
    for (const BvhJoint& joint : bvh.joints)
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        if (static_cast<int>(joint.channels[c]) < 3) continue;
        const double v = values[joint.first_channel + c];
        if (!IsWhole(v)) return false;
        any_nonzero = any_nonzero || v != 0;
      }
    return true;
  };
  bool first_nonzero = false, second_nonzero = false;
  return rotations_whole(0, first_nonzero) && first_nonzero && !rotations_whole(1, second_nonzero);
}

MocapClip BvhToClip(const Bvh& bvh, const MocapOptions& options) {
  MocapClip clip;
  clip.source = bvh.path;
  const JointMapping mapping =
      options.mapping_file.empty() ? DetectJointMapping(bvh) : LoadJointMapping(options.mapping_file, bvh);
  clip.convention = mapping.convention;
  clip.dropped_reference_frame = HasReferenceFirstFrame(bvh);
  const int first_frame = clip.dropped_reference_frame ? 1 : 0;
  if (bvh.num_frames - first_frame < 1) throw Error(bvh.path + ": no motion frames");

  RawLandmarks raw = ExtractRawLandmarks(bvh, mapping, first_frame);
  ChooseUnits(bvh.path, RoughStatureUnits(raw, mapping.landmarks_at_joints), options.mm_per_unit, clip);

  // BVH (x, y, z) -> world (z, x, y) in mm; head axes likewise (directions only).
  clip.poses.resize(raw.poses.size());
  std::vector<Eigen::Vector3d> head_axis(raw.poses.size());
  for (std::size_t f = 0; f < raw.poses.size(); ++f) {
    const Pose& bvh_pose = raw.poses[f];
    Pose& world = clip.poses[f];
    world.row(0) = bvh_pose.row(2);
    world.row(1) = bvh_pose.row(0);
    world.row(2) = bvh_pose.row(1);
    world *= clip.mm_per_unit;
    head_axis[f] = Eigen::Vector3d(raw.head_axis[f].z(), raw.head_axis[f].x(), raw.head_axis[f].y());
  }
  if (!mapping.landmarks_at_joints) {
    const Eigen::Matrix3d level = LevelFloor(clip.poses, bvh.path);
    for (Eigen::Vector3d& axis : head_axis) axis = level * axis;
    const double ground = LowestFootHeight(clip.poses, 2);
    for (Pose& pose : clip.poses) pose.row(2).array() -= ground;
  }
  clip.stature_mm = StatureMm(clip.poses, head_axis, mapping.landmarks_at_joints);
  CheckStature(bvh.path, clip);
  if (!mapping.landmarks_at_joints)
    for (std::size_t f = 0; f < clip.poses.size(); ++f)
      clip.poses[f].col(J(Joint::Head)) += kHeadCentreFraction * clip.stature_mm * head_axis[f];

  clip.fps = FrameRate(bvh.frame_time);
  if (options.target_fps > 0 && std::abs(options.target_fps - clip.fps) > 1e-9 * clip.fps) {
    clip.poses = ResamplePoses(clip.poses, clip.fps, options.target_fps);
    clip.fps = options.target_fps;
  }
  return clip;
}

MocapClip LoadBvhClip(const std::string& path, const MocapOptions& options) {
  return BvhToClip(ParseBvh(path), options);
}

std::vector<std::string> FindMocapFiles(const std::vector<std::string>& files_or_folders) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  auto is_bvh = [](const fs::path& path) {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return extension == ".bvh";
  };
  for (const std::string& item : files_or_folders) {
    std::error_code error;
    const fs::file_status status = fs::status(item, error);
    if (!fs::exists(status)) throw Error(item + ": no such file or folder");
    if (fs::is_directory(status)) {
      for (const fs::directory_entry& entry :
           fs::recursive_directory_iterator(item, fs::directory_options::follow_directory_symlink))
        if (entry.is_regular_file() && is_bvh(entry.path())) files.push_back(entry.path().string());
    } else {
      files.push_back(item);
    }
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  if (files.empty()) {
    std::string list;
    for (const std::string& item : files_or_folders) list += (list.empty() ? "" : ", ") + item;
    throw Error("no .bvh files found in " + (list.empty() ? std::string("(no paths given)") : list));
  }
  return files;
}

PoseSequence ResamplePoses(const PoseSequence& poses, double source_fps, double target_fps) {
  if (poses.empty() || !(source_fps > 0) || !(target_fps > 0)) return poses;
  const double duration = static_cast<double>(poses.size() - 1) / source_fps;
  const auto count = static_cast<std::size_t>(std::floor(duration * target_fps + 1e-9)) + 1;
  PoseSequence resampled(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double source_index = static_cast<double>(k) * source_fps / target_fps;
    const auto below = std::min(static_cast<std::size_t>(std::floor(source_index + 1e-9)), poses.size() - 1);
    const std::size_t above = std::min(below + 1, poses.size() - 1);
    const double w = std::clamp(source_index - static_cast<double>(below), 0.0, 1.0);
    resampled[k] = (1.0 - w) * poses[below] + w * poses[above];
  }
  return resampled;
}

// ---------------------------------------------------------------------------
// Heading

double PoseHeading(const Pose& pose) {
  auto unit_xy = [](const Eigen::Vector3d& v) -> Eigen::Vector2d {
    const Eigen::Vector2d xy = v.head<2>();
    const double n = xy.norm();
    return n > 0 ? Eigen::Vector2d(xy / n) : Eigen::Vector2d::Zero();
  };
  const Eigen::Vector2d left = unit_xy(pose.col(J(Joint::LHip)) - pose.col(J(Joint::RHip))) +
                               unit_xy(pose.col(J(Joint::LShoulder)) - pose.col(J(Joint::RShoulder)));
  // forward = left x up = (l_y, -l_x, 0)
  if (left.squaredNorm() == 0) return 0.0;
  return std::atan2(-left.x(), left.y());
}

double WalkingHeading(std::span<const Pose> poses, double min_travel_mm) {
  const Eigen::Vector2d travel = (poses.back().col(J(Joint::Pelvis)) - poses.front().col(J(Joint::Pelvis))).head<2>();
  if (travel.norm() >= min_travel_mm) return std::atan2(travel.y(), travel.x());
  return PoseHeading(poses[poses.size() / 2]);
}

Eigen::Matrix3d HeadingRotation(double heading) {
  return Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Pose NormalisePose(const Pose& world_pose) {
  const double heading = PoseHeading(world_pose);
  const double c = std::cos(heading), s = std::sin(heading);
  const Eigen::Vector3d pelvis = world_pose.col(J(Joint::Pelvis));
  Pose out;
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d d = world_pose.col(j) - pelvis;
    // Rz(-heading) * d
    out(0, j) = c * d.x() + s * d.y();
    out(1, j) = -s * d.x() + c * d.y();
    out(2, j) = d.z();
  }
  return out;
}

void PlacePose(const Pose& normalised_pose, const Eigen::Vector3d& pelvis, double heading, Pose& out) {
  const double c = std::cos(heading), s = std::sin(heading);
  for (int j = 0; j < kNumJoints; ++j) {
    const double x = normalised_pose(0, j), y = normalised_pose(1, j);
    out(0, j) = c * x - s * y + pelvis.x();
    out(1, j) = s * x + c * y + pelvis.y();
    out(2, j) = normalised_pose(2, j) + pelvis.z();
  }
}

Pose PlacePose(const Pose& normalised_pose, const Eigen::Vector3d& pelvis, double heading) {
  Pose out;
  PlacePose(normalised_pose, pelvis, heading, out);
  return out;
}

PoseSequence NormalisePoses(const PoseSequence& world_poses) {
  PoseSequence out;
  out.reserve(world_poses.size());
  for (const Pose& pose : world_poses) out.push_back(NormalisePose(pose));
  return out;
}

}  // namespace hdtrack
