#include "hdtrack/segmentation/head_foot.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace hdtrack::seg {
namespace {

// The blob's main axis (second moments of its pixels): the centroid and dx/dy along it. A
// walking person's legs and arms swing about the body's vertical, so the axis follows the
// body's vertical better than the columns of the head top and the lowest foot (the stance
// foot is up to half a stride from under the head).
bool MainAxis(const cv::Mat& foreground, const cv::Rect& box, Eigen::Vector2d& centroid, double& slope) {
  const cv::Moments m = cv::moments(foreground(box), true);
  if (m.m00 <= 0) return false;
  centroid = {box.x + m.m10 / m.m00, box.y + m.m01 / m.m00};
  // Angle of the major axis from the image's vertical: tan(2 phi) = 2 mu11 / (mu02 - mu20).
  const double phi = 0.5 * std::atan2(2 * m.mu11, m.mu02 - m.mu20);
  slope = std::tan(phi);
  return std::isfinite(slope);
}

}  // namespace

const char* HeadFootRejectName(HeadFootReject reason) {
  switch (reason) {
    case HeadFootReject::None: return "kept";
    case HeadFootReject::Border: return "touches the image border";
    case HeadFootReject::Small: return "too small";
    case HeadFootReject::Shape: return "not upright-person shaped";
    case HeadFootReject::Fragments: return "in too many pieces";
  }
  return "?";
}

std::optional<HeadFoot> FindHeadFoot(const cv::Mat& foreground, const Blob& blob, const HeadFootOptions& options,
                                     HeadFootReject* reason) {
  const auto reject = [&](HeadFootReject why) -> std::optional<HeadFoot> {
    if (reason) *reason = why;
    return std::nullopt;
  };
  const cv::Rect& b = blob.box;
  const int m = options.border_margin_px;
  if (b.x < m || b.y < m || b.x + b.width > foreground.cols - m || b.y + b.height > foreground.rows - m)
    return reject(HeadFootReject::Border);
  if (b.height < options.min_height_px) return reject(HeadFootReject::Small);
  const double aspect = static_cast<double>(b.height) / std::max(1, b.width);
  if (aspect < options.min_aspect || aspect > options.max_aspect) return reject(HeadFootReject::Shape);
  if (blob.components > options.max_components) return reject(HeadFootReject::Fragments);
  Eigen::Vector2d centroid;
  double slope = 0;
  if (!MainAxis(foreground, b, centroid, slope)) return reject(HeadFootReject::Shape);
  HeadFoot points;
  // Rows: the blob's outer edges, half a pixel beyond its first and last rows (pixel centres are integers).
  const double top = b.y - 0.5, bottom = b.y + b.height - 0.5;
  points.head_px = {centroid.x() + (top - centroid.y()) * slope, top};
  points.foot_px = {centroid.x() + (bottom - centroid.y()) * slope, bottom};
  if (reason) *reason = HeadFootReject::None;
  return points;
}

}  // namespace hdtrack::seg
