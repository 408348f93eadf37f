#include "hdtrack/segmentation/blob.h"

#include <algorithm>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace hdtrack::seg {
namespace {

cv::Mat EllipseKernel(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

}  // namespace

BlobFinder::BlobFinder(CleanupOptions cleanup, BlobOptions blob)
    : cleanup_(cleanup), blob_(blob),
      open_kernel_(EllipseKernel(std::max(cleanup.open_radius, 0))),
      close_kernel_(EllipseKernel(std::max(cleanup.close_radius, 0))) {}

std::optional<Blob> BlobFinder::Find(const cv::Mat& raw, cv::Mat& cleaned) {
  CV_Assert(raw.type() == CV_8U);
  const cv::Mat* source = &raw;
  if (cleanup_.open_radius > 0) {
    cv::morphologyEx(raw, scratch_, cv::MORPH_OPEN, open_kernel_);
    source = &scratch_;
  }
  if (cleanup_.close_radius > 0)
    cv::morphologyEx(*source, cleaned, cv::MORPH_CLOSE, close_kernel_);
  else
    source->copyTo(cleaned);

  const std::vector<Component>& components = labeller_.Label(cleaned);
  const int count = static_cast<int>(components.size());
  int largest = -1;
  for (int k = 0; k < count; ++k) {
    const int area = components[k].area;
    if (area < cleanup_.min_component_area) {
      labeller_.Erase(k, cleaned);
      continue;
    }
    if (area >= blob_.min_area && (largest < 0 || area > components[largest].area)) largest = k;
  }
  if (largest < 0) {
    previous_.reset();
    return std::nullopt;
  }

  int chosen = largest;
  if (blob_.prefer_previous && previous_) {
    const double min_area = std::max<double>(blob_.min_area, blob_.previous_min_share * components[largest].area);
    double best = std::numeric_limits<double>::infinity();
    for (int k = 0; k < count; ++k) {
      if (components[k].area < min_area) continue;
      const double distance = (components[k].centroid - previous_->centroid).squaredNorm();
      if (distance < best) {
        best = distance;
        chosen = k;
      }
    }
  }

  Blob blob;
  blob.box = components[chosen].box;
  blob.area = components[chosen].area;
  Eigen::Vector2d weighted = components[chosen].centroid * blob.area;
  if (blob_.merge_margin > 0) {
    // Grow until no further fragment is near: a chain of pieces is taken whole.
    merged_.assign(count, 0);
    merged_[chosen] = 1;
    for (bool grew = true; grew;) {
      grew = false;
      const int margin = static_cast<int>(blob_.merge_margin * blob.box.height + 0.5);
      const cv::Rect reach(blob.box.x - margin, blob.box.y - margin, blob.box.width + 2 * margin,
                           blob.box.height + 2 * margin);
      for (int k = 0; k < count; ++k) {
        const Component& c = components[k];
        if (merged_[k] || c.area < cleanup_.min_component_area) continue;
        if ((c.box & reach).area() == 0) continue;
        merged_[k] = 1;
        grew = true;
        blob.box |= c.box;
        blob.area += c.area;
        weighted += c.centroid * c.area;
        ++blob.components;
      }
    }
  }
  blob.centroid = weighted / blob.area;
  previous_ = blob;
  return blob;
}

}  // namespace hdtrack::seg
