#pragma once
// Foreground cleanup and the person blob: morphology on the raw Horprasert mask, connected
// components, and the component taken as the person (largest, or nearest the previous
// frame's), with nearby fragments (a head or a foot cut off by a thin neck or ankle) merged in.
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "hdtrack/segmentation/components.h"

namespace hdtrack::seg {

struct CleanupOptions {
  int open_radius = 1;   // opening (erode then dilate) with a (2r+1)^2 ellipse: removes speckle
  int close_radius = 1;  // closing afterwards: fills pinholes and thin cracks (larger radii
                         // also fill the gaps between arms and torso of a small figure)
  // Components smaller than this (pixels) are removed from the cleaned mask; 0 keeps all.
  int min_component_area = 20;
};

struct BlobOptions {
  int min_area = 200;  // pixels; smaller components are never the person
  // Follow the previous frame's blob: among components of at least this share of the
  // largest one, take the nearest to the previous centre of gravity.
  bool prefer_previous = true;
  double previous_min_share = 0.3;
  // Fragments whose box comes within this fraction of the person's box height of it are
  // merged into the person (0 disables).
  double merge_margin = 0.1;
};

struct Blob {
  cv::Rect box;               // bounding box in pixels (all merged components)
  Eigen::Vector2d centroid;   // centre of gravity of its pixels (x right, y down), pixels
  int area = 0;               // foreground pixels
  int components = 1;         // connected components merged into it
  int Bottom() const { return box.y + box.height; }  // one past the lowest row
};

// Cleans a raw 0/255 mask and finds the person; keeps its buffers between frames (no
// per-frame allocation once the frame size is fixed) and the previous blob.
class BlobFinder {
 public:
  explicit BlobFinder(CleanupOptions cleanup = {}, BlobOptions blob = {});
  // raw: CV_8U 0/255. cleaned receives the cleaned mask (may alias nothing else).
  std::optional<Blob> Find(const cv::Mat& raw, cv::Mat& cleaned);
  void Reset() { previous_.reset(); }
  const std::optional<Blob>& Previous() const { return previous_; }

 private:
  CleanupOptions cleanup_;
  BlobOptions blob_;
  cv::Mat open_kernel_, close_kernel_, scratch_;
  ComponentLabeller labeller_;
  std::vector<unsigned char> merged_;  // per component, while merging fragments
  std::optional<Blob> previous_;
};

}  // namespace hdtrack::seg
