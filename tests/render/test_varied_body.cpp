// The varied body of `synth --body varied` (render/varied_body.h): a surface the tracker's
// cones cannot reproduce, a build per seed, within human ranges.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <set>

#include "hdtrack/core/model/gait.h"
#include "hdtrack/render/shaded.h"
#include "hdtrack/render/varied_body.h"
#include "mask_iou.h"
#include "walk_poses.h"

namespace hdtrack::render {
namespace {

constexpr double kStature = 1750;

cv::Mat RenderedMask(const Camera& camera, const Pose& pose, const ShadingOptions& options) {
  BodyShape shape;
  shape.stature_mm = kStature;
  ShadedRenderer renderer(camera, shape, options);
  ShadedLayers layers;
  renderer.Render(pose, layers);
  return layers.Mask();
}

ShadingOptions VariedSurface(const PersonBuild& build) {
  ShadingOptions options;
  options.surface = [build](const Pose& pose, BodyMesh& mesh) { TessellateVariedBody(pose, kStature, build, 32, mesh); };
  return options;
}

// Extent (max - min) of the mesh's vertices along `axis`, over the pieces `keep` accepts,
// within a height band of the walker (world z, mm).
template <typename Keep>
double Extent(const BodyMesh& mesh, const Eigen::Vector3d& axis, double z_low, double z_high, Keep keep) {
  double lo = 1e18, hi = -1e18;
  for (const MeshVertex& v : mesh.vertices) {
    const Eigen::Vector3d p = v.position.cast<double>();
    if (p.z() < z_low || p.z() > z_high || !keep(v.piece)) continue;
    lo = std::min(lo, p.dot(axis));
    hi = std::max(hi, p.dot(axis));
  }
  return hi - lo;
}

// The varied body measured on a walker heading +x (left = +y), as fractions of stature: how
// far its flesh reaches out past the shoulder and hip joints on each side (mocap skeletons put
// the joints at different widths: shoulders 0.24 stature apart in CMU 07_01, 0.25 in the
// procedural walker, so breadths are measured from the joints), the chest's depth, and the
// highest and lowest points.
struct Breadths {
  double shoulder_reach, hip_reach, chest_depth, top, bottom;
};

Breadths MeasureBreadths(const PersonBuild& build) {
  GaitParams gait;
  gait.stature_mm = kStature;
  gait.arm_swing_deg = 0;  // arms hanging, so the hands stay off the hips
  const Pose pose = WalkPose(gait, 0);
  BodyMesh mesh;
  TessellateVariedBody(pose, kStature, build, 32, mesh);
  const double shoulder_z = pose(2, J(Joint::LShoulder)), hip_z = pose(2, J(Joint::LHip));
  const double thorax_z = pose(2, J(Joint::Thorax));
  auto any = [](int) { return true; };
  auto trunk = [](int piece) {
    return piece == static_cast<int>(BodyPiece::HipGirdle) || piece == static_cast<int>(BodyPiece::Abdomen) ||
           piece == static_cast<int>(BodyPiece::Chest);
  };
  Breadths b;
  const double shoulder_joints = std::abs(pose(1, J(Joint::LShoulder)) - pose(1, J(Joint::RShoulder)));
  const double hip_joints = std::abs(pose(1, J(Joint::LHip)) - pose(1, J(Joint::RHip)));
  // Bideltoid breadth: across the shoulders and upper arms just below the shoulder joints.
  const double bideltoid = Extent(mesh, Eigen::Vector3d::UnitY(), shoulder_z - 0.03 * kStature, shoulder_z, any);
  b.shoulder_reach = 0.5 * (bideltoid - shoulder_joints) / kStature;
  // Hip breadth: the trunk's pieces (not the hanging hands) about the hip joints.
  const double hips = Extent(mesh, Eigen::Vector3d::UnitY(), hip_z - 0.05 * kStature, hip_z + 0.03 * kStature, trunk);
  b.hip_reach = 0.5 * (hips - hip_joints) / kStature;
  b.chest_depth = Extent(mesh, Eigen::Vector3d::UnitX(), thorax_z, thorax_z + 0.05 * kStature, trunk) / kStature;
  b.top = -1e18;
  b.bottom = 1e18;
  for (const MeshVertex& v : mesh.vertices) {
    b.top = std::max(b.top, v.position.z() / kStature);
    b.bottom = std::min(b.bottom, v.position.z() / kStature);
  }
  return b;
}

// With both exponents 1 and equal ends a superquadric is an ellipsoid: every vertex on it,
// every normal outward and along the ellipsoid's gradient.
TEST(Superquadric, WithUnitExponentsIsAnEllipsoid) {
  Superquadric q;
  q.centre = {100, -50, 900};
  q.axes = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  q.half_length = 120;
  q.bottom = q.top = {40, 25};
  BodyMesh mesh;
  TessellateSuperquadric(q, 3, 24, mesh);
  ASSERT_EQ(mesh.vertices.size(), 25u * 13u);
  const Eigen::Vector3d half(40, 25, 120);
  for (const MeshVertex& v : mesh.vertices) {
    const Eigen::Vector3d local = q.axes.transpose() * (v.position.cast<double>() - q.centre);
    EXPECT_NEAR(local.cwiseQuotient(half).squaredNorm(), 1.0, 1e-4);
    const Eigen::Vector3d gradient = q.axes * local.cwiseQuotient(half.cwiseProduct(half));
    EXPECT_GT(gradient.normalized().dot(v.normal.cast<double>()), 0.999);
    EXPECT_EQ(v.piece, 3);
  }
}

TEST(VariedBody, ItsSilhouetteDiffersFromTheConesForTheSamePoseAndCamera) {
  const Camera camera = test::SideViewCamera(320, 240);
  for (unsigned seed : {1u, 2u, 3u}) {
    const PersonBuild build = DrawPersonBuild(seed);
    for (double t : {0.0, 0.35}) {
      const Pose pose = test::WalkingPose(t);
      const cv::Mat cones = RenderedMask(camera, pose, ShadingOptions{});
      const cv::Mat varied = RenderedMask(camera, pose, VariedSurface(build));
      const double iou = test::MaskIoU(cones, varied);
      // The same person on the same joints (most of the figure shared), but a surface the
      // cones do not have: below 0.85 IoU (the cones against their own render: > 0.99).
      EXPECT_GT(iou, 0.55) << "seed " << seed << " t " << t;
      EXPECT_LT(iou, 0.85) << "seed " << seed << " t " << t;
    }
  }
}

TEST(VariedBody, TwoSeedsDrawDifferentBuilds) {
  const PersonBuild a = DrawPersonBuild(1), b = DrawPersonBuild(2);
  EXPECT_GT(std::abs(a.girth - b.girth) + std::abs(a.shoulders - b.shoulders) + std::abs(a.hips - b.hips), 0.05);
  const Breadths wa = MeasureBreadths(a), wb = MeasureBreadths(b);
  // At least 0.5 % of stature (9 mm) apart on each side in one of the breadths.
  EXPECT_GT(std::max({std::abs(wa.shoulder_reach - wb.shoulder_reach), std::abs(wa.hip_reach - wb.hip_reach),
                      std::abs(wa.chest_depth - wb.chest_depth)}),
            0.005);
  // The same seed, the same build.
  const PersonBuild again = DrawPersonBuild(1);
  EXPECT_EQ(again.girth, a.girth);
  EXPECT_EQ(again.legwear, a.legwear);
}

// Ranges as fractions of stature, from a lean woman to a heavy man (NASA-STD-3000 / ANSUR II
// breadths over statures, 5th-95th percentile, widened by 0.01 for clothes): bideltoid
// breadth 0.24-0.31 over shoulder joints about 0.20 apart = 0.02-0.055 past each joint; hip
// breadth 0.17-0.26 over hip joints about 0.10 apart = 0.035-0.08 past each; chest depth
// 0.11-0.20.
TEST(VariedBody, BuildsStayWithinHumanRanges) {
  std::set<LegWear> legwear;
  std::set<Hair> hair;
  double min_hips = 1, max_hips = 0;
  for (unsigned seed = 1; seed <= 60; ++seed) {
    const PersonBuild build = DrawPersonBuild(seed);
    EXPECT_GE(build.girth, kMinGirth);
    EXPECT_LE(build.girth, kMaxGirth);
    EXPECT_GE(build.belly, 0);
    EXPECT_LE(build.belly, 1);
    legwear.insert(build.legwear);
    hair.insert(build.hair);
    const Breadths w = MeasureBreadths(build);
    EXPECT_GT(w.shoulder_reach, 0.02) << DescribeBuild(build);
    EXPECT_LT(w.shoulder_reach, 0.055) << DescribeBuild(build);
    if (build.legwear != LegWear::Skirt) {  // a skirt is wider than the hips by design
      EXPECT_GT(w.hip_reach, 0.035) << DescribeBuild(build);
      EXPECT_LT(w.hip_reach, 0.08) << DescribeBuild(build);
      min_hips = std::min(min_hips, w.hip_reach);
      max_hips = std::max(max_hips, w.hip_reach);
    }
    EXPECT_GT(w.chest_depth, 0.11) << DescribeBuild(build);
    EXPECT_LT(w.chest_depth, 0.20) << DescribeBuild(build);
    // Head and hair reach the stature (within 3 %), the shoes the ground.
    EXPECT_NEAR(w.top, 1.0, 0.03) << DescribeBuild(build);
    EXPECT_NEAR(w.bottom, 0.0, 0.02) << DescribeBuild(build);
  }
  EXPECT_EQ(legwear.size(), 3u);  // trousers, wide trousers and skirts are all drawn
  EXPECT_EQ(hair.size(), 2u);
  EXPECT_GT(max_hips - min_hips, 0.015);  // lean to heavy: over 50 mm of hip breadth
}

}  // namespace
}  // namespace hdtrack::render
