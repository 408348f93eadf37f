#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"
#include "hdtrack/render/body_model.h"
#include "hdtrack/render/mesh.h"
#include "hdtrack/render/outline.h"
#include "hdtrack/render/shaded.h"
#include "hdtrack/render/silhouette.h"
#include "scoring_workers.h"
#include "mask_iou.h"
#include "walk_poses.h"

namespace hdtrack::render {
namespace {

// Geometry with nothing in it (zero-length cones are not drawn, the head has radius 0).
BodyGeometry EmptyGeometry() {
  BodyGeometry body;
  for (Cone& c : body.cones) c = Cone{Eigen::Vector3d(0, 0, 1000), Eigen::Vector3d(0, 0, 1000), 0, 0};
  body.head = Sphere{Eigen::Vector3d(0, 0, 1000), 0};
  return body;
}

// The reference: a finely tessellated closed mesh (128 around, 16 rings) whose every
// triangle is projected vertex by vertex and filled; it uses none of the outline geometry.
cv::Mat ReferenceSilhouette(SilhouetteRenderer& renderer, const Camera& camera, const BodyGeometry& body) {
  BodyMesh mesh;
  TessellateBody(body, 128, 16, mesh);
  Outlines triangles;
  for (size_t i = 0; i < mesh.indices.size(); i += 3) {
    triangles.starts.push_back(static_cast<int>(triangles.points.size()));
    for (int k = 0; k < 3; ++k)
      triangles.points.push_back(
          renderer.Projector().ToTarget(camera.ToCamera(mesh.vertices[mesh.indices[i + k]].position.cast<double>())));
  }
  cv::Mat mask;
  renderer.RenderOutlines(triangles, mask);
  return mask;
}

// A camera looking along +y from (0, -distance, 0) at the world origin, optical axis through it.
Camera AxisCamera(double distance, int width = 640, int height = 480, double f = 800) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return Camera::Pinhole(width, height, f, f, (width - 1) / 2.0, (height - 1) / 2.0, r,
                         -r * Eigen::Vector3d(0, -distance, 0));
}

Camera DistortedSideCamera(int width = 640, int height = 480) {
  Camera camera = test::SideViewCamera(width, height);
  camera.distortion << -0.30, 0.10, 0.002, -0.001, 0;
  return camera;
}

TEST(BodyModel, ConesSitOnTheLandmarksWithRadiiFromStature) {
  const Pose pose = test::WalkingPose(0.4, 0.3, 100, 200);
  BodyShape shape;
  shape.stature_mm = 1600;
  const BodyGeometry body = BuildBody(pose, shape);
  const Cone& thigh = body.cones[static_cast<int>(BodyPiece::LThigh)];
  EXPECT_EQ(thigh.p0, Eigen::Vector3d(pose.col(J(Joint::LHip))));
  EXPECT_EQ(thigh.p1, Eigen::Vector3d(pose.col(J(Joint::LKnee))));
  EXPECT_DOUBLE_EQ(thigh.r0, shape.ratios.thigh_top * 1600);
  EXPECT_DOUBLE_EQ(thigh.r1, shape.ratios.knee * 1600);
  const Cone& chest = body.cones[static_cast<int>(BodyPiece::Chest)];
  EXPECT_EQ(chest.p1, Eigen::Vector3d(pose.col(J(Joint::Neck))));
  EXPECT_EQ(body.head.centre, Eigen::Vector3d(pose.col(J(Joint::Head))));
  EXPECT_DOUBLE_EQ(body.head.radius, shape.ratios.head_radius * 1600);
  const Cone& neck = body.cones[static_cast<int>(BodyPiece::Neck)];
  EXPECT_EQ(neck.p1, body.head.centre);
  // The hand continues the forearm.
  const Cone& hand = body.cones[static_cast<int>(BodyPiece::RHand)];
  const Eigen::Vector3d forearm = pose.col(J(Joint::RWrist)) - pose.col(J(Joint::RElbow));
  EXPECT_NEAR((hand.p1 - hand.p0).normalized().dot(forearm.normalized()), 1, 1e-12);
  EXPECT_NEAR((hand.p1 - hand.p0).norm(), shape.ratios.hand_length * 1600, 1e-9);
  EXPECT_EQ(BodyPiecePart(BodyPiece::LForearm), Part::LeftArm);
  EXPECT_EQ(BodyPieceName(BodyPiece::HipGirdle), "hip_girdle");
}

TEST(Outline, CylinderSideOnIsItsAnalyticRectangle) {
  const double z = 4000, half = 300, r = 50, f = 800;
  const Camera camera = AxisCamera(z);
  const OutlineProjector projector(camera, 640, 480, 0.01);
  Outlines out;
  projector.AddCone(Cone{Eigen::Vector3d(-half, 0, 0), Eigen::Vector3d(half, 0, 0), r, r}, out);
  ASSERT_EQ(out.Count(), 1);
  float min_y = 1e9f, max_y = -1e9f, min_x = 1e9f, max_x = -1e9f;
  for (const Eigen::Vector2f& p : out.points) {
    min_x = std::min(min_x, p.x()), max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()), max_y = std::max(max_y, p.y());
  }
  // Height at the centre: the grazing rays of a circle of radius r at distance z, 2 f r / sqrt(z^2 - r^2).
  EXPECT_NEAR(max_y - min_y, 2 * f * r / std::sqrt(z * z - r * r), 0.02);
  // Length: the rims' nearest points (depth z - r) reach furthest out.
  EXPECT_NEAR(max_x - min_x, 2 * f * half / (z - r), 0.02);
}

TEST(Silhouette, SphereAreaMatchesTheAnalyticEllipse) {
  // On the optical axis a sphere images to a disc of radius f r / sqrt(d^2 - r^2).
  const double d = 3000, r = 200, f = 800;
  SilhouetteRenderer renderer(AxisCamera(d), BodyShape{});
  BodyGeometry body = EmptyGeometry();
  body.head = Sphere{Eigen::Vector3d::Zero(), r};
  cv::Mat mask;
  renderer.Render(body, mask);
  const double radius_px = f * r / std::sqrt(d * d - r * r);
  EXPECT_NEAR(cv::countNonZero(mask) / (std::numbers::pi * radius_px * radius_px), 1, 0.01);
  // Off axis the image is an ellipse elongated away from the centre: compare with the tessellated reference.
  body.head.centre = Eigen::Vector3d(1200, 0, 700);
  renderer.Render(body, mask);
  const cv::Mat reference = ReferenceSilhouette(renderer, AxisCamera(d), body);
  EXPECT_NEAR(cv::countNonZero(mask) / static_cast<double>(cv::countNonZero(reference)), 1, 0.01);
}

TEST(Silhouette, TruncatedConeSideOnAreaMatchesTheAnalyticArea) {
  const double z = 3000, half = 250, r0 = 60, r1 = 40, f = 800;
  SilhouetteRenderer renderer(AxisCamera(z), BodyShape{});
  BodyGeometry body = EmptyGeometry();
  body.cones[0] = Cone{Eigen::Vector3d(-half, 0, 0), Eigen::Vector3d(half, 0, 0), r0, r1};
  cv::Mat mask;
  renderer.Render(body, mask);
  // Trapezoid of the two end heights (grazing rays, 2 f r / sqrt(z^2 - r^2) at depth z)
  // plus the half ellipses of the rims seen at angle theta (semi-axes f r / z and f r sin theta / z).
  const double theta = std::atan(half / z);
  auto end_height = [&](double r) { return 2 * f * r / std::sqrt(z * z - r * r); };
  const double trapezoid = 0.5 * (end_height(r0) + end_height(r1)) * (2 * f * half / z);
  const double rims = 0.5 * std::numbers::pi * std::sin(theta) * (f / z) * (f / z) * (r0 * r0 + r1 * r1);
  const double analytic = trapezoid + rims;
  EXPECT_NEAR(cv::countNonZero(mask) / analytic, 1, 0.05);
  EXPECT_NEAR(cv::countNonZero(mask) / analytic, 1, 0.01);  // in fact much closer
}

TEST(Silhouette, ContainsTheProjectedJoints) {
  const Camera camera = test::SideViewCamera();
  SilhouetteRenderer renderer(camera, BodyShape{});
  cv::Mat mask;
  for (const Pose& pose : test::RandomWalkingPoses(40, 11)) {
    renderer.Render(pose, mask);
    for (int j = 0; j < kNumJoints; ++j) {
      const Eigen::Vector2d p = camera.Project(pose.col(j));
      const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
      ASSERT_TRUE(u >= 1 && v >= 1 && u < mask.cols - 1 && v < mask.rows - 1);
      // The toe ends its foot cone on the cap: its pixel may fall just outside the outline.
      const bool end_joint = j == J(Joint::LToe) || j == J(Joint::RToe);
      const int reach = end_joint ? 1 : 0;
      const cv::Mat around = mask(cv::Rect(u - reach, v - reach, 2 * reach + 1, 2 * reach + 1));
      EXPECT_GT(cv::countNonZero(around), 0) << JointName(j) << " at " << p.transpose();
    }
  }
}

// IoU of the scoring silhouettes against the tessellated reference over random walking poses.
void ExpectMatchesReference(const Camera& camera, int width, int height, double min_iou) {
  SilhouetteRenderer renderer(camera, BodyShape{}, width, height);
  cv::Mat mask;
  double worst = 1, sum = 0;
  long differing = 0;
  const std::vector<Pose> poses = test::RandomWalkingPoses(40, 5);
  for (const Pose& pose : poses) {
    const BodyGeometry body = BuildBody(pose, BodyShape{});
    renderer.Render(body, mask);
    const cv::Mat reference = ReferenceSilhouette(renderer, camera, body);
    ASSERT_GT(cv::countNonZero(reference), 200);
    const double iou = test::MaskIoU(mask, reference);
    worst = std::min(worst, iou);
    sum += iou;
    differing += cv::countNonZero(mask ^ reference);
  }
  ::testing::Test::RecordProperty("worst_iou", std::to_string(worst));
  std::printf("  %dx%d: IoU worst %.4f mean %.4f, %.2f differing pixels per body\n", width, height, worst,
              sum / poses.size(), static_cast<double>(differing) / poses.size());
  EXPECT_GE(worst, min_iou);
}

TEST(Silhouette, MatchesAFinelyTessellatedReferenceAt160x120) {
  ExpectMatchesReference(test::SideViewCamera(), 160, 120, 0.98);
}

TEST(Silhouette, MatchesTheReferenceWithLensDistortion) {
  // The outline vertices are distorted exactly and generator images subdivided; the
  // reference mesh distorts each of its (short) triangles' vertices.
  ExpectMatchesReference(DistortedSideCamera(), 160, 120, 0.98);
  ExpectMatchesReference(DistortedSideCamera(), 640, 480, 0.99);
}

TEST(Silhouette, DistortedOutlineChordsStayNearTheTrueCurve) {
  // Every outline vertex lies on the distorted outline; between vertices the true curve
  // is the image of a 3D arc or line. Resample those 3D curves densely and measure the
  // largest distance from the true image curve to the polygon.
  const Camera camera = DistortedSideCamera();
  const double tolerance = 0.1;
  const OutlineProjector projector(camera, 160, 120, tolerance);
  const OutlineProjector dense(camera, 160, 120, 0.002);
  for (const Pose& pose : test::RandomWalkingPoses(10, 3)) {
    const BodyGeometry body = BuildBody(pose, BodyShape{});
    for (int c = 0; c < kNumCones; ++c) {
      Outlines coarse, fine;
      projector.AddCone(body.cones[c], coarse);
      dense.AddCone(body.cones[c], fine);
      if (coarse.Count() == 0) continue;
      std::vector<cv::Point2f> polygon;
      for (const Eigen::Vector2f& p : coarse.points) polygon.emplace_back(p.x(), p.y());
      double worst = 0;
      for (const Eigen::Vector2f& p : fine.points)
        worst = std::max(worst, std::abs(cv::pointPolygonTest(polygon, cv::Point2f(p.x(), p.y()), true)));
      EXPECT_LT(worst, 2 * tolerance) << BodyPieceName(static_cast<BodyPiece>(c));
    }
  }
}

TEST(MaskSad, IsZeroAgainstItselfAndTheAreaAgainstEmpty) {
  const cv::Mat mask = RenderSilhouette(test::SideViewCamera(), BodyShape{}, test::WalkingPose(0.3, 0.2));
  const cv::Mat empty = cv::Mat::zeros(mask.size(), CV_8UC1);
  EXPECT_EQ(MaskSad(mask, mask), 0);
  EXPECT_EQ(MaskSad(mask, empty), cv::countNonZero(mask));
  EXPECT_EQ(MaskSad(empty, mask), cv::countNonZero(mask));
  EXPECT_GT(cv::countNonZero(mask), 5000);
  cv::Mat shifted = cv::Mat::zeros(mask.size(), CV_8UC1);
  mask(cv::Rect(0, 0, mask.cols - 7, mask.rows)).copyTo(shifted(cv::Rect(7, 0, mask.cols - 7, mask.rows)));
  EXPECT_EQ(MaskSad(mask, shifted), cv::countNonZero(mask ^ shifted));
  EXPECT_THROW(MaskSad(mask, empty(cv::Rect(0, 0, 10, 10))), Error);
}

TEST(DownsampleMask, AreaAveragesThenKeepsPixelsAtLeastHalfCovered) {
  cv::Mat small(6, 8, CV_8UC1);
  cv::randu(small, 0, 2);
  small *= 255;
  cv::Mat big, back;
  cv::resize(small, big, cv::Size(32, 24), 0, 0, cv::INTER_NEAREST);
  DownsampleMask(big, 8, 6, back);
  EXPECT_EQ(cv::countNonZero(back != small), 0);
  // A 4x4 footprint with 8 of 16 pixels on is kept; 7 of 16 is not.
  cv::Mat block = cv::Mat::zeros(4, 8, CV_8UC1);
  block(cv::Rect(0, 0, 4, 2)).setTo(255);
  block(cv::Rect(4, 0, 4, 1)).setTo(255);
  block.at<uint8_t>(1, 4) = block.at<uint8_t>(1, 5) = block.at<uint8_t>(1, 6) = 255;
  DownsampleMask(block, 2, 1, back);
  EXPECT_EQ(back.at<uint8_t>(0, 0), 255);
  EXPECT_EQ(back.at<uint8_t>(0, 1), 0);
}

class ScorerTest : public ::testing::Test {
 protected:
  Camera camera = test::SideViewCamera();
  BodyShape shape;
  Pose truth = test::WalkingPose(0.25, 0.15, 40, -30);
  cv::Mat foreground = RenderSilhouette(camera, shape, truth);
};

TEST_F(ScorerTest, CostsAreTheSadOfEachCandidatesSilhouette) {
  SilhouetteScorer scorer(camera, shape, 160, 120, 2);
  scorer.SetForeground(foreground);
  std::vector<Pose> candidates = test::CandidateBatch(37, 9);  // not a multiple of the tiles per framebuffer
  candidates[5] = truth;
  std::vector<double> costs(candidates.size());
  scorer.Score(candidates, costs);
  SilhouetteRenderer renderer(camera, shape, 160, 120);
  cv::Mat mask;
  for (size_t i = 0; i < candidates.size(); ++i) {
    renderer.Render(candidates[i], mask);
    EXPECT_EQ(costs[i], MaskSad(mask, scorer.ScoringForeground())) << "candidate " << i;
  }
  // The truth is nearly perfect (only downsampling at the boundary differs) and the best.
  EXPECT_LT(costs[5], 0.05 * cv::countNonZero(scorer.ScoringForeground()));
  EXPECT_EQ(std::min_element(costs.begin(), costs.end()) - costs.begin(), 5);
}

TEST_F(ScorerTest, CostGrowsWithDisplacement) {
  SilhouetteScorer scorer(camera, shape, 160, 120);
  scorer.SetForeground(foreground);
  std::vector<Pose> candidates;
  for (double dx : {0.0, 30.0, 80.0, 160.0, 320.0}) {
    Pose p = truth;
    p.row(0).array() += dx;
    candidates.push_back(p);
  }
  std::vector<double> costs(candidates.size());
  scorer.Score(candidates, costs);
  for (size_t i = 1; i < costs.size(); ++i) EXPECT_GT(costs[i], costs[i - 1]);
}

TEST_F(ScorerTest, EmptyForegroundCostsTheSilhouetteArea) {
  SilhouetteScorer scorer(camera, shape, 80, 60, 1);
  scorer.SetForeground(cv::Mat::zeros(camera.height, camera.width, CV_8UC1));
  const std::vector<Pose> candidates = test::CandidateBatch(20, 4);
  std::vector<double> costs(candidates.size());
  scorer.Score(candidates, costs);
  SilhouetteRenderer renderer(camera, shape, 80, 60);
  for (size_t i = 0; i < candidates.size(); ++i) EXPECT_EQ(costs[i], cv::countNonZero(renderer.Render(candidates[i])));
}

// Exact equality: the forked worker processes, the worker threads and one in-process
// thread give the same costs for the same candidates, whatever the worker count and tiles.
void ExpectSameCostsWhateverTheWorkers(const Camera& camera, const BodyShape& shape, const cv::Mat& foreground,
                                       int width = 160, int height = 120, double tolerance_px = 0.1) {
  // 2300 candidates: more than one round trip through the worker processes' shared memory.
  const std::vector<Pose> candidates = test::CandidateBatch(2300, 21);
  using Options = SilhouetteScorer::Options;
  SilhouetteScorer one(camera, shape, width, height,
                       Options{.threads = 1, .processes = false, .tolerance_px = tolerance_px, .tiles_x = 1, .tiles_y = 1});
  one.SetForeground(foreground);
  std::vector<double> reference(candidates.size()), costs(candidates.size());
  one.Score(candidates, reference);
  EXPECT_FALSE(one.UsesProcesses());
  const Options configurations[] = {
      {.threads = 2, .processes = false, .tolerance_px = tolerance_px},
      {.threads = 1, .tolerance_px = tolerance_px},
      {.threads = 2, .tolerance_px = tolerance_px, .tiles_x = 3, .tiles_y = 5},
      {.threads = 3, .tolerance_px = tolerance_px},
  };
  for (const Options& options : configurations) {
    SilhouetteScorer scorer(camera, shape, width, height, options);
    EXPECT_EQ(scorer.UsesProcesses(), options.processes);
    EXPECT_EQ(scorer.Threads(), options.threads);
    scorer.SetForeground(foreground);
    for (int call = 0; call < 2; ++call) {  // reused between calls
      std::fill(costs.begin(), costs.end(), -1.0);
      scorer.Score(candidates, costs);
      for (size_t i = 0; i < costs.size(); ++i)
        ASSERT_EQ(costs[i], reference[i]) << "candidate " << i << ", " << options.threads << " workers, processes "
                                          << options.processes << ", call " << call;
    }
    for (const size_t small : {1, 9, 41}) {  // the tracker's part-sized batches, split in smaller blocks
      std::fill(costs.begin(), costs.end(), -1.0);
      scorer.Score(std::span(candidates.data(), small), std::span(costs.data(), small));
      for (size_t i = 0; i < small; ++i) ASSERT_EQ(costs[i], reference[i]) << "batch of " << small << ", candidate " << i;
      EXPECT_EQ(costs[small], -1.0);
    }
  }
}

TEST_F(ScorerTest, SameCostsWhateverTheWorkersAndTiles) {
  ExpectSameCostsWhateverTheWorkers(camera, shape, foreground);
}

// track's paths: the root particles' coarse scorer (--root-score-size 80x60) and the
// default chord tolerance of track's scorers (0.5 px).
TEST_F(ScorerTest, SameCostsWhateverTheWorkersAtTheRootParticlesCoarseResolution) {
  ExpectSameCostsWhateverTheWorkers(camera, shape, foreground, 80, 60, 0.5);
}

TEST_F(ScorerTest, SameCostsWhateverTheWorkersAtTracksChordTolerance) {
  ExpectSameCostsWhateverTheWorkers(camera, shape, foreground, 160, 120, 0.5);
}

TEST_F(ScorerTest, SameCostsWhateverTheWorkersWithLensDistortion) {
  const Camera distorted = DistortedSideCamera();
  ExpectSameCostsWhateverTheWorkers(distorted, shape, RenderSilhouette(distorted, shape, truth));
}

TEST_F(ScorerTest, ANewForegroundReachesTheWorkerProcesses) {
  const std::vector<Pose> candidates = test::CandidateBatch(40, 5);
  using Options = SilhouetteScorer::Options;
  SilhouetteScorer one(camera, shape, 160, 120, Options{.threads = 1, .processes = false});
  SilhouetteScorer processes(camera, shape, 160, 120, Options{.threads = 2});
  ASSERT_TRUE(processes.UsesProcesses());
  std::vector<double> a(candidates.size()), b(candidates.size());
  for (const cv::Mat& mask : {foreground, cv::Mat(cv::Mat::zeros(camera.height, camera.width, CV_8UC1))}) {
    one.SetForeground(mask);
    processes.SetForeground(mask);
    one.Score(candidates, a);
    processes.Score(candidates, b);
    EXPECT_EQ(a, b);
  }
  EXPECT_EQ(cv::countNonZero(processes.ScoringForeground()), 0);
  EXPECT_GT(processes.WorkerCpuSeconds(), 0);
  EXPECT_GT(one.WorkerCpuSeconds(), 0);
}

TEST_F(ScorerTest, PiecesBehindTheCameraOrNotFiniteAreNotDrawn) {
  SilhouetteScorer scorer(camera, shape, 160, 120, 1);
  scorer.SetForeground(cv::Mat::zeros(camera.height, camera.width, CV_8UC1));
  Pose behind = truth, broken = truth;
  behind.row(1).array() -= 20000;  // 15 m behind the camera
  broken.col(J(Joint::LKnee)).setConstant(std::numeric_limits<double>::quiet_NaN());
  const std::vector<Pose> candidates = {truth, behind, broken};
  std::vector<double> costs(3);
  scorer.Score(candidates, costs);
  EXPECT_GT(costs[0], 500);
  EXPECT_EQ(costs[1], 0);
  // Only the thigh and shank touching the knee are missing.
  EXPECT_LT(costs[2], costs[0]);
  EXPECT_GT(costs[2], 0.6 * costs[0]);
}

TEST_F(ScorerTest, RejectsMasksOfTheWrongSizeOrType) {
  SilhouetteScorer scorer(camera, shape, 160, 120, 1);
  EXPECT_THROW(scorer.SetForeground(cv::Mat::zeros(240, 320, CV_8UC1)), Error);
  EXPECT_THROW(scorer.SetForeground(cv::Mat::zeros(camera.height, camera.width, CV_8UC3)), Error);
  std::vector<Pose> candidates(3, truth);
  std::vector<double> costs(2);
  EXPECT_THROW(scorer.Score(candidates, costs), Error);
}


// ---- The colour-layout term ----

TEST(ColourScatter, SumsEachPartsChromaticityScatterAboutItsOwnMean) {
  // 4 x 3 scoring pixels; labels 0 = background. Pixel (1, 1) is outside the foreground.
  const uint8_t labels[3][4] = {{1, 1, 2, 2}, {1, 5, 2, 0}, {5, 5, 2, 0}};
  const uint8_t foreground[12] = {255, 255, 255, 255, 255, 0, 255, 255, 255, 255, 255, 255};
  const uint8_t chroma[24] = {10, 0, 20, 0, 100, 50, 100, 50,    // row 0: (a, b) per pixel
                              30, 0, 77, 77, 100, 80, 9, 9,      // row 1
                              40, 40, 60, 40, 100, 20, 9, 9};    // row 2
  const uint8_t* rows[3] = {labels[0], labels[1], labels[2]};
  constexpr double kUnit = 255.0 * 255.0;
  // Part 1: a = 10, 20, 30 (b = 0): scatter 200. Part 2: b = 50, 50, 80, 20: 1800.
  // Part 5 (torso-head): (40, 40) and (60, 40), its pixel outside the foreground left out: 200.
  EXPECT_DOUBLE_EQ(ColourScatter(rows, foreground, chroma, 4, ColourBox{0, 0, 4, 3}), 2200.0 / kUnit);
  // Only the pixels within the box count. x < 3, y < 2: part 1 as before, part 2 b = 50, 80.
  EXPECT_DOUBLE_EQ(ColourScatter(rows, foreground, chroma, 4, ColourBox{0, 0, 3, 2}), (200.0 + 450.0) / kUnit);
  // x >= 1, y >= 1: part 2 b = 80, 20 (1800); part 5 one pixel (0).
  EXPECT_DOUBLE_EQ(ColourScatter(rows, foreground, chroma, 4, ColourBox{1, 1, 4, 3}), 1800.0 / kUnit);
  EXPECT_EQ(ColourScatter(rows, foreground, chroma, 4, ColourBox{}), 0.0);
}

TEST(CountMismatch, CountsBytesWhereExactlyOneIsZeroForABinaryForeground) {
  std::vector<uint8_t> a(53), b(53);  // 3 SIMD blocks and a tail
  long expected = 0;
  for (int i = 0; i < 53; ++i) {
    a[i] = static_cast<uint8_t>((i * 7) % 4 == 0 ? 0 : i % 6);
    b[i] = static_cast<uint8_t>(i % 3 == 0 ? 0 : 255);
    expected += (a[i] == 0) != (b[i] == 0);
  }
  EXPECT_GT(expected, 10);
  EXPECT_EQ(CountMismatch(a.data(), b.data(), 53), expected);
  std::vector<uint8_t> binary(53);
  for (int i = 0; i < 53; ++i) binary[i] = a[i] == 0 ? 0 : 255;
  EXPECT_EQ(CountMismatch(a.data(), binary.data(), 53), 0);
}

TEST(CountMismatch, UncertainForegroundCostsNothingCoveredOrNot) {
  std::vector<uint8_t> figure(45), foreground(45);  // 2 SIMD blocks and a tail
  long expected = 0;
  for (int i = 0; i < 45; ++i) {
    figure[i] = static_cast<uint8_t>(i % 2 == 0 ? 0 : 1 + i % 5);
    foreground[i] = static_cast<uint8_t>(i % 3 == 0 ? 0 : i % 3 == 1 ? 255 : kUncertainForeground);
    if (foreground[i] != kUncertainForeground) expected += (figure[i] == 0) != (foreground[i] == 0);
  }
  EXPECT_GT(expected, 8);
  EXPECT_EQ(CountMismatch(figure.data(), foreground.data(), 45), expected);
}

TEST_F(ScorerTest, UncertainPixelsOnlyAddNoCost) {
  // Half of the foreground marked uncertain: a candidate covering it or not costs the same,
  // and the costs are the binary ones with those pixels left out.
  cv::Mat uncertain = cv::Mat::zeros(foreground.size(), CV_8UC1);
  uncertain(cv::Rect(0, foreground.rows / 2, foreground.cols, foreground.rows / 2)).setTo(255);
  uncertain &= foreground;
  ASSERT_GT(cv::countNonZero(uncertain), 500);
  SilhouetteScorer plain(camera, shape, 160, 120, 2), weighed(camera, shape, 160, 120, 2);
  plain.SetForeground(foreground);
  weighed.SetForeground(foreground, uncertain);
  const cv::Mat& scoring = weighed.ScoringForeground();
  EXPECT_GT(cv::countNonZero(scoring == kUncertainForeground), 20);
  EXPECT_EQ(cv::countNonZero(scoring), cv::countNonZero(plain.ScoringForeground()));
  std::vector<Pose> candidates = test::CandidateBatch(21, 5);
  candidates[0] = truth;
  std::vector<double> costs(candidates.size());
  weighed.Score(candidates, costs);
  SilhouetteRenderer renderer(camera, shape, 160, 120);
  cv::Mat mask;
  const cv::Mat sure = scoring == 255, possible = scoring != 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    renderer.Render(candidates[i], mask);
    const long expected = cv::countNonZero(mask & ~possible) + cv::countNonZero(~mask & sure);
    EXPECT_EQ(costs[i], expected) << "candidate " << i;
  }
  // An all-zero uncertain mask changes nothing.
  weighed.SetForeground(foreground, cv::Mat::zeros(foreground.size(), CV_8UC1));
  EXPECT_EQ(cv::countNonZero(weighed.ScoringForeground() != plain.ScoringForeground()), 0);
  EXPECT_THROW(weighed.SetForeground(foreground, cv::Mat::zeros(10, 10, CV_8UC1)), Error);
}

class ColourTermTest : public ScorerTest {
 protected:
  // The walker heading along +x, seen from its side, rendered with one colour per part
  // (synth's palette) over a grey scene; `mirror` is its reflection in the plane of its
  // walk: the same binary silhouette but for perspective, the other leg and arm nearer.
  Pose side_on = test::WalkingPose(0.25, 0.0, 40, 0);
  Pose mirror = Mirrored(side_on);
  cv::Mat frame = ShadedFrame(side_on);
  cv::Mat mask = RenderSilhouette(camera, shape, side_on);

  static Pose Mirrored(const Pose& pose) {
    Pose out = pose;
    out.row(1) = 2 * pose(1, J(Joint::Pelvis)) - pose.row(1).array();
    return out;
  }
  // Costs of `candidates` against the walker's mask: the silhouette alone, and with the
  // colour term at `weight` for `colours` (CV_8UC3 at the camera's size).
  struct Costs {
    std::vector<double> silhouette, total;
  };
  Costs Score(const std::vector<Pose>& candidates, double weight, const cv::Mat& colours) const {
    SilhouetteScorer plain(camera, shape, 160, 120, 2);
    SilhouetteScorer coloured(camera, shape, 160, 120, {.threads = 2, .colour_weight = weight});
    plain.SetForeground(mask);
    coloured.SetForeground(mask);
    coloured.SetColour(colours);
    Costs costs{std::vector<double>(candidates.size()), std::vector<double>(candidates.size())};
    plain.Score(candidates, costs.silhouette);
    coloured.Score(candidates, costs.total);
    return costs;
  }
  cv::Mat ShadedFrame(const Pose& pose) const {
    ShadedRenderer renderer(camera, shape);
    ShadedLayers layers;
    renderer.Render(pose, layers);
    cv::Mat out;
    ShadedRenderer::Composite(cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(128, 128, 128)), layers, 0, out);
    return out;
  }
};

TEST_F(ColourTermTest, OnAFrameOfOneColourCostsAreTheSilhouettesAlone) {
  std::vector<Pose> candidates = test::CandidateBatch(37, 9);
  candidates.push_back(side_on);
  const Costs costs = Score(candidates, 50, cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(30, 200, 90)));
  EXPECT_EQ(costs.silhouette, costs.total);
  EXPECT_EQ(SilhouetteScorer(camera, shape, 160, 120, {.threads = 1, .colour_weight = 50}).ColourWeight(), 50);
}

TEST_F(ColourTermTest, TheNearerPartsOcclusionSeparatesAWalkerFromItsMirrorImage) {
  const Costs costs = Score({side_on, mirror}, 1, frame);
  const double scatter_truth = costs.total[0] - costs.silhouette[0];
  const double scatter_mirror = costs.total[1] - costs.silhouette[1];
  // With the mirror image the far leg and arm are drawn over the near ones' pixels, so
  // those parts each cover two colours.
  RecordProperty("scatter_truth", std::to_string(scatter_truth));
  RecordProperty("scatter_mirror", std::to_string(scatter_mirror));
  EXPECT_GT(scatter_mirror, 1.5 * scatter_truth);
  EXPECT_GT(scatter_mirror - scatter_truth, 0.5);  // in pixels of cost at colour_weight 1
}

TEST_F(ColourTermTest, SameCostsWhateverTheWorkers) {
  const std::vector<Pose> candidates = test::CandidateBatch(300, 13);
  using Options = SilhouetteScorer::Options;
  SilhouetteScorer one(camera, shape, 160, 120, Options{.threads = 1, .processes = false, .colour_weight = 10});
  SilhouetteScorer processes(camera, shape, 160, 120, Options{.threads = 2, .tiles_x = 3, .colour_weight = 10});
  ASSERT_TRUE(processes.UsesProcesses());
  std::vector<double> a(candidates.size()), b(candidates.size()), silhouettes(candidates.size());
  for (SilhouetteScorer* scorer : {&one, &processes}) {
    scorer->SetForeground(mask);
    scorer->SetColour(frame);
  }
  one.Score(candidates, a);
  processes.Score(candidates, b);
  EXPECT_EQ(a, b);
  SilhouetteScorer plain(camera, shape, 160, 120, 1);
  plain.SetForeground(mask);
  plain.Score(candidates, silhouettes);
  int larger = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_GE(a[i], silhouettes[i]);
    larger += a[i] > silhouettes[i];
  }
  EXPECT_GT(larger, 250);  // the term is there
}

TEST_F(ColourTermTest, ANewForegroundWithoutItsColoursScoresTheSilhouetteAlone) {
  SilhouetteScorer plain(camera, shape, 160, 120, 1);
  SilhouetteScorer coloured(camera, shape, 160, 120, {.threads = 2, .colour_weight = 5});
  plain.SetForeground(mask);
  coloured.SetForeground(mask);
  coloured.SetColour(frame);
  const std::vector<Pose> candidates = {side_on, mirror};
  std::vector<double> a(2), b(2);
  coloured.Score(candidates, b);
  plain.Score(candidates, a);
  EXPECT_GT(b[1], a[1]);  // the term is there ...
  coloured.SetForeground(mask);  // ... and not for a frame whose colours were not given
  coloured.Score(candidates, b);
  EXPECT_EQ(a, b);
}

TEST_F(ColourTermTest, RejectsFramesOfTheWrongSizeOrType) {
  SilhouetteScorer scorer(camera, shape, 160, 120, {.threads = 1, .colour_weight = 1});
  EXPECT_THROW(scorer.SetColour(cv::Mat::zeros(240, 320, CV_8UC3)), Error);
  EXPECT_THROW(scorer.SetColour(cv::Mat::zeros(camera.height, camera.width, CV_8UC1)), Error);
}

}  // namespace
}  // namespace hdtrack::render
