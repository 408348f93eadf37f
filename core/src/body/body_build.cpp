#include "hdtrack/core/body/body_build.h"

#include <algorithm>
#include <map>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/stats.h"

namespace hdtrack {
namespace {

// The bones compared: the limbs' rigid segments. The spine, neck and clavicle landmarks
// come from joint chains whose length changes with posture (a stooping style, a proud one),
// and the hips' width from a joint placement that differs little between people.
bool ComparedBone(const Bone& bone) {
  const Joint child = static_cast<Joint>(bone.child);
  return child == Joint::LKnee || child == Joint::LAnkle || child == Joint::RKnee || child == Joint::RAnkle ||
         child == Joint::LElbow || child == Joint::LWrist || child == Joint::RElbow || child == Joint::RWrist;
}

}  // namespace

BoneLengths MedianBoneLengths(const PoseSequence& poses) {
  if (poses.empty()) throw Error("bone lengths: no poses");
  BoneLengths lengths{};
  std::vector<double> samples(poses.size());
  const std::span<const Bone> bones = Bones();
  for (std::size_t b = 0; b < bones.size(); ++b) {
    for (std::size_t f = 0; f < poses.size(); ++f)
      samples[f] = (poses[f].col(bones[b].child) - poses[f].col(bones[b].parent)).norm();
    lengths[b] = Median(samples);
  }
  return lengths;
}

Pose Retarget(const Pose& pose, const BoneLengths& lengths) {
  Pose out = pose;
  const std::span<const Bone> bones = Bones();
  for (std::size_t b = 0; b < bones.size(); ++b) {
    const Eigen::Vector3d along = pose.col(bones[b].child) - pose.col(bones[b].parent);
    const double length = along.norm();
    const Eigen::Vector3d direction = length > 1e-9 ? Eigen::Vector3d(along / length) : Eigen::Vector3d::Zero();
    out.col(bones[b].child) = out.col(bones[b].parent) + lengths[b] * direction;
  }
  return out;
}

std::vector<int> GroupBodies(const std::vector<BoneLengths>& builds, double tolerance) {
  std::vector<int> ids(builds.size(), -1);
  std::vector<std::size_t> first_of_body;  // the build that founded each body
  const std::span<const Bone> bones = Bones();
  auto same = [&](const BoneLengths& a, const BoneLengths& b) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (ComparedBone(bones[i]) && std::abs(a[i] - b[i]) > tolerance * std::max(a[i], b[i])) return false;
    return true;
  };
  for (std::size_t i = 0; i < builds.size(); ++i) {
    for (std::size_t body = 0; body < first_of_body.size() && ids[i] < 0; ++body)
      if (same(builds[i], builds[first_of_body[body]])) ids[i] = static_cast<int>(body);
    if (ids[i] < 0) {
      ids[i] = static_cast<int>(first_of_body.size());
      first_of_body.push_back(i);
    }
  }
  return ids;
}

int AssignBodies(std::vector<TrainingClip>& clips) {
  std::vector<BoneLengths> builds;
  builds.reserve(clips.size());
  for (const TrainingClip& clip : clips) builds.push_back(MedianBoneLengths(clip.poses));
  const std::vector<int> ids = GroupBodies(builds);
  for (std::size_t i = 0; i < clips.size(); ++i) clips[i].body = ids[i];
  return ids.empty() ? 0 : *std::max_element(ids.begin(), ids.end()) + 1;
}

std::vector<NodeVariance> DecomposeVariance(const std::vector<TrainingClip>& clips, ModelView view) {
  for (const TrainingClip& clip : clips)
    if (clip.body < 0) throw Error("variance by body: " + clip.source + " has no body id");
  const int coords = view == ModelView::ThreeD ? 3 : 2;
  std::vector<NodeVariance> out;
  for (int p = 0; p < kNumParts; ++p) {
    const Part part = static_cast<Part>(p);
    const std::span<const int> joints = PartJoints(part);
    const int size = static_cast<int>(joints.size()) * coords;
    auto vector_of = [&](const Pose& normalised) {
      const Pose pose = ProjectToView(normalised, view);
      Eigen::VectorXd v(size);
      for (std::size_t j = 0; j < joints.size(); ++j) v.segment(coords * j, coords) = pose.col(joints[j]).head(coords);
      return v;
    };
    // Sums per walk, per body and overall; then the three terms from the means.
    std::vector<Eigen::VectorXd> walk_mean(clips.size(), Eigen::VectorXd::Zero(size));
    std::map<int, Eigen::VectorXd> body_sum;
    std::map<int, double> body_frames;
    Eigen::VectorXd grand = Eigen::VectorXd::Zero(size);
    double frames = 0;
    for (std::size_t c = 0; c < clips.size(); ++c) {
      for (const Pose& pose : clips[c].poses) walk_mean[c] += vector_of(pose);
      auto [it, fresh] = body_sum.try_emplace(clips[c].body, Eigen::VectorXd::Zero(size));
      it->second += walk_mean[c];
      body_frames[clips[c].body] += static_cast<double>(clips[c].poses.size());
      grand += walk_mean[c];
      frames += static_cast<double>(clips[c].poses.size());
      if (!clips[c].poses.empty()) walk_mean[c] /= static_cast<double>(clips[c].poses.size());
    }
    if (frames <= 0) throw Error("variance by body: no poses");
    grand /= frames;
    NodeVariance v{std::string(PartName(part))};
    for (std::size_t c = 0; c < clips.size(); ++c) {
      const Eigen::VectorXd body_mean = body_sum.at(clips[c].body) / body_frames.at(clips[c].body);
      for (const Pose& pose : clips[c].poses) v.within_walk += (vector_of(pose) - walk_mean[c]).squaredNorm();
      v.between_walks += static_cast<double>(clips[c].poses.size()) * (walk_mean[c] - body_mean).squaredNorm();
    }
    for (const auto& [body, sum] : body_sum) v.between_bodies += body_frames.at(body) * (sum / body_frames.at(body) - grand).squaredNorm();
    v.within_walk /= frames;
    v.between_walks /= frames;
    v.between_bodies /= frames;
    v.total = v.within_walk + v.between_walks + v.between_bodies;
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace hdtrack
