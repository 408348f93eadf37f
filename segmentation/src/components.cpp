#include "hdtrack/segmentation/components.h"

#include <cstdint>
#include <cstring>

namespace hdtrack::seg {
namespace {

// First index >= x in [x, width) whose byte is (non-zero when want_set, else zero); width if none.
// Skips eight bytes at a time over the long zero stretches of a sparse mask.
int Scan(const std::uint8_t* row, int x, int width, bool want_set) {
  if (want_set) {
    for (; x + 8 <= width; x += 8) {
      std::uint64_t word;
      std::memcpy(&word, row + x, 8);
      if (word != 0) break;
    }
    while (x < width && row[x] == 0) ++x;
  } else {
    for (; x + 8 <= width; x += 8) {
      std::uint64_t word;
      std::memcpy(&word, row + x, 8);
      // All eight bytes non-zero?  (classic "has zero byte" test)
      if (((word - 0x0101010101010101ull) & ~word & 0x8080808080808080ull) != 0) break;
    }
    while (x < width && row[x] != 0) ++x;
  }
  return x;
}

}  // namespace

int ComponentLabeller::Root(int run) {
  int root = run;
  while (runs_[root].link != root) root = runs_[root].link;
  while (runs_[run].link != root) {  // path compression
    const int next = runs_[run].link;
    runs_[run].link = root;
    run = next;
  }
  return root;
}

const std::vector<Component>& ComponentLabeller::Label(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8U);
  runs_.clear();
  int previous_first = 0, previous_end = 0;  // runs of the row above
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    const int first = static_cast<int>(runs_.size());
    int above = previous_first;
    for (int x = Scan(row, 0, mask.cols, true); x < mask.cols; x = Scan(row, x, mask.cols, true)) {
      const int end = Scan(row, x, mask.cols, false);
      const int index = static_cast<int>(runs_.size());
      runs_.push_back({y, x, end, index});
      // 8-connectivity: a run above touches [x, end) when it overlaps [x - 1, end + 1).
      while (above < previous_end && runs_[above].end < x) ++above;
      for (int k = above; k < previous_end && runs_[k].begin <= end; ++k) {
        const int a = Root(k), b = Root(index);
        if (a != b) runs_[std::max(a, b)].link = std::min(a, b);  // the older run stays root
      }
      x = end;
    }
    previous_first = first;
    previous_end = static_cast<int>(runs_.size());
  }

  components_.clear();
  sums_.clear();
  component_of_root_.assign(runs_.size(), -1);
  for (int r = 0; r < static_cast<int>(runs_.size()); ++r) {
    Run& run = runs_[r];
    const int root = Root(r);
    int& id = component_of_root_[root];
    if (id < 0) {
      id = static_cast<int>(components_.size());
      components_.push_back({cv::Rect(run.begin, run.y, 0, 0), Eigen::Vector2d::Zero(), 0});
      sums_.push_back(Eigen::Vector2d::Zero());
    }
    Component& c = components_[id];
    const int length = run.end - run.begin;
    c.area += length;
    sums_[id] += Eigen::Vector2d(0.5 * (run.begin + run.end - 1) * length, double(run.y) * length);
    const int left = std::min(c.box.x, run.begin), right = std::max(c.box.x + c.box.width, run.end);
    const int bottom = std::max(c.box.y + c.box.height, run.y + 1);
    c.box = cv::Rect(left, c.box.y, right - left, bottom - c.box.y);
    run.link = root;  // resolved below, after every root has its id
  }
  for (Run& run : runs_) run.link = component_of_root_[run.link];
  for (size_t i = 0; i < components_.size(); ++i) components_[i].centroid = sums_[i] / components_[i].area;
  return components_;
}

void ComponentLabeller::Erase(int index, cv::Mat& mask) const {
  for (const Run& run : runs_)
    if (run.link == index) std::memset(mask.ptr<std::uint8_t>(run.y) + run.begin, 0, run.end - run.begin);
}

}  // namespace hdtrack::seg
