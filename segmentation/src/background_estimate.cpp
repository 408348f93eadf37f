#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/segmentation/background_estimate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/video.h"

namespace hdtrack::seg {
namespace {

// Frames kept evenly spread over a stream of unknown length: every `stride`-th frame, and when
// the set is full, every other sample is dropped and the stride doubled.
class SpreadSampler {
 public:
  SpreadSampler(int capacity, long stride) : capacity_(std::max(capacity, 2)), stride_(std::max(stride, 1L)) {}

  void Offer(long index, const cv::Mat& frame) {
    if (index % stride_ != 0) return;
    if (static_cast<int>(frames_.size()) == capacity_) Thin();
    if (index % stride_ != 0) return;
    frames_.push_back(frame.clone());
    indices_.push_back(index);
  }
  std::vector<cv::Mat>& Frames() { return frames_; }
  const std::vector<long>& Indices() const { return indices_; }

 private:
  void Thin() {
    stride_ *= 2;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < frames_.size(); ++i)
      if (indices_[i] % stride_ == 0) {
        frames_[kept] = frames_[i];
        indices_[kept++] = indices_[i];
      }
    frames_.resize(kept);
    indices_.resize(kept);
  }

  int capacity_;
  long stride_;
  std::vector<cv::Mat> frames_;
  std::vector<long> indices_;
};

// Per-pixel, per-channel median of the samples not masked at that pixel (masks at the
// downscaled size, 255 = moved; none given: every sample). Pixels with fewer than
// `min_clean` clean samples take `fallback` and are counted in `unresolved`.
void MaskedMedian(const std::vector<cv::Mat>& samples, const std::vector<cv::Mat>& masks, const cv::Mat& fallback,
                  int min_clean, cv::Mat& out, long& unresolved) {
  const cv::Size size = samples.front().size();
  out.create(size, CV_8UC3);
  const cv::Size mask_size = masks.empty() ? size : masks.front().size();
  std::vector<int> mask_x(size.width);
  for (int x = 0; x < size.width; ++x) mask_x[x] = std::min(mask_size.width - 1, x * mask_size.width / size.width);
  std::vector<long> unresolved_rows(size.height, 0);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    std::array<std::vector<std::uint8_t>, 3> values;
    for (auto& v : values) v.reserve(samples.size());
    std::vector<const std::uint8_t*> mask_rows(masks.size());
    for (int y = rows.start; y < rows.end; ++y) {
      const int my = std::min(mask_size.height - 1, y * mask_size.height / size.height);
      for (std::size_t k = 0; k < masks.size(); ++k) mask_rows[k] = masks[k].ptr<std::uint8_t>(my);
      auto* dst = out.ptr<cv::Vec3b>(y);
      for (int x = 0; x < size.width; ++x) {
        for (auto& v : values) v.clear();
        for (std::size_t k = 0; k < samples.size(); ++k) {
          if (!masks.empty() && mask_rows[k][mask_x[x]]) continue;
          const cv::Vec3b& p = samples[k].ptr<cv::Vec3b>(y)[x];
          for (int c = 0; c < 3; ++c) values[c].push_back(p[c]);
        }
        const int n = static_cast<int>(values[0].size());
        if (n < min_clean) {
          dst[x] = fallback.ptr<cv::Vec3b>(y)[x];
          ++unresolved_rows[y];
          continue;
        }
        for (int c = 0; c < 3; ++c) {
          auto& v = values[c];
          std::nth_element(v.begin(), v.begin() + n / 2, v.end());
          int median = v[n / 2];
          if (n % 2 == 0) median = (median + *std::max_element(v.begin(), v.begin() + n / 2) + 1) / 2;
          dst[x][c] = static_cast<std::uint8_t>(median);
        }
      }
    }
  });
  unresolved = 0;
  for (long r : unresolved_rows) unresolved += r;
}

// What moved in each downscaled sample against the downscaled estimate (255 = moved).
void MovedMasks(const std::vector<cv::Mat>& small_samples, const cv::Mat& estimate,
                const BackgroundEstimateOptions& options, std::vector<cv::Mat>& masks) {
  cv::Mat small_estimate;
  cv::resize(estimate, small_estimate, small_samples.front().size(), 0, 0, cv::INTER_AREA);
  const cv::Size size = small_estimate.size();
  const int radius = std::max(1, static_cast<int>(std::lround(options.dilate_fraction * std::hypot(size.width, size.height))));
  const cv::Mat open_kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  const cv::Mat dilate_kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1});
  masks.resize(small_samples.size());
  cv::Mat difference, channels[3], largest;
  for (std::size_t k = 0; k < small_samples.size(); ++k) {
    cv::absdiff(small_samples[k], small_estimate, difference);
    cv::split(difference, channels);
    cv::max(channels[0], channels[1], largest);
    cv::max(largest, channels[2], largest);
    cv::threshold(largest, masks[k], options.moved_threshold, 255, cv::THRESH_BINARY);
    cv::morphologyEx(masks[k], masks[k], cv::MORPH_OPEN, open_kernel);
    cv::dilate(masks[k], masks[k], dilate_kernel);
  }
}

// Coverage and trust of the final estimate (masks against it, undilated: what differs).
void AssessTrust(const std::vector<cv::Mat>& small_samples, const BackgroundEstimateOptions& options,
                 BackgroundEstimate& e) {
  BackgroundEstimateOptions undilated = options;
  undilated.dilate_fraction = 0;
  std::vector<cv::Mat> masks;
  MovedMasks(small_samples, e.image, undilated, masks);
  cv::Mat count = cv::Mat::zeros(masks.front().size(), CV_32F);
  for (const cv::Mat& m : masks) cv::add(count, 1.0f, count, m);
  e.coverage = count / static_cast<double>(masks.size());
  e.mean_coverage = cv::mean(e.coverage)[0];
  cv::Mat untrusted = e.coverage >= options.untrusted_coverage;
  // Single pixels on the figure's outline flicker at the threshold; a real region survives an opening.
  cv::morphologyEx(untrusted, untrusted, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  const double area_scale = 1.0 / (e.mask_scale * e.mask_scale);
  e.untrusted_pixels = std::lround(cv::countNonZero(untrusted) * area_scale);
  e.untrusted_fraction = static_cast<double>(cv::countNonZero(untrusted)) / static_cast<double>(untrusted.total());
  if (e.untrusted_pixels > 0) {
    const cv::Rect box = cv::boundingRect(untrusted);
    e.untrusted_box = cv::Rect(static_cast<int>(box.x / e.mask_scale), static_cast<int>(box.y / e.mask_scale),
                               static_cast<int>(std::ceil(box.width / e.mask_scale)),
                               static_cast<int>(std::ceil(box.height / e.mask_scale))) &
                      cv::Rect(0, 0, e.image.cols, e.image.rows);
  }
  e.trusted = e.untrusted_fraction < options.untrusted_min_area;
}

std::string Percent(double share) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100 * share);
  return b;
}

}  // namespace

std::string BackgroundEstimate::Summary() const {
  std::string s = "background estimated from " + std::to_string(sample_frames.size()) + " frames sampled";
  if (!sample_frames.empty())
    s += " from " + std::to_string(sample_frames.front()) + " to " + std::to_string(sample_frames.back());
  s += " (mean coverage " + Percent(mean_coverage) + ")";
  if (trusted) return s;
  const cv::Rect& b = untrusted_box;
  return s + "; NOT TRUSTED: " + std::to_string(untrusted_pixels) + " pixels (" + Percent(untrusted_fraction) +
         " of the frame, within x " + std::to_string(b.x) + ".." + std::to_string(b.x + b.width - 1) + ", y " +
         std::to_string(b.y) + ".." + std::to_string(b.y + b.height - 1) +
         ") were covered in a third or more of the sampled frames (something standing still there?); the "
         "estimate may show it: give --background or --bg-frames A:B of an empty stretch";
}

BackgroundEstimate EstimateBackground(const std::vector<cv::Mat>& frames, const BackgroundEstimateOptions& options) {
  if (frames.size() < 3) throw Error("background estimate: needs at least 3 frames, got " + std::to_string(frames.size()));
  BackgroundEstimate e;
  const cv::Size size = frames.front().size();
  for (const cv::Mat& f : frames)
    if (f.size() != size || f.type() != CV_8UC3) throw Error("background estimate: frames differ in size or type");
  e.mask_scale = std::min(1.0, static_cast<double>(options.mask_width) / size.width);
  const cv::Size mask_size(std::max(1, static_cast<int>(std::lround(size.width * e.mask_scale))),
                           std::max(1, static_cast<int>(std::lround(size.height * e.mask_scale))));
  e.mask_scale = static_cast<double>(mask_size.width) / size.width;
  std::vector<cv::Mat> small(frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) cv::resize(frames[k], small[k], mask_size, 0, 0, cv::INTER_AREA);

  cv::Mat first;
  long unresolved = 0;
  MaskedMedian(frames, {}, frames.front(), 1, first, unresolved);
  e.image = first.clone();
  std::vector<cv::Mat> masks;
  for (int it = 0; it < options.iterations; ++it) {
    MovedMasks(small, e.image, options, masks);
    MaskedMedian(frames, masks, first, std::max(1, options.min_clean_samples), e.image, unresolved);
  }
  e.unresolved_pixels = unresolved;
  e.frames_read = static_cast<long>(frames.size());
  if (e.sample_frames.empty())
    for (std::size_t k = 0; k < frames.size(); ++k) e.sample_frames.push_back(static_cast<long>(k));
  AssessTrust(small, options, e);
  return e;
}

BackgroundEstimate EstimateBackground(const std::string& video_path, const BackgroundEstimateOptions& options) {
  VideoReader reader(video_path);
  const long first = std::max(0L, options.first_frame);
  if (options.last_frame >= 0 && options.last_frame < first)
    throw Error(video_path + ": background frame range " + std::to_string(first) + ":" +
                std::to_string(options.last_frame) + " is empty");
  const std::size_t frame_bytes = static_cast<std::size_t>(reader.Width()) * reader.Height() * 3;
  const int capacity = static_cast<int>(std::clamp<std::size_t>(options.max_sample_bytes / std::max<std::size_t>(frame_bytes, 1),
                                                                3, static_cast<std::size_t>(std::max(options.max_samples, 3))));
  long end = options.last_frame >= 0 ? options.last_frame + 1 : reader.FrameCountHint();
  if (reader.FrameCountHint() > 0) end = std::min(end < 0 ? reader.FrameCountHint() : end, reader.FrameCountHint());
  const long span = end > first ? end - first : 0;
  SpreadSampler sampler(capacity, span > 0 ? (span + capacity - 1) / capacity : 1);
  cv::Mat frame;
  while ((options.last_frame < 0 || reader.FramesRead() <= options.last_frame) && reader.Read(frame)) {
    const long index = reader.FramesRead() - 1;
    if (index >= first) sampler.Offer(index - first, frame);
  }
  if (sampler.Frames().size() < 3)
    throw Error(video_path + ": only " + std::to_string(sampler.Frames().size()) + " frames from frame " +
                std::to_string(first) + " to estimate the background from (at least 3 needed; the video has " +
                std::to_string(reader.FramesRead()) + ")");
  BackgroundEstimate e = EstimateBackground(sampler.Frames(), options);
  e.sample_frames.clear();
  for (long i : sampler.Indices()) e.sample_frames.push_back(i + first);
  e.frames_read = reader.FramesRead();
  return e;
}

void SaveBackgroundEstimate(const BackgroundEstimate& e, const std::string& image_path) {
  namespace fs = std::filesystem;
  WriteImageAtomically(image_path, e.image);
  nlohmann::json j;
  j["image"] = fs::path(image_path).filename().string();
  j["width"] = e.image.cols;
  j["height"] = e.image.rows;
  j["sample_frames"] = e.sample_frames;
  j["frames_read"] = e.frames_read;
  j["mean_coverage"] = e.mean_coverage;
  j["untrusted_pixels"] = e.untrusted_pixels;
  j["untrusted_fraction"] = e.untrusted_fraction;
  j["untrusted_box"] = {e.untrusted_box.x, e.untrusted_box.y, e.untrusted_box.width, e.untrusted_box.height};
  j["unresolved_pixels"] = e.unresolved_pixels;
  j["trusted"] = e.trusted;
  j["summary"] = e.Summary();
  const fs::path json_path = fs::path(image_path).replace_extension(".json");
  WriteFileAtomically(json_path.string(), j.dump(2) + "\n");
}

}  // namespace hdtrack::seg
