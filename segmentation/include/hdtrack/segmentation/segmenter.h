#pragma once
// The per-frame segmentation the tracker and `hdtrack segment` use: Horprasert
// classification, cleanup and the person blob, with buffers reused from frame to frame.
//
//   auto segmenter = seg::MakeSegmenter(seg::BackgroundSource::LeadingFrames(30), "walk.mp4");
//   hdtrack::VideoReader video("walk.mp4");
//   for (cv::Mat frame; video.Read(frame);) {
//     const seg::SegmentResult& r = segmenter.Segment(frame);   // valid until the next call
//     if (r.person) { auto cue = seg::EstimateOrigin(*r.person, camera, 1750); ... }
//   }
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hdtrack/segmentation/background_estimate.h"
#include "hdtrack/segmentation/background_model.h"
#include "hdtrack/segmentation/blob.h"

namespace hdtrack::seg {

struct SegmenterOptions {
  ModelOptions model;
  CleanupOptions cleanup;
  BlobOptions blob;
  bool classes = false;       // fill SegmentResult::classes
  bool parallel = false;      // classify over OpenCV's thread pool
  double update_rate = 0;     // > 0: slow update of background pixels' mean per frame
  // A model from one background image has no measured spread: take the video's noise from
  // the first frame (EstimateNoiseSigma) when it exceeds ModelOptions::image_noise_sigma.
  bool estimate_image_noise = true;
  // Recalibrate the model on the first frame (BackgroundModel::Recalibrate).
  bool recalibrate = true;
  // Global lighting: the frame's gain against the background, the median over a sparse grid
  // (every gain_grid-th pixel each way) of frame / background brightness (channel sums;
  // robust to a person covering less than half the frame). When it departs from 1 by more
  // than gain_tolerance, the frame is divided by it before classification, so a lighting
  // step, a slow drift or the camera's exposure does not turn the scene into foreground.
  // Nothing is learnt into the model: a person standing still stays foreground. 0: off.
  double gain_tolerance = 0.03;
  int gain_grid = 8;
};

struct SegmentResult {
  cv::Mat foreground;             // CV_8U 0/255, cleaned (shadow and highlight are background)
  cv::Mat raw_foreground;         // CV_8U 0/255, straight from the classifier
  // CV_8U 0/255: the pixels of `foreground` whose class is uncertain (PixelClass::Uncertain),
  // which the tracker weighs as neither foreground nor background.
  cv::Mat uncertain;
  cv::Mat classes;                // CV_8U PixelClass codes (empty unless options.classes)
  std::optional<Blob> person;     // empty: no person in this frame
  double foreground_fraction = 0; // share of the frame's pixels in `foreground`
  double gain = 1;                // the frame's measured global gain (SegmenterOptions::gain_tolerance)
  bool gain_compensated = false;  // the frame was divided by it
};

class Segmenter {
 public:
  Segmenter(BackgroundModel model, SegmenterOptions options = {});
  // Marks a model trained from a single image: the first frame may refine its noise.
  Segmenter(BackgroundModel model, cv::Mat background_image, SegmenterOptions options);

  // frame_bgr: CV_8UC3 of the model's size. The result's images are reused by the next call
  // (clone them to keep).
  const SegmentResult& Segment(const cv::Mat& frame_bgr);
  void Reset() { finder_.Reset(); }  // forget the previous frame's blob

  const BackgroundModel& Model() const { return model_; }
  const SegmenterOptions& Options() const { return options_; }

 private:
  void RefineImageNoise(const cv::Mat& frame_bgr);
  void CalibrateOnFirstFrame(const cv::Mat& frame_bgr);
  double MeasureGain(const cv::Mat& frame_bgr);

  BackgroundModel model_;
  SegmenterOptions options_;
  cv::Mat background_image_;  // non-empty until the first frame when the model came from one image
  bool first_frame_ = true;
  BlobFinder finder_;
  SegmentResult result_;
  std::vector<float> gain_samples_;  // reused by MeasureGain
  cv::Mat compensated_;
  cv::Mat raw_uncertain_;
};

// Where the background comes from (`--background image|video|auto` or `--bg-frames N|A:B`).
struct BackgroundSource {
  enum class Kind { Image, Video, LeadingFrames, FrameRange, Estimate };
  Kind kind = Kind::LeadingFrames;
  std::string path;      // Image / Video
  int frames = 30;       // LeadingFrames: N; Video: at most this many (0 = all)
  long first = 0, last = -1;  // FrameRange: frames first..last of the input, inclusive (-1: to the end)
  BackgroundEstimateOptions estimate;  // Estimate: sampling and masking settings

  static BackgroundSource Image(std::string path) { return Make(Kind::Image, std::move(path), 0); }
  static BackgroundSource Video(std::string path, int max_frames = 0) {
    return Make(Kind::Video, std::move(path), max_frames);
  }
  static BackgroundSource LeadingFrames(int n) { return Make(Kind::LeadingFrames, "", n); }
  static BackgroundSource FrameRange(long first, long last) {
    BackgroundSource s = Make(Kind::FrameRange, "", 0);
    s.first = first;
    s.last = last;
    return s;
  }
  // A background estimated from the input video itself (EstimateBackground).
  static BackgroundSource Estimated(BackgroundEstimateOptions options = {}) {
    BackgroundSource s = Make(Kind::Estimate, "", 0);
    s.estimate = options;
    return s;
  }
  // From a `--background` path: an image when OpenCV has an image reader for it, else a video.
  static BackgroundSource FromPath(const std::string& path);
  // From a `--bg-frames` value: "N" (the first N frames) or "A:B" / "A:" (frames A to B inclusive / to the end).
  static BackgroundSource FromFrameSpec(const std::string& spec);
  std::string Describe(const std::string& video_path) const;

 private:
  static BackgroundSource Make(Kind kind, std::string path, int frames) {
    BackgroundSource s;
    s.kind = kind;
    s.path = std::move(path);
    s.frames = frames;
    return s;
  }
};

// Trains the model for `video_path` (whose first frames LeadingFrames uses); errors name the
// file and frame, and a size different from the video's. `image`, when given, receives the
// background image for Kind::Image and Kind::Estimate (empty otherwise); `estimate`, when given,
// the estimate's record for Kind::Estimate (which also logs a warning when it is not trusted).
BackgroundModel TrainFromSource(const BackgroundSource& source, const std::string& video_path,
                                const ModelOptions& options = {}, cv::Mat* image = nullptr,
                                BackgroundEstimate* estimate = nullptr);

// TrainFromSource wrapped in a Segmenter.
Segmenter MakeSegmenter(const BackgroundSource& source, const std::string& video_path,
                        const SegmenterOptions& options = {}, BackgroundEstimate* estimate = nullptr);

}  // namespace hdtrack::seg
