#include "hdtrack/render/varied_body.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace hdtrack::render {
namespace {

// Sizes below are fractions of stature for an average adult (build 1), from segment breadths
// and depths of adult anthropometry (Drillis & Contini 1966; NASA-STD-3000 breadths),
// rounded; the build's multipliers vary them per person.

Eigen::Vector3d Unit(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Eigen::Vector3d(v / n) : fallback;
}

// Orthonormal (width, depth, length) columns: length along `length`, width as near
// `width_hint` as that allows.
Eigen::Matrix3d PieceAxes(const Eigen::Vector3d& length, const Eigen::Vector3d& width_hint) {
  const Eigen::Vector3d l = Unit(length, Eigen::Vector3d::UnitZ());
  Eigen::Vector3d w = width_hint - width_hint.dot(l) * l;
  w = w.norm() > 1e-6 ? Eigen::Vector3d(w.normalized()) : l.unitOrthogonal();
  Eigen::Matrix3d axes;
  axes << w, l.cross(w), l;
  return axes;
}

// A piece from a to b, reaching `beyond_a` and `beyond_b` mm past them (negative: short of
// them), section half extents (width, depth) `at_a` and `at_b` at its two ends.
Superquadric Segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& width_hint,
                     double beyond_a, double beyond_b, const Eigen::Vector2d& at_a, const Eigen::Vector2d& at_b,
                     double end_exponent, double section_exponent) {
  const Eigen::Vector3d dir = Unit(b - a, Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d start = a - beyond_a * dir, end = b + beyond_b * dir;
  Superquadric q;
  q.centre = 0.5 * (start + end);
  q.axes = PieceAxes(dir, width_hint);
  q.half_length = std::max(1.0, 0.5 * (end - start).dot(dir));
  q.bottom = at_a;
  q.top = at_b;
  q.end_exponent = end_exponent;
  q.section_exponent = section_exponent;
  return q;
}

// The person's own directions: left (from the hips and shoulders), up the trunk, forward.
struct BodyFrame {
  Eigen::Vector3d left, up, forward;
};

BodyFrame FrameOf(const Pose& pose) {
  auto at = [&](Joint j) -> Eigen::Vector3d { return pose.col(J(j)); };
  BodyFrame f;
  f.up = Unit(at(Joint::Neck) - at(Joint::Pelvis), Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d left = Unit(at(Joint::LHip) - at(Joint::RHip), Eigen::Vector3d::UnitY()) +
                               Unit(at(Joint::LShoulder) - at(Joint::RShoulder), Eigen::Vector3d::UnitY());
  f.forward = Unit(left.cross(f.up), Eigen::Vector3d::UnitX());
  f.left = f.up.cross(f.forward);
  return f;
}

struct WidthDepth {
  double width, depth;  // half extents, fractions of stature
};
// The legs' sections at the hip, the knee (thigh and shank ends) and the ankle, and how far
// the shank reaches past the ankle and how round its ends are.
struct LegSections {
  WidthDepth hip, knee_thigh, knee_shank, ankle;
  double past_ankle, shank_end_exponent;
};
// Fitted trousers or bare legs; wide trouser legs hang as tubes down over the shoes' tops.
constexpr LegSections kFittedLegs{{0.056, 0.058}, {0.036, 0.038}, {0.036, 0.040}, {0.022, 0.024}, 0.012, 0.55};
constexpr LegSections kWideTrouserLegs{{0.064, 0.066}, {0.052, 0.054}, {0.052, 0.054}, {0.05, 0.052}, 0.03, 0.35};

class VariedBodyBuilder {
 public:
  VariedBodyBuilder(const Pose& pose, double stature_mm, const PersonBuild& build, int around, BodyMesh& mesh)
      : pose_(pose), s_(stature_mm), b_(build), around_(around), mesh_(mesh), frame_(FrameOf(pose)) {}

  void Build() {
    Legs(Joint::LHip, Joint::LKnee, Joint::LAnkle, Joint::LToe, BodyPiece::LThigh, BodyPiece::LShank, BodyPiece::LFoot);
    Legs(Joint::RHip, Joint::RKnee, Joint::RAnkle, Joint::RToe, BodyPiece::RThigh, BodyPiece::RShank, BodyPiece::RFoot);
    Hips();
    if (b_.legwear == LegWear::Skirt) Skirt();
    Trunk();
    HeadAndHair();
    Arm(Joint::LShoulder, Joint::LElbow, Joint::LWrist, BodyPiece::LUpperArm, BodyPiece::LForearm, BodyPiece::LHand);
    Arm(Joint::RShoulder, Joint::RElbow, Joint::RWrist, BodyPiece::RUpperArm, BodyPiece::RForearm, BodyPiece::RHand);
  }

 private:
  Eigen::Vector3d At(Joint j) const { return pose_.col(J(j)); }
  Eigen::Vector2d Section(double width, double depth, double scale) const { return {width * s_ * scale, depth * s_ * scale}; }
  Eigen::Vector2d Section(const WidthDepth& section, double scale) const {
    return Section(section.width, section.depth, scale);
  }
  void Add(const Superquadric& q, BodyPiece piece) { TessellateSuperquadric(q, static_cast<int>(piece), around_, mesh_); }
  void Add(const Superquadric& q, int piece) { TessellateSuperquadric(q, piece, around_, mesh_); }
  double HipHalfWidth() const { return 0.5 * (At(Joint::LHip) - At(Joint::RHip)).norm() + 0.045 * s_ * b_.girth * b_.hips; }

  void Legs(Joint hip, Joint knee, Joint ankle, Joint toe, BodyPiece thigh, BodyPiece shank, BodyPiece foot) {
    const double g = b_.girth;
    const LegSections& legs = b_.legwear == LegWear::WideTrousers ? kWideTrouserLegs : kFittedLegs;
    const Eigen::Vector3d& side = frame_.left;
    Add(Segment(At(hip), At(knee), side, 0.035 * s_, 0.03 * s_, Section(legs.hip, g), Section(legs.knee_thigh, g), 0.5, 1),
        thigh);
    Add(Segment(At(knee), At(ankle), side, 0.025 * s_, legs.past_ankle * s_, Section(legs.knee_shank, g),
                Section(legs.ankle, g), legs.shank_end_exponent, 1),
        shank);
    Shoe(At(ankle), At(toe), At(knee), foot);
  }

  // From behind the heel to beyond the toes, its sole near the ground under a level foot for
  // ankles 0.028-0.039 stature high (CMU, Bandai Namco, core/model/gait.h's walker).
  void Shoe(const Eigen::Vector3d& ankle, const Eigen::Vector3d& toe, const Eigen::Vector3d& knee, BodyPiece piece) {
    const Eigen::Vector3d along = Unit(toe - ankle, frame_.forward);
    Eigen::Vector3d up = knee - ankle;
    up = Unit(up - up.dot(along) * along, Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d heel = ankle - 0.045 * s_ * along - 0.01 * s_ * up;
    const Eigen::Vector3d tip = toe + 0.025 * s_ * along + 0.012 * s_ * up;
    Add(Segment(heel, tip, along.cross(up), 0, 0, Section(0.03, 0.026, 1), Section(0.034, 0.016, 1), 0.5, 0.6), piece);
  }

  void Hips() {
    const double g = b_.girth;
    Superquadric q;
    q.centre = At(Joint::Pelvis) + 0.005 * s_ * frame_.up - 0.01 * s_ * frame_.forward;
    q.axes = PieceAxes(frame_.up, frame_.left);
    q.half_length = 0.068 * s_;
    q.bottom = {HipHalfWidth(), 0.068 * s_ * g};
    q.top = {HipHalfWidth() - 0.01 * s_, 0.064 * s_ * g};
    q.end_exponent = 0.55;
    q.section_exponent = 0.9;
    Add(q, BodyPiece::HipGirdle);
  }

  // An A-line skirt from the waist to above the knees, wide enough to take both legs; drawn
  // as the hips' piece (it is the trousers' colour).
  void Skirt() {
    const double g = b_.girth;
    const Eigen::Vector3d waist = At(Joint::Pelvis) + 0.07 * s_ * frame_.up;
    const Eigen::Vector3d hem_centre = At(Joint::Pelvis) - 0.2 * s_ * frame_.up;
    // Where each thigh (or its continuation past the knee) crosses the hem's height.
    std::array<Eigen::Vector3d, 2> at_hem;
    const std::pair<Joint, Joint> thighs[] = {{Joint::LHip, Joint::LKnee}, {Joint::RHip, Joint::RKnee}};
    for (int leg = 0; leg < 2; ++leg) {
      const Eigen::Vector3d thigh = At(thighs[leg].second) - At(thighs[leg].first);
      const double drop = std::max(1.0, -thigh.dot(frame_.up));
      at_hem[leg] = At(thighs[leg].first) + thigh * std::min(1.5, 0.2 * s_ / drop) - hem_centre;
    }
    const double forward_shift = 0.5 * (at_hem[0] + at_hem[1]).dot(frame_.forward);
    // Over the thighs' tops, which reach past the hips.
    const double waist_half_width = 0.5 * (At(Joint::LHip) - At(Joint::RHip)).norm() + 0.06 * s_ * g;
    double half_depth = 0.1 * s_, half_width = std::max(1.1 * HipHalfWidth(), waist_half_width + 0.01 * s_);
    for (const Eigen::Vector3d& leg : at_hem) {
      half_width = std::max(half_width, std::abs(leg.dot(frame_.left)) + 0.05 * s_ * g);
      half_depth = std::max(half_depth, std::abs(leg.dot(frame_.forward) - forward_shift) + 0.05 * s_ * g);
    }
    const Eigen::Vector3d hem = hem_centre + forward_shift * frame_.forward;
    Add(Segment(hem, waist, frame_.left, 0, 0, {half_width, half_depth},
                {std::max(waist_half_width, HipHalfWidth()), 0.072 * s_ * g}, 0.25, 1),
        BodyPiece::HipGirdle);
  }

  void Trunk() {
    const double g = b_.girth, belly = 0.03 * s_ * b_.belly;
    const double hip_half = 0.5 * (At(Joint::LHip) - At(Joint::RHip)).norm();
    const double shoulder_half = 0.5 * (At(Joint::LShoulder) - At(Joint::RShoulder)).norm();
    const Eigen::Vector3d waist_width = frame_.left;
    const Eigen::Vector3d belly_shift = 0.5 * belly * frame_.forward;
    Add(Segment(At(Joint::Pelvis) + belly_shift, At(Joint::Thorax) + belly_shift, waist_width, 0, 0.05 * s_,
                {hip_half + 0.03 * s_ * g * b_.hips, 0.066 * s_ * g + 0.5 * belly},
                {0.085 * s_ * g * b_.shoulders, 0.068 * s_ * g + 0.5 * belly}, 0.6, 0.85),
        BodyPiece::Abdomen);
    Add(Segment(At(Joint::Thorax), At(Joint::Neck), waist_width, 0.04 * s_, 0, Section(0.085 * b_.shoulders, 0.068, g),
                {0.85 * shoulder_half * b_.shoulders + 0.02 * s_ * g, 0.058 * s_ * g}, 0.45, 0.8),
        BodyPiece::Chest);
    // Shoulders: across both shoulder joints, the deltoids reaching past them.
    const Eigen::Vector3d drop = -0.012 * s_ * frame_.up;
    const double deltoid = 0.015 * s_ * g * b_.shoulders;
    Add(Segment(At(Joint::RShoulder) + drop, At(Joint::LShoulder) + drop, frame_.up, deltoid, deltoid,
                Section(0.034, 0.042, g), Section(0.034, 0.042, g), 0.7, 0.9),
        BodyPiece::ShoulderGirdle);
    const double neck = std::sqrt(g);
    Add(Segment(At(Joint::Neck), At(Joint::Head), frame_.left, 0.02 * s_, -0.03 * s_, Section(0.029, 0.032, neck),
                Section(0.027, 0.03, neck), 0.6, 1),
        BodyPiece::Neck);
  }

  // The head an upright ellipsoid (deeper than wide) on the head landmark, its top at the
  // stature; hair a cap over its top and back, long hair hanging behind the neck.
  void HeadAndHair() {
    const Eigen::Vector3d up = Unit(At(Joint::Head) - At(Joint::Neck), frame_.up);
    const Eigen::Vector3d centre = At(Joint::Head) - 0.006 * s_ * up + 0.004 * s_ * frame_.forward;
    Superquadric head;
    head.centre = centre;
    head.axes = PieceAxes(up, frame_.left);
    head.half_length = 0.066 * s_;
    head.bottom = head.top = {0.044 * s_, 0.054 * s_};
    head.end_exponent = 0.9;
    head.section_exponent = 0.95;
    Add(head, kHeadPiece);
    Superquadric cap = head;
    cap.centre = centre + 0.008 * s_ * up - 0.006 * s_ * frame_.forward;
    cap.half_length = 0.064 * s_;
    cap.bottom = cap.top = {0.05 * s_, 0.058 * s_};
    Add(cap, kHairPiece);
    if (b_.hair != Hair::Long) return;
    Superquadric tail = head;
    tail.centre = centre - 0.06 * s_ * up - 0.032 * s_ * frame_.forward;
    tail.half_length = 0.07 * s_;
    tail.bottom = {0.05 * s_, 0.022 * s_};
    tail.top = {0.05 * s_, 0.034 * s_};
    tail.end_exponent = 0.7;
    Add(tail, kHairPiece);
  }

  void Arm(Joint shoulder, Joint elbow, Joint wrist, BodyPiece upper, BodyPiece fore, BodyPiece hand) {
    const double g = b_.girth;
    const Eigen::Vector3d& side = frame_.left;
    Add(Segment(At(shoulder), At(elbow), side, 0.02 * s_, 0.015 * s_, Section(0.027, 0.032, g), Section(0.024, 0.025, g),
                0.6, 1),
        upper);
    Add(Segment(At(elbow), At(wrist), side, 0.015 * s_, 0.005 * s_, Section(0.026, 0.024, g), Section(0.018, 0.015, g),
                0.7, 1),
        fore);
    // A flat hand continuing the forearm, the palm towards the thigh.
    const Eigen::Vector3d tip = At(wrist) + Unit(At(wrist) - At(elbow), -frame_.up) * (0.105 * s_);
    const double h = std::sqrt(g);
    Add(Segment(At(wrist), tip, frame_.forward, 0.005 * s_, 0, Section(0.024, 0.013, h), Section(0.02, 0.01, h), 0.7, 0.7),
        hand);
  }

  const Pose& pose_;
  double s_;
  const PersonBuild& b_;
  int around_;
  BodyMesh& mesh_;
  BodyFrame frame_;
};

}  // namespace

PersonBuild DrawPersonBuild(unsigned seed) {
  cv::RNG rng(0x2545F491ull ^ (static_cast<uint64_t>(seed) * 0x9E3779B97F4A7C15ull));
  PersonBuild b;
  b.girth = rng.uniform(kMinGirth, kMaxGirth);
  // Heavier people carry more of it at the belly.
  b.belly = rng.uniform(0.0, 1.0) * std::clamp((b.girth - 0.95) / (kMaxGirth - 0.95), 0.0, 1.0);
  b.shoulders = rng.uniform(kMinShoulders, kMaxShoulders);
  b.hips = rng.uniform(kMinHips, kMaxHips);
  const double wear = rng.uniform(0.0, 1.0);
  b.legwear = wear < 0.5 ? LegWear::Trousers : wear < 0.75 ? LegWear::WideTrousers : LegWear::Skirt;
  b.hair = rng.uniform(0.0, 1.0) < 0.6 ? Hair::Short : Hair::Long;
  return b;
}

std::string DescribeBuild(const PersonBuild& b) {
  const char* wear = b.legwear == LegWear::Trousers ? "trousers" : b.legwear == LegWear::WideTrousers ? "wide trousers" : "skirt";
  char line[192];
  std::snprintf(line, sizeof line, "girth %.2f (%s), belly %.2f, shoulders %.2f, hips %.2f, %s, %s hair", b.girth,
                b.girth < 0.97 ? "lean" : b.girth > 1.1 ? "heavy" : "average", b.belly, b.shoulders, b.hips, wear,
                b.hair == Hair::Long ? "long" : "short");
  return line;
}

void TessellateVariedBody(const Pose& pose, double stature_mm, const PersonBuild& build, int around, BodyMesh& mesh) {
  VariedBodyBuilder(pose, stature_mm, build, around, mesh).Build();
}

PieceColours DressForBuild(PieceColours colours, const PersonBuild& build, bool outfit) {
  if (outfit && build.legwear == LegWear::Skirt)
    for (BodyPiece piece : {BodyPiece::LThigh, BodyPiece::RThigh, BodyPiece::LShank, BodyPiece::RShank})
      colours[static_cast<int>(piece)] = colours[kHeadPiece];
  return colours;
}

cv::Vec3b HairColour(unsigned seed) {
  static const cv::Vec3b kHair[] = {{25, 25, 30}, {30, 40, 60}, {45, 70, 100}, {110, 160, 190}, {150, 150, 150}, {35, 60, 120}};
  return kHair[(seed * 2654435761u >> 16) % (sizeof kHair / sizeof kHair[0])];
}

}  // namespace hdtrack::render
