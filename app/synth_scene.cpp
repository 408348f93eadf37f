#include "synth_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"

namespace hdtrack::app {

OccluderKind ParseOccluder(const std::string& name) {
  if (name == "pillar") return OccluderKind::Pillar;
  if (name == "table") return OccluderKind::Table;
  throw Error("--occluder '" + name + "': expected pillar or table");
}

namespace {

// The horizontal unit vector from the middle frame's pelvis towards the camera, and that pelvis.
std::pair<Eigen::Vector3d, Eigen::Vector3d> TowardsCamera(const Camera& camera, const PoseSequence& poses) {
  if (poses.empty()) throw Error("synth: no frames to place the scene by");
  const Eigen::Vector3d middle = poses[poses.size() / 2].col(J(Joint::Pelvis));
  Eigen::Vector3d towards = camera.Centre() - middle;
  towards.z() = 0;
  if (towards.norm() < 1) throw Error("synth: the camera stands over the walk's middle; cannot place the scene");
  return {towards.normalized(), Eigen::Vector3d(middle.x(), middle.y(), 0)};
}

}  // namespace

Occluder MakeOccluder(OccluderKind kind, const Camera& camera, const PoseSequence& poses) {
  const auto [towards, foot] = TowardsCamera(camera, poses);
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(towards);  // along the walk, roughly
  const bool pillar = kind == OccluderKind::Pillar;
  const double width = pillar ? 300 : 1400, depth = pillar ? 300 : 700, height = pillar ? 2500 : 750;
  const Eigen::Vector3d centre = foot + 900 * towards;
  std::vector<cv::Point> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p = centre + ((i & 1) ? 0.5 : -0.5) * width * across +
                              ((i & 2) ? 0.5 : -0.5) * depth * towards + ((i & 4) ? height : 0.0) * Eigen::Vector3d::UnitZ();
    if (camera.ToCamera(p).z() <= 10) throw Error("synth: the occluder would stand behind the camera");
    const Eigen::Vector2d uv = camera.Project(p);
    corners.emplace_back(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  }
  std::vector<cv::Point> hull;
  cv::convexHull(corners, hull);
  Occluder out;
  out.mask = cv::Mat::zeros(camera.height, camera.width, CV_8U);
  cv::fillConvexPoly(out.mask, hull, cv::Scalar(255), cv::LINE_8);
  // Pale concrete or a brown wooden table, shaded a little from top to bottom (flat
  // colours would be a texture-free surface; a real one has some gradient).
  const cv::Vec3f base = pillar ? cv::Vec3f(196, 200, 204) : cv::Vec3f(52, 88, 128);
  out.colour.create(out.mask.size(), CV_8UC3);
  for (int r = 0; r < out.colour.rows; ++r) {
    const float shade = 1.05f - 0.15f * static_cast<float>(r) / std::max(1, out.colour.rows - 1);
    const cv::Vec3b value(cv::saturate_cast<uchar>(base[0] * shade), cv::saturate_cast<uchar>(base[1] * shade),
                          cv::saturate_cast<uchar>(base[2] * shade));
    out.colour.row(r).setTo(cv::Scalar(value[0], value[1], value[2]));
  }
  return out;
}

void DrawOccluder(const Occluder& occluder, cv::Mat& frame) { occluder.colour.copyTo(frame, occluder.mask); }

double Lighting::Gain(long index, long frames) const {
  const double t = frames > 1 ? static_cast<double>(index) / static_cast<double>(frames - 1) : 0.0;
  double gain = 1 + (drift - 1) * t;
  if (step_frame >= 0 && index >= step_frame) gain *= step_gain;
  return gain;
}

void ApplyGain(double gain, cv::Mat& frame) {
  if (gain != 1) frame.convertTo(frame, CV_8UC3, gain);
}

std::vector<std::optional<Pose>> SecondWalker(const PoseSequence& second, const PoseSequence& first,
                                              const Camera& camera, double depth_mm, long start_frame) {
  if (second.empty()) throw Error("--second-person: the walk has no frames");
  const auto [towards, middle] = TowardsCamera(camera, first);
  // Turn by 180 degrees about the vertical through its own middle pelvis, then move that
  // point onto the first walk's middle, depth_mm away from the camera.
  const Eigen::Vector3d own = second[second.size() / 2].col(J(Joint::Pelvis));
  const Eigen::Vector3d pivot(own.x(), own.y(), 0);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d target = middle - depth_mm * towards;
  // Time: its middle frame meets the first walk's middle frame when start_frame is that
  // offset; frames are counted in the first walk's time.
  std::vector<std::optional<Pose>> out(first.size());
  for (size_t k = 0; k < first.size(); ++k) {
    const long j = static_cast<long>(k) - start_frame;
    if (j < 0 || j >= static_cast<long>(second.size())) continue;
    out[k] = Pose((turn * (second[j].colwise() - pivot)).colwise() + target);
  }
  return out;
}

void InsertPause(PoseSequence& poses, long at, long frames) {
  if (at < 0 || at >= static_cast<long>(poses.size()))
    throw Error("--pause " + std::to_string(at) + "," + std::to_string(frames) + ": frame " + std::to_string(at) +
                " is not in the walk (" + std::to_string(poses.size()) + " frames)");
  if (frames <= 0) throw Error("--pause: the number of frames to stand must be positive");
  const Pose held = poses[at];
  poses.insert(poses.begin() + at + 1, static_cast<size_t>(frames), held);
}

std::pair<double, double> ParsePair(const std::string& flag, const std::string& text) {
  std::istringstream in(text);
  double a = 0, b = 0;
  char comma = 0, extra = 0;
  if (!(in >> a >> comma >> b) || comma != ',' || (in >> extra) || !std::isfinite(a) || !std::isfinite(b))
    throw Error(flag + " '" + text + "': expected two numbers A,B");
  return {a, b};
}

}  // namespace hdtrack::app
