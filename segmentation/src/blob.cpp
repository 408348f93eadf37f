#include "hdtrack/segmentation/blob.h"

#include <algorithm>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace hdtrack::seg {
namespace {

cv::Mat EllipseKernel(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

cv::Rect ComponentBox(const cv::Mat& stats, int label) {
  return {stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
          stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT)};
}

int ComponentArea(const cv::Mat& stats, int label) { return stats.at<int>(label, cv::CC_STAT_AREA); }

Eigen::Vector2d ComponentCentroid(const cv::Mat& centroids, int label) {
  return {centroids.at<double>(label, 0), centroids.at<double>(label, 1)};
}

// Zeroes the pixels of one component inside its own box.
void EraseComponent(const cv::Mat& labels, const cv::Mat& stats, int label, cv::Mat& mask) {
  const cv::Rect box = ComponentBox(stats, label);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const int* l = labels.ptr<int>(y);
    std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x)
      if (l[x] == label) m[x] = 0;
  }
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

  const int count = cv::connectedComponentsWithStats(cleaned, labels_, stats_, centroids_, 8, CV_32S);
  // Label 0 is the background.
  int largest = -1;
  for (int label = 1; label < count; ++label) {
    const int area = ComponentArea(stats_, label);
    if (area < cleanup_.min_component_area) {
      EraseComponent(labels_, stats_, label, cleaned);
      continue;
    }
    if (area >= blob_.min_area && (largest < 0 || area > ComponentArea(stats_, largest))) largest = label;
  }
  if (largest < 0) {
    previous_.reset();
    return std::nullopt;
  }

  int chosen = largest;
  if (blob_.prefer_previous && previous_) {
    const double min_area = std::max<double>(blob_.min_area, blob_.previous_min_share * ComponentArea(stats_, largest));
    double best = std::numeric_limits<double>::infinity();
    for (int label = 1; label < count; ++label) {
      if (ComponentArea(stats_, label) < min_area) continue;
      const double distance = (ComponentCentroid(centroids_, label) - previous_->centroid).squaredNorm();
      if (distance < best) {
        best = distance;
        chosen = label;
      }
    }
  }

  Blob blob;
  blob.box = ComponentBox(stats_, chosen);
  blob.area = ComponentArea(stats_, chosen);
  Eigen::Vector2d weighted = ComponentCentroid(centroids_, chosen) * blob.area;
  if (blob_.merge_margin > 0) {
    // Grow until no further fragment is near: a chain of pieces is taken whole.
    merged_.assign(count, 0);
    merged_[chosen] = 1;
    for (bool grew = true; grew;) {
      grew = false;
      const int margin = static_cast<int>(blob_.merge_margin * blob.box.height + 0.5);
      const cv::Rect reach(blob.box.x - margin, blob.box.y - margin, blob.box.width + 2 * margin,
                           blob.box.height + 2 * margin);
      for (int label = 1; label < count; ++label) {
        const int area = ComponentArea(stats_, label);
        if (merged_[label] || area < cleanup_.min_component_area) continue;
        const cv::Rect box = ComponentBox(stats_, label);
        if ((box & reach).area() == 0) continue;
        merged_[label] = 1;
        grew = true;
        blob.box |= box;
        blob.area += area;
        weighted += ComponentCentroid(centroids_, label) * area;
        ++blob.components;
      }
    }
  }
  blob.centroid = weighted / blob.area;
  previous_ = blob;
  return blob;
}

}  // namespace hdtrack::seg
