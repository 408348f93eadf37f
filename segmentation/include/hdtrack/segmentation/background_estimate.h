#pragma once
// A clean background estimated from the video itself (`--background auto`), for clips with
// no empty stretch.
//
// Design:
//  1. Sample at most `max_samples` frames spread evenly over the clip (or a frame range), in
//     one streamed pass: the frame count from the container sets the stride, and when it is
//     missing or wrong the sample set is halved (every other sample dropped, stride doubled)
//     whenever it fills, so it stays spread over the clip. Memory: the samples at full size
//     (capped by `max_sample_bytes`) plus a copy downscaled to `mask_width` for the mask step.
//  2. First estimate: the per-pixel, per-channel median of all samples (right wherever a pixel
//     is covered in less than half of them).
//  3. Mask what moved: in each downscaled sample, pixels whose largest channel difference from
//     the estimate exceeds `moved_threshold`, opened (drops noise specks) and dilated (covers
//     the blob's soft edges and the shadow's penumbra).
//  4. Re-estimate: the median over the samples where the pixel was not masked (a pixel with
//     fewer than `min_clean_samples` clean samples keeps the first estimate); repeat 3-4
//     `iterations` times.
//  5. Trust: the share of samples in which each pixel still differs from the final estimate
//     (its coverage). Where something covers a pixel in a third or more of the samples
//     (`untrusted_coverage`), the estimate rests on few frames, and when it covered the pixel
//     in most of them, the median shows it instead of the scene (a person standing still).
//     Those pixels, when they add up to `untrusted_min_area` of the frame, make the estimate
//     untrusted, with their box. What stood at one place in more than two thirds of the
//     samples is indistinguishable from a fixture of the scene and is not detected.
#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace hdtrack::seg {

struct BackgroundEstimateOptions {
  int max_samples = 60;
  std::size_t max_sample_bytes = std::size_t{192} << 20;  // full-size samples held at once
  long first_frame = 0;   // frames sampled: first_frame..last_frame (inclusive)
  long last_frame = -1;   // -1: to the end of the video
  int mask_width = 320;   // the mask step works on samples downscaled to this width (never up)
  double moved_threshold = 12;   // grey levels, largest channel difference (downscaled)
  double dilate_fraction = 0.012;  // dilation radius, share of the downscaled diagonal
  int iterations = 2;
  int min_clean_samples = 3;
  double untrusted_coverage = 1.0 / 3.0;
  double untrusted_min_area = 0.001;  // share of the frame
};

struct BackgroundEstimate {
  cv::Mat image;      // CV_8UC3, the estimated empty scene
  cv::Mat coverage;   // CV_32F at the mask size: share of samples differing from `image`
  std::vector<long> sample_frames;  // indices of the frames sampled
  long frames_read = 0;
  double mask_scale = 1;            // mask size / image size
  // Pixels (of the full image) with coverage >= untrusted_coverage, and their bounding box.
  long untrusted_pixels = 0;
  double untrusted_fraction = 0;
  cv::Rect untrusted_box;
  long unresolved_pixels = 0;       // fewer than min_clean_samples clean samples
  double mean_coverage = 0;
  bool trusted = true;

  // One line for the user: what was sampled and, when untrusted, where and what to do.
  std::string Summary() const;
};

// Estimates the background of a video file (streamed once). Throws hdtrack::Error naming the
// file when it cannot be read, the range is empty, or fewer than 3 frames could be sampled.
BackgroundEstimate EstimateBackground(const std::string& video_path, const BackgroundEstimateOptions& options = {});

// The same from frames already in memory (BGR CV_8UC3, all one size; at least 3).
BackgroundEstimate EstimateBackground(const std::vector<cv::Mat>& frames, const BackgroundEstimateOptions& options = {});

// Writes the image (any format OpenCV writes) and beside it `<stem>.json`: the samples, the
// coverage figures, the untrusted box and whether the estimate is trusted.
void SaveBackgroundEstimate(const BackgroundEstimate& estimate, const std::string& image_path);

}  // namespace hdtrack::seg
