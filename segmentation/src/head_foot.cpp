#include "hdtrack/segmentation/head_foot.h"

#include <algorithm>
#include <cmath>

namespace hdtrack::seg {
namespace {

// Mean column of the foreground in rows [first, last) of the box; NaN when empty.
double MeanColumn(const cv::Mat& foreground, const cv::Rect& box, int first, int last) {
  double sum = 0;
  long count = 0;
  for (int y = std::max(first, box.y); y < std::min(last, box.y + box.height); ++y) {
    const auto* row = foreground.ptr<std::uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x)
      if (row[x]) {
        sum += x;
        ++count;
      }
  }
  return count ? sum / static_cast<double>(count) : std::nan("");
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
  const int band = std::max(1, static_cast<int>(std::lround(options.band * b.height)));
  HeadFoot points;
  // Pixel centres are integers: the blob's outer edges lie half a pixel beyond its first and last rows.
  points.head_px = {MeanColumn(foreground, b, b.y, b.y + band), b.y - 0.5};
  points.foot_px = {MeanColumn(foreground, b, b.y + b.height - band, b.y + b.height), b.y + b.height - 0.5};
  if (!std::isfinite(points.head_px.x()) || !std::isfinite(points.foot_px.x())) return reject(HeadFootReject::Shape);
  if (reason) *reason = HeadFootReject::None;
  return points;
}

}  // namespace hdtrack::seg
