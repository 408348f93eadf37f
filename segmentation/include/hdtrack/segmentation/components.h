#pragma once
// 8-connected components of a binary mask with their area, box and centre of gravity, by
// run-length labelling: rows are cut into runs of foreground, overlapping runs of adjacent
// rows are joined (union-find), and the statistics are summed per run. Its cost follows the
// number of runs, not of pixels: on a sparse 640x480 foreground it takes a small fraction of
// cv::connectedComponentsWithStats (whose statistics pass dominates, see docs/BENCHMARKS.md),
// and it gives the same components (tests/segmentation/test_seg.cpp checks it against OpenCV).
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace hdtrack::seg {

struct Component {
  cv::Rect box;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // mean pixel position (pixel centres at integers)
  int area = 0;
};

class ComponentLabeller {
 public:
  // Components of the non-zero pixels of a CV_8U mask, in raster order of their first pixel.
  // Buffers are kept between calls (no allocation once they have grown).
  const std::vector<Component>& Label(const cv::Mat& mask);
  // Zeroes the pixels of component `index` (from the last Label call) in `mask`.
  void Erase(int index, cv::Mat& mask) const;

 private:
  struct Run {
    int y, begin, end;  // pixels [begin, end) of row y
    int link;           // union-find parent while labelling, then the component index
  };
  int Root(int run);

  std::vector<Run> runs_;
  std::vector<int> component_of_root_;
  std::vector<Eigen::Vector2d> sums_;
  std::vector<Component> components_;
};

}  // namespace hdtrack::seg
