#include "hdtrack/core/model/augment.h"

#include <algorithm>
#include <map>
#include <numbers>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "hdtrack/core/body/body_build.h"
#include "hdtrack/core/util/error.h"

namespace hdtrack {
namespace {

constexpr std::array<Joint, 3> kLeftArmJoints = {Joint::LShoulder, Joint::LElbow, Joint::LWrist};
constexpr std::array<Joint, 3> kRightArmJoints = {Joint::RShoulder, Joint::RElbow, Joint::RWrist};
constexpr std::array<Joint, 4> kLeftLegJoints = {Joint::LHip, Joint::LKnee, Joint::LAnkle, Joint::LToe};
constexpr std::array<Joint, 4> kRightLegJoints = {Joint::RHip, Joint::RKnee, Joint::RAnkle, Joint::RToe};
constexpr std::array<Joint, 8> kAboveThorax = {Joint::Neck,      Joint::Head,   Joint::LShoulder, Joint::LElbow,
                                               Joint::LWrist,    Joint::RShoulder, Joint::RElbow, Joint::RWrist};
constexpr std::array<Joint, 9> kTrunk = {Joint::Thorax,    Joint::Neck,      Joint::Head,   Joint::LShoulder, Joint::LElbow,
                                         Joint::LWrist,    Joint::RShoulder, Joint::RElbow, Joint::RWrist};

template <std::size_t N>
void Translate(Pose& pose, const std::array<Joint, N>& joints, const Eigen::Vector3d& by) {
  for (Joint j : joints) pose.col(J(j)) += by;
}

// Each joint's counterpart on the other side (itself on the midline), in Joint order.
constexpr std::array<int, kNumJoints> kMirrorJoint = {0, 5, 6, 7, 8, 1, 2, 3, 4, 9, 10, 11, 15, 16, 17, 12, 13, 14};

// Rotates the joints about the body's left (+y) axis through `pivot`: forward > 0
// tips the up direction towards +x.
template <std::size_t N>
void Tip(Pose& pose, const std::array<Joint, N>& joints, const Eigen::Vector3d pivot, double degrees) {
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(degrees * std::numbers::pi / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (Joint j : joints) pose.col(J(j)) = pivot + rotation * (pose.col(J(j)) - pivot);
}

// Unit vector from the right joint to the left one (the body's own left).
Eigen::Vector3d Leftward(const Pose& pose, Joint left, Joint right) {
  const Eigen::Vector3d across = pose.col(J(left)) - pose.col(J(right));
  const double length = across.norm();
  return length > 1e-9 ? Eigen::Vector3d(across / length) : Eigen::Vector3d::UnitY();
}

}  // namespace

Pose VaryBody(const Pose& normalised, const BodyVariation& v) {
  Pose pose = normalised;
  const Eigen::Vector3d shoulders = v.shoulder_widening_mm * Leftward(pose, Joint::LShoulder, Joint::RShoulder);
  Translate(pose, kLeftArmJoints, shoulders);
  Translate(pose, kRightArmJoints, -shoulders);
  const Eigen::Vector3d hips = v.hip_widening_mm * Leftward(pose, Joint::LHip, Joint::RHip);
  Translate(pose, kLeftLegJoints, hips);
  Translate(pose, kRightLegJoints, -hips);  // the hip midpoint, the pelvis, stays

  Tip(pose, kTrunk, pose.col(J(Joint::Pelvis)), v.lean_deg);
  Tip(pose, kAboveThorax, Eigen::Vector3d(pose.col(J(Joint::Thorax))), v.stoop_deg);
  return pose;
}

Pose MirrorPose(const Pose& normalised) {
  Pose mirrored = normalised;
  for (int j = 0; j < kNumJoints; ++j) {
    mirrored.col(j) = normalised.col(kMirrorJoint[j]);
    mirrored(1, j) = -mirrored(1, j);
  }
  return mirrored;
}

namespace {

// Each captured clip on up to options.other_bodies builds of other bodies (one build per
// body: the median bone lengths over all its clips' frames), drawn without replacement.
template <typename CopyOf>
void AppendOtherBodies(const std::vector<TrainingClip>& clips, const AugmentOptions& options, std::mt19937_64& rng,
                       CopyOf copy_of, std::vector<TrainingClip>& out) {
  if (options.other_bodies <= 0) return;
  std::map<int, PoseSequence> frames_of_body;
  for (const TrainingClip& clip : clips) {
    if (clip.body < 0) throw Error("augmentation onto other bodies: " + clip.source + " has no body id");
    PoseSequence& frames = frames_of_body[clip.body];
    frames.insert(frames.end(), clip.poses.begin(), clip.poses.end());
  }
  std::map<int, BoneLengths> build_of_body;
  for (const auto& [body, frames] : frames_of_body) build_of_body[body] = MedianBoneLengths(frames);
  for (const TrainingClip& clip : clips) {
    std::vector<int> others;
    for (const auto& [body, build] : build_of_body)
      if (body != clip.body) others.push_back(body);
    std::shuffle(others.begin(), others.end(), rng);
    others.resize(std::min(others.size(), static_cast<std::size_t>(options.other_bodies)));
    for (int body : others) {
      const BoneLengths& build = build_of_body.at(body);
      TrainingClip copy = copy_of(clip, " (on body " + std::to_string(body) + ")", clip.trains_root,
                                  [&](const Pose& pose) { return Retarget(pose, build); });
      copy.body = body;
      out.push_back(std::move(copy));
    }
  }
}

}  // namespace

std::vector<TrainingClip> AugmentClips(const std::vector<TrainingClip>& clips, const std::vector<double>& statures_mm,
                                       const AugmentOptions& options) {
  if (statures_mm.size() != clips.size()) throw Error("AugmentClips: one stature per clip expected");
  if (options.copies < 0) throw Error("augmentation: the number of copies must not be negative");
  // A copy of `base` with every pose passed through `vary`.
  auto copy_of = [](const TrainingClip& base, const std::string& suffix, bool trains_root, auto vary) {
    TrainingClip out{base.source + suffix, {}, trains_root, base.body};
    out.poses.reserve(base.poses.size());
    for (const Pose& pose : base.poses) out.poses.push_back(vary(pose));
    return out;
  };
  if (options.other_bodies < 0) throw Error("augmentation: the number of other bodies must not be negative");
  const std::size_t bases = clips.size() * (options.mirror ? 2 : 1);
  std::vector<TrainingClip> out;
  out.reserve(bases * (1 + static_cast<std::size_t>(options.copies)));
  out.insert(out.end(), clips.begin(), clips.end());
  if (options.mirror)
    for (const TrainingClip& clip : clips) out.push_back(copy_of(clip, " (mirrored)", clip.trains_root, MirrorPose));
  std::mt19937_64 rng(options.seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  for (int copy = 1; copy <= options.copies; ++copy)
    for (std::size_t i = 0; i < bases; ++i) {
      const double stature = statures_mm[i % clips.size()];  // a mirror image keeps its walk's stature
      const BodyVariation variation{.shoulder_widening_mm = uniform(0, options.max_shoulder_widening) * stature,
                                    .hip_widening_mm = uniform(0, options.max_hip_widening) * stature,
                                    .lean_deg = uniform(options.min_lean_deg, options.max_lean_deg),
                                    .stoop_deg = uniform(0, options.max_stoop_deg)};
      out.push_back(copy_of(out[i], " (varied " + std::to_string(copy) + ")", out[i].trains_root && options.root_too,
                            [&](const Pose& pose) { return VaryBody(pose, variation); }));
    }
  AppendOtherBodies(clips, options, rng, copy_of, out);
  return out;
}

}  // namespace hdtrack
