#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/render/overlay.h"
#include "hdtrack/render/shaded.h"
#include "hdtrack/render/silhouette.h"
#include "hdtrack/render/view_camera.h"
#include "mask_iou.h"
#include "walk_poses.h"

namespace hdtrack::render {
namespace {

// The scoring geometry sampled at the 2x2 anti-aliasing positions, half-coverage rule.
cv::Mat SupersampledSilhouette(const Camera& camera, const Pose& pose) {
  SilhouetteRenderer renderer(camera, BodyShape{}, 2 * camera.width, 2 * camera.height);
  cv::Mat small;
  DownsampleMask(renderer.Render(pose), camera.width, camera.height, small);
  return small;
}

TEST(Shaded, CoverageIsTheFigure) {
  const Camera camera = test::SideViewCamera(320, 240);
  ShadedRenderer renderer(camera, BodyShape{});
  ShadedLayers layers;
  for (double t : {0.0, 0.3, 0.6}) {
    const Pose pose = test::WalkingPose(t, 0.2);
    renderer.Render(pose, layers);
    ASSERT_EQ(layers.coverage.size(), cv::Size(320, 240));
    EXPECT_TRUE(layers.shadow.empty());
    EXPECT_GT(test::MaskIoU(layers.Mask(), SupersampledSilhouette(camera, pose)), 0.99);
    // Premultiplied colour: black where nothing is drawn, lit where the figure is.
    cv::Mat grey;
    cv::cvtColor(layers.colour, grey, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::countNonZero(grey & (layers.coverage == 0)), 0);
    EXPECT_EQ(cv::countNonZero((grey == 0) & (layers.coverage == 255)), 0);
  }
}

TEST(Shaded, LensDistortionIsResampledExactly) {
  Camera camera = test::SideViewCamera(320, 240);
  camera.distortion << -0.3, 0.1, 0.001, -0.001, 0;
  ShadedRenderer renderer(camera, BodyShape{});
  ShadedLayers layers;
  const Pose pose = test::WalkingPose(0.2, 0.0, 900, 200);  // off centre, where distortion is strong
  renderer.Render(pose, layers);
  EXPECT_GT(test::MaskIoU(layers.Mask(), SupersampledSilhouette(camera, pose)), 0.98);
  Camera pinhole = camera;
  pinhole.distortion.setZero();
  EXPECT_LT(test::MaskIoU(layers.Mask(), SupersampledSilhouette(pinhole, pose)), 0.9);  // distortion matters here
}

TEST(Shaded, ShadowLiesOnTheGroundAlongTheLight) {
  const Camera camera = test::SideViewCamera(320, 240);
  ShadingOptions options;
  options.shadow = true;
  ShadedRenderer renderer(camera, BodyShape{}, options);
  ShadedLayers layers;
  const Pose pose = test::WalkingPose(0.1);
  renderer.Render(pose, layers);
  ASSERT_EQ(layers.shadow.size(), layers.coverage.size());
  const Eigen::Vector3d light = renderer.LightDirection();
  EXPECT_GT(light.z(), 0);
  // The shadow of the pelvis and of the head: P - (P.z / L.z) L on the ground.
  for (int j : {J(Joint::Pelvis), J(Joint::Head), J(Joint::Thorax)}) {
    const Eigen::Vector3d p = pose.col(j);
    const Eigen::Vector2d pixel = camera.Project(p - (p.z() / light.z()) * light);
    const int u = static_cast<int>(std::lround(pixel.x())), v = static_cast<int>(std::lround(pixel.y()));
    ASSERT_TRUE(u >= 0 && v >= 0 && u < 320 && v < 240) << JointName(j);
    EXPECT_EQ(layers.shadow.at<uint8_t>(v, u), 255) << JointName(j);
  }
  // Nothing above the horizon is in shadow.
  EXPECT_EQ(cv::countNonZero(layers.shadow(cv::Rect(0, 0, 320, 115))), 0);
  // Compositing darkens the background under the shadow and leaves it elsewhere.
  const cv::Mat background(240, 320, CV_8UC3, cv::Scalar(200, 200, 200));
  cv::Mat frame;
  ShadedRenderer::Composite(background, layers, 0.5, frame);
  const cv::Mat shadow_only = (layers.shadow == 255) & (layers.coverage == 0);
  ASSERT_GT(cv::countNonZero(shadow_only), 50);
  EXPECT_NEAR(cv::mean(frame, shadow_only)[0], 100, 1);
  const cv::Mat clear = (layers.shadow == 0) & (layers.coverage == 0);
  EXPECT_EQ(cv::mean(frame, clear)[0], 200);
}

TEST(Shaded, TextureVariesTheSurfaceAndIsSeeded) {
  const Camera camera = test::SideViewCamera(320, 240);
  const Pose pose = test::WalkingPose(0.4);
  ShadingOptions flat, textured;
  textured.texture = 0.3;
  ShadedLayers a, b, c;
  ShadedRenderer(camera, BodyShape{}, flat).Render(pose, a);
  ShadedRenderer(camera, BodyShape{}, textured).Render(pose, b);
  textured.texture_seed = 99;
  ShadedRenderer(camera, BodyShape{}, textured).Render(pose, c);
  const cv::Mat inside = a.coverage == 255;
  EXPECT_EQ(cv::countNonZero(a.coverage != b.coverage), 0);  // texture changes colour only
  EXPECT_GT(cv::norm(a.colour, b.colour, cv::NORM_L1, inside), 0);
  EXPECT_GT(cv::norm(b.colour, c.colour, cv::NORM_L1, inside), 0);
  ShadedLayers again;
  textured.texture_seed = 1;
  ShadedRenderer(camera, BodyShape{}, textured).Render(pose, again);
  EXPECT_EQ(cv::norm(b.colour, again.colour, cv::NORM_INF), 0);
}

TEST(ViewCamera, ParsesTheViewNames) {
  EXPECT_EQ(ParseViewAngle("side"), 0);
  EXPECT_EQ(ParseViewAngle("front"), 90);
  EXPECT_EQ(ParseViewAngle("oblique:30"), 30);
  EXPECT_THROW(ParseViewAngle("oblique:120"), Error);
  EXPECT_THROW(ParseViewAngle("oblique:"), Error);
  EXPECT_THROW(ParseViewAngle("top"), Error);
}

TEST(ViewCamera, SideAndFrontFollowTheWalkingDirection) {
  GaitParams gait;
  gait.heading_rad = 0.5;
  const PoseSequence walk = SynthesizeWalk(gait, 45, 30);
  const Eigen::Vector3d d(std::cos(0.5), std::sin(0.5), 0);
  const ViewPlacement side = PlaceViewCamera(0, walk, 640, 480, gait.stature_mm);
  const Eigen::Vector3d side_axis = side.camera.rotation.row(2).transpose();
  EXPECT_NEAR(side_axis.dot(Eigen::Vector3d(-d.y(), d.x(), 0)), 1, 1e-3);  // the person moves right
  EXPECT_NEAR(side.figure_fraction, 0.6, 1e-9);
  EXPECT_NEAR(side.camera.Centre().z(), 0.5 * gait.stature_mm, 1e-6);
  const double u_start = side.camera.Project(walk.front().col(J(Joint::Pelvis))).x();
  const double u_end = side.camera.Project(walk.back().col(J(Joint::Pelvis))).x();
  EXPECT_GT(u_end, u_start);
  const ViewPlacement front = PlaceViewCamera(90, walk, 640, 480, gait.stature_mm);
  EXPECT_NEAR(front.camera.rotation.row(2).dot(-d), 1, 1e-3);
  for (const ViewPlacement* p : {&side, &front})
    for (const Pose& pose : walk)
      for (int j = 0; j < kNumJoints; ++j) {
        const Eigen::Vector2d uv = p->camera.Project(pose.col(j));
        EXPECT_TRUE(uv.x() > 0 && uv.y() > 0 && uv.x() < 640 && uv.y() < 480);
      }
}

TEST(ViewCamera, ALongWalkSeenFromTheSideGetsASmallerFigure) {
  GaitParams gait;
  const PoseSequence walk = SynthesizeWalk(gait, 300, 30);  // about 11 m
  const ViewPlacement side = PlaceViewCamera(0, walk, 640, 480, gait.stature_mm);
  EXPECT_LT(side.figure_fraction, 0.3);
  for (const Pose& pose : {walk.front(), walk.back()}) {
    const Eigen::Vector2d uv = side.camera.Project(pose.col(J(Joint::Pelvis)));
    EXPECT_TRUE(uv.x() > 0 && uv.x() < 640);
  }
}

TEST(Overlay, DrawsSkeletonOutlineAndSidePanel) {
  const Camera camera = test::SideViewCamera(320, 240);
  const Pose pose = test::WalkingPose(0.3);
  cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  DrawSkeleton(frame, ImageProjection::Perspective(camera), pose);
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d p = camera.Project(pose.col(j));
    EXPECT_EQ(frame.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x()))),
              cv::Vec3b(255, 255, 255))
        << JointName(j);
  }
  const cv::Mat silhouette = RenderSilhouette(camera, BodyShape{}, pose);
  cv::Mat outlined(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  DrawMaskOutline(outlined, silhouette, cv::Scalar(0, 255, 255));
  cv::Mat drawn;
  cv::cvtColor(outlined, drawn, cv::COLOR_BGR2GRAY);
  drawn = drawn > 0;
  cv::Mat interior, band;
  cv::erode(silhouette, interior, cv::Mat(), cv::Point(-1, -1), 2);
  cv::dilate(silhouette, band, cv::Mat(), cv::Point(-1, -1), 2);
  EXPECT_GT(cv::countNonZero(drawn), 100);
  EXPECT_EQ(cv::countNonZero(drawn & interior), 0);  // on the boundary only
  EXPECT_EQ(cv::countNonZero(drawn & ~band), 0);
  const cv::Mat panel = SideViewPanel(pose, cv::Size(120, 240), 1750);
  EXPECT_EQ(panel.size(), cv::Size(120, 240));
  cv::Mat panel_grey;
  cv::cvtColor(panel, panel_grey, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(panel_grey > 150), 20);  // joints drawn
  const cv::Mat both = SideBySide(frame, panel);
  EXPECT_EQ(both.size(), cv::Size(440, 240));
  TintMask(frame, silhouette, cv::Scalar(0, 0, 255), 0.5);
  DrawLabel(frame, "frame 12 ok");
}

}  // namespace
}  // namespace hdtrack::render
