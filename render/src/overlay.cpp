#include "hdtrack/render/overlay.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"

namespace hdtrack::render {
namespace {

// The part a bone is drawn in: its child joint's part (torso and head otherwise).
Part BonePart(int child) {
  for (Part part : {Part::LeftLeg, Part::RightLeg, Part::LeftArm, Part::RightArm})
    for (int j : PartJoints(part))
      if (j == child) return part;
  return Part::TorsoHead;
}

cv::Scalar ToScalar(const cv::Vec3b& c) { return cv::Scalar(c[0], c[1], c[2]); }

cv::Point ToPoint(const Eigen::Vector2d& p) {
  // cv::line with shift = 4: coordinates in 1/16 pixel.
  return cv::Point(static_cast<int>(std::lround(p.x() * 16)), static_cast<int>(std::lround(p.y() * 16)));
}

bool Finite(const Eigen::Vector2d& p) { return std::isfinite(p.x()) && std::isfinite(p.y()) && p.cwiseAbs().maxCoeff() < 1e6; }

}  // namespace

void DrawSkeleton2d(cv::Mat& image, const Landmarks2d& uv, int thickness, const PartColours& colours) {
  for (const Bone& bone : Bones()) {
    const Eigen::Vector2d a = uv.col(bone.parent), b = uv.col(bone.child);
    if (!Finite(a) || !Finite(b)) continue;
    cv::line(image, ToPoint(a), ToPoint(b), ToScalar(colours[static_cast<int>(BonePart(bone.child))]), thickness,
             cv::LINE_AA, 4);
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector2d p = uv.col(j);
    if (!Finite(p)) continue;
    cv::circle(image, ToPoint(p), (thickness + 1) * 16, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA, 4);
  }
}

void DrawSkeleton(cv::Mat& image, const ImageProjection& projection, const Pose& pose, int thickness,
                  const PartColours& colours) {
  Landmarks2d uv;
  projection.ProjectPose(pose, uv);
  DrawSkeleton2d(image, uv, thickness, colours);
}

void DrawMaskOutline(cv::Mat& image, const cv::Mat& mask, const cv::Scalar& colour, int thickness) {
  if (mask.size() != image.size() || mask.type() != CV_8UC1)
    throw Error("DrawMaskOutline: the mask must be CV_8U of the image size");
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(image, contours, -1, colour, thickness, cv::LINE_AA);
}

void TintMask(cv::Mat& image, const cv::Mat& mask, const cv::Scalar& colour, double alpha) {
  if (mask.size() != image.size() || mask.type() != CV_8UC1)
    throw Error("TintMask: the mask must be CV_8U of the image size");
  cv::Mat tinted;
  cv::addWeighted(image, 1 - alpha, cv::Mat(image.size(), image.type(), colour), alpha, 0, tinted);
  tinted.copyTo(image, mask);
}

cv::Mat SideViewPanel(const Pose& pose, cv::Size size, double stature_mm, const cv::Scalar& background,
                      int thickness, const PartColours& colours) {
  cv::Mat panel(size, CV_8UC3, background);
  const double px_per_mm = 0.85 * size.height / stature_mm;
  const Eigen::Vector2d origin(size.width / 2.0, 0.93 * size.height);  // pelvis column, ground line
  cv::line(panel, cv::Point(0, static_cast<int>(origin.y())), cv::Point(size.width, static_cast<int>(origin.y())),
           cv::Scalar(110, 110, 110), 1, cv::LINE_AA);
  // Facing +x about the pelvis, heights kept: the person walks to the right, feet on the line.
  Pose side = NormalisePose(pose);
  side.row(2) = pose.row(2);
  DrawSkeleton(panel, ImageProjection::Parallel(ParallelView::Side, px_per_mm, origin), side, thickness, colours);
  return panel;
}

cv::Mat SideBySide(const cv::Mat& left, const cv::Mat& right) {
  cv::Mat scaled = right;
  if (right.rows != left.rows)
    cv::resize(right, scaled, cv::Size(right.cols * left.rows / right.rows, left.rows), 0, 0, cv::INTER_AREA);
  cv::Mat out;
  cv::hconcat(left, scaled, out);
  return out;
}

void DrawLabel(cv::Mat& image, const std::string& text) {
  int baseline = 0;
  const double scale = std::max(0.4, image.rows / 900.0);
  const cv::Size box = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  cv::rectangle(image, cv::Rect(4, 4, box.width + 8, box.height + baseline + 8), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(image, text, cv::Point(8, 8 + box.height), cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

}  // namespace hdtrack::render
