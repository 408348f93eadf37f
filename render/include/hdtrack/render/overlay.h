#pragma once
// Drawing helpers for overlay videos (`hdtrack track --overlay`, paper figure 10):
// the fitted figure's outline and skeleton over a frame, and a side view of the 3D
// skeleton in a panel beside it. All draw into BGR CV_8UC3 images, anti-aliased lines.
#include <opencv2/core.hpp>

#include "hdtrack/core/body/projection.h"
#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/render/palette.h"

namespace hdtrack::render {

// Bones (per-part colours) and joint dots of 2D landmarks; NaN joints and bones
// touching them are skipped.
void DrawSkeleton2d(cv::Mat& image, const Landmarks2d& uv, int thickness = 2,
                    const PartColours& colours = DefaultPartColours());
// The same for a world pose seen through `projection` (camera or parallel view).
void DrawSkeleton(cv::Mat& image, const ImageProjection& projection, const Pose& pose, int thickness = 2,
                  const PartColours& colours = DefaultPartColours());

// Outline of a binary mask (e.g. SilhouetteRenderer's full-resolution silhouette of
// the fitted pose): its outer and inner contours drawn in `colour`.
void DrawMaskOutline(cv::Mat& image, const cv::Mat& mask, const cv::Scalar& colour, int thickness = 1);
// Blends `colour` into the masked pixels: pixel = (1 - alpha) pixel + alpha colour.
void TintMask(cv::Mat& image, const cv::Mat& mask, const cv::Scalar& colour, double alpha = 0.35);

// A `size` panel showing the skeleton from the person's own side (parallel
// projection after turning the pose to face +x about its pelvis: the person walks
// to the right), at a fixed scale that fits `stature_mm` in 85 % of the height,
// feet on a ground line near the bottom, pelvis centred horizontally.
cv::Mat SideViewPanel(const Pose& pose, cv::Size size, double stature_mm,
                      const cv::Scalar& background = cv::Scalar(40, 40, 40), int thickness = 2,
                      const PartColours& colours = DefaultPartColours());

// `left` and `right` side by side (right scaled to left's height when they differ).
cv::Mat SideBySide(const cv::Mat& left, const cv::Mat& right);

// A short label in the top-left corner (white on a dark box), e.g. frame number and status.
void DrawLabel(cv::Mat& image, const std::string& text);

}  // namespace hdtrack::render
