#include "hdtrack/core/body/person_shape.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "hdtrack/core/util/error.h"

namespace hdtrack {
namespace {

constexpr std::array<std::string_view, kShapeParameters> kNames = {
    "thigh", "shank", "torso", "upper_arm", "forearm", "shoulder_width", "hip_width",
    "leg_width", "arm_width", "torso_width"};
constexpr double kMinLength = 0.85, kMaxLength = 1.15;
constexpr double kMinWidth = 0.7, kMaxWidth = 1.5;
constexpr int kFirstWidth = 7;

double LowestFoot(const Pose& pose) {
  return std::min({pose(2, J(Joint::LAnkle)), pose(2, J(Joint::LToe)), pose(2, J(Joint::RAnkle)),
                   pose(2, J(Joint::RToe))});
}

}  // namespace

std::string_view ShapeParameterName(int index) { return kNames.at(index); }

double& ShapeParameter(PersonShape& shape, int index) {
  switch (index) {
    case 0: return shape.thigh;
    case 1: return shape.shank;
    case 2: return shape.torso;
    case 3: return shape.upper_arm;
    case 4: return shape.forearm;
    case 5: return shape.shoulder_width;
    case 6: return shape.hip_width;
    case 7: return shape.widths.legs;
    case 8: return shape.widths.arms;
    case 9: return shape.widths.torso;
    default: throw Error("shape parameter " + std::to_string(index) + " out of range");
  }
}

double ShapeParameter(const PersonShape& shape, int index) { return ShapeParameter(const_cast<PersonShape&>(shape), index); }

constexpr int kShoulderWidth = 5, kHipWidth = 6;
constexpr double kMinGirdle = 0.8, kMaxGirdle = 1.5;

double ShapeParameterMin(int index) {
  if (index == kShoulderWidth || index == kHipWidth) return kMinGirdle;
  return index < kFirstWidth ? kMinLength : kMinWidth;
}
double ShapeParameterMax(int index) {
  if (index == kShoulderWidth || index == kHipWidth) return kMaxGirdle;
  return index < kFirstWidth ? kMaxLength : kMaxWidth;
}
double ShapeParameterSigma(int index) { return index < kShoulderWidth ? 0.1 : 0.2; }

PersonShape ClampShape(PersonShape shape) {
  for (int p = 0; p < kShapeParameters; ++p) {
    double& value = ShapeParameter(shape, p);
    value = std::isfinite(value) ? std::clamp(value, ShapeParameterMin(p), ShapeParameterMax(p)) : 1.0;
  }
  return shape;
}

bool ShapeIsPlausible(const PersonShape& shape, std::string* why) {
  for (int p = 0; p < kShapeParameters; ++p) {
    const double value = ShapeParameter(shape, p);
    if (std::isfinite(value) && value >= ShapeParameterMin(p) && value <= ShapeParameterMax(p)) continue;
    if (why) {
      std::ostringstream text;
      text << ShapeParameterName(p) << " " << value << " is outside the plausible range [" << ShapeParameterMin(p)
           << ", " << ShapeParameterMax(p) << "]";
      *why = text.str();
    }
    return false;
  }
  return true;
}

BoneLengths ShapeBoneLengths(const BoneLengths& reference, const PersonShape& shape) {
  BoneLengths lengths = reference;
  const std::span<const Bone> bones = Bones();
  for (std::size_t b = 0; b < bones.size(); ++b) {
    double factor = 1;
    switch (static_cast<Joint>(bones[b].child)) {
      case Joint::LHip: case Joint::RHip: factor = shape.hip_width; break;
      case Joint::LKnee: case Joint::RKnee: factor = shape.thigh; break;
      case Joint::LAnkle: case Joint::RAnkle: factor = shape.shank; break;
      case Joint::Thorax: case Joint::Neck: case Joint::Head: factor = shape.torso; break;
      case Joint::LShoulder: case Joint::RShoulder: factor = shape.shoulder_width; break;
      case Joint::LElbow: case Joint::RElbow: factor = shape.upper_arm; break;
      case Joint::LWrist: case Joint::RWrist: factor = shape.forearm; break;
      default: break;  // the feet
    }
    lengths[b] *= factor;
  }
  return lengths;
}

Pose ApplyBoneLengths(const Pose& pose, const BoneLengths& lengths, bool keep_feet) {
  Pose out = Retarget(pose, lengths);
  if (keep_feet) out.row(2).array() += LowestFoot(pose) - LowestFoot(out);
  return out;
}

}  // namespace hdtrack
