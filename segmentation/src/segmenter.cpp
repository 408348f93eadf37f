#include "hdtrack/segmentation/segmenter.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/io/video.h"

namespace hdtrack::seg {
namespace fs = std::filesystem;

Segmenter::Segmenter(BackgroundModel model, SegmenterOptions options)
    : model_(std::move(model)), options_(std::move(options)), finder_(options_.cleanup, options_.blob) {}

Segmenter::Segmenter(BackgroundModel model, cv::Mat background_image, SegmenterOptions options)
    : Segmenter(std::move(model), std::move(options)) {
  if (options_.estimate_image_noise) background_image_ = std::move(background_image);
}

void Segmenter::RefineImageNoise(const cv::Mat& frame_bgr) {
  const cv::Vec3d measured = EstimateNoiseSigma(background_image_, frame_bgr);
  cv::Vec3d sigma;
  bool larger = false;
  for (int c = 0; c < 3; ++c) {
    sigma[c] = std::max(measured[c], options_.model.image_noise_sigma);
    larger |= measured[c] > options_.model.image_noise_sigma;
  }
  LogVerbose("segmentation: noise about the background image in the first frame (B, G, R): " +
             std::to_string(measured[0]) + ", " + std::to_string(measured[1]) + ", " + std::to_string(measured[2]) +
             " grey levels");
  if (larger) model_ = BackgroundFromImage(background_image_, sigma, options_.model);
  background_image_.release();
}

void Segmenter::CalibrateOnFirstFrame(const cv::Mat& frame_bgr) {
  first_frame_ = false;
  if (!background_image_.empty()) RefineImageNoise(frame_bgr);
  if (!options_.recalibrate) return;
  const Recalibration r = model_.Recalibrate(frame_bgr);
  if (r.brightness_scale > 1 || r.chromaticity_scale > 1)
    LogVerbose("segmentation: the first frame varies more than the background did; brightness and "
               "chromaticity normalisers widened x" + std::to_string(r.brightness_scale) + ", x" +
               std::to_string(r.chromaticity_scale));
}

double Segmenter::MeasureGain(const cv::Mat& frame_bgr) {
  const cv::Mat& mean = model_.Mean();
  if (frame_bgr.size() != mean.size() || frame_bgr.type() != CV_8UC3) return 1;  // Classify says what is wrong
  const int step = std::max(1, options_.gain_grid);
  gain_samples_.clear();
  for (int r = step / 2; r < frame_bgr.rows; r += step) {
    const auto* f = frame_bgr.ptr<cv::Vec3b>(r);
    const auto* e = mean.ptr<cv::Vec3f>(r);
    for (int c = step / 2; c < frame_bgr.cols; c += step) {
      const float background = e[c][0] + e[c][1] + e[c][2];
      if (background < 30) continue;  // too dark to measure a ratio
      gain_samples_.push_back(static_cast<float>(f[c][0] + f[c][1] + f[c][2]) / background);
    }
  }
  if (gain_samples_.size() < 16) return 1;
  const auto middle = gain_samples_.begin() + static_cast<std::ptrdiff_t>(gain_samples_.size() / 2);
  std::nth_element(gain_samples_.begin(), middle, gain_samples_.end());
  return *middle > 0.05f ? *middle : 1.0;
}

const SegmentResult& Segmenter::Segment(const cv::Mat& input_bgr) {
  if (first_frame_) CalibrateOnFirstFrame(input_bgr);
  result_.gain = options_.gain_tolerance > 0 ? MeasureGain(input_bgr) : 1.0;
  result_.gain_compensated = std::abs(result_.gain - 1) > options_.gain_tolerance && options_.gain_tolerance > 0;
  if (result_.gain_compensated) input_bgr.convertTo(compensated_, CV_8UC3, 1 / result_.gain);
  const cv::Mat& frame_bgr = result_.gain_compensated ? compensated_ : input_bgr;
  if (options_.classes || options_.update_rate > 0) {
    model_.Classify(frame_bgr, result_.raw_foreground, &result_.classes, options_.parallel, &raw_uncertain_);
    if (options_.update_rate > 0) model_.Update(frame_bgr, result_.classes, options_.update_rate);
  } else {
    model_.Classify(frame_bgr, result_.raw_foreground, nullptr, options_.parallel, &raw_uncertain_);
    result_.classes.release();
  }
  result_.person = finder_.Find(result_.raw_foreground, result_.foreground);
  cv::bitwise_and(raw_uncertain_, result_.foreground, result_.uncertain);
  result_.foreground_fraction =
      static_cast<double>(cv::countNonZero(result_.foreground)) / static_cast<double>(result_.foreground.total());
  return result_;
}

// ---- background sources ----

BackgroundSource BackgroundSource::FromPath(const std::string& path) {
  if (!fs::exists(path)) throw Error(path + ": background file not found (expected an image or a video)");
  return cv::haveImageReader(path) ? Image(path) : Video(path);
}

namespace {

// A whole non-negative number, the whole text; -1 when it is not one.
long ParseFrameNumber(const std::string& text) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(text);
}

}  // namespace

BackgroundSource BackgroundSource::FromFrameSpec(const std::string& spec) {
  const auto bad = [&spec](const std::string& why) {
    return Error("BackgroundSource::FromFrameSpec(spec) '" + spec + "': " + why);
  };
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos) {
    const long n = ParseFrameNumber(spec);
    if (n < 0) throw bad("expected N (the first N frames) or A:B (frames A to B, inclusive)");
    if (n < 2) throw bad("expected at least 2 background frames");
    return LeadingFrames(static_cast<int>(n));
  }
  const long first = ParseFrameNumber(spec.substr(0, colon));
  const std::string last_text = spec.substr(colon + 1);
  const long last = last_text.empty() ? -1 : ParseFrameNumber(last_text);
  if (first < 0 || (!last_text.empty() && last < 0))
    throw bad("expected A:B with frame numbers A <= B (from 0, B included), or A: for A to the end");
  if (last >= 0 && last < first + 1) throw bad("expected at least 2 background frames (A < B)");
  return FrameRange(first, last);
}

std::string BackgroundSource::Describe(const std::string& video_path) const {
  switch (kind) {
    case Kind::Image:
      return "background image " + path;
    case Kind::Video:
      return "background video " + path + (frames > 0 ? " (at most " + std::to_string(frames) + " frames)" : "");
    case Kind::FrameRange:
      return "frames " + std::to_string(first) + " to " + (last >= 0 ? std::to_string(last) : "the end") + " of " +
             video_path;
    case Kind::Estimate:
      return "estimated from " + video_path + " (at most " + std::to_string(estimate.max_samples) +
             " frames sampled over the clip)";
    case Kind::LeadingFrames:
      break;
  }
  return "the first " + std::to_string(frames) + " frames of " + video_path;
}

namespace {

cv::Size VideoSize(const std::string& video_path) {
  VideoReader reader(video_path);
  return {reader.Width(), reader.Height()};
}

void CheckSize(cv::Size got, cv::Size want, const std::string& path, const std::string& video_path) {
  if (got != want)
    throw Error(path + ": size " + std::to_string(got.width) + "x" + std::to_string(got.height) +
                " differs from the video " + video_path + " (" + std::to_string(want.width) + "x" +
                std::to_string(want.height) + ")");
}

// Replays frames first..first + limit - 1 (limit 0: to the end) of a video, re-opening it on
// each replay.
FrameReplay VideoReplay(const std::string& path, long first, long limit, bool require_limit) {
  return [path, first, limit, require_limit](const FrameVisitor& visit) {
    VideoReader reader(path);
    cv::Mat frame;
    const long end = limit == 0 ? -1 : first + limit;
    while ((end < 0 || reader.FramesRead() < end) && reader.Read(frame)) {
      if (reader.FramesRead() <= first) continue;
      try {
        visit(frame);
      } catch (const Error& e) {
        throw Error(path + ": " + e.what());
      }
    }
    if (reader.EndedEarly()) LogWarning(path + ": video ends after " + std::to_string(reader.FramesRead()) +
                                        " frames of " + std::to_string(reader.FrameCountHint()) + " (truncated?)");
    if (require_limit && reader.FramesRead() < end)
      throw Error(path + ": has only " + std::to_string(reader.FramesRead()) + " frames, background frames " +
                  std::to_string(first) + " to " + std::to_string(end - 1) + " were asked for");
    if (first > 0 && reader.FramesRead() < first + 2)
      throw Error(path + ": has only " + std::to_string(reader.FramesRead()) +
                  " frames, background frames from frame " + std::to_string(first) + " were asked for");
  };
}

}  // namespace

BackgroundModel TrainFromSource(const BackgroundSource& source, const std::string& video_path,
                                const ModelOptions& options, cv::Mat* image, BackgroundEstimate* estimate) {
  if (image) image->release();
  const cv::Size size = VideoSize(video_path);
  switch (source.kind) {
    case BackgroundSource::Kind::Image: {
      if (!fs::exists(source.path)) throw Error(source.path + ": background image not found");
      cv::Mat background = cv::imread(source.path, cv::IMREAD_COLOR);
      if (background.empty()) throw Error(source.path + ": cannot read the background image (expected PNG, JPEG, ...)");
      CheckSize(background.size(), size, source.path, video_path);
      if (image) *image = background;
      return BackgroundFromImage(background, options);
    }
    case BackgroundSource::Kind::Video: {
      const cv::Size background_size = VideoSize(source.path);
      CheckSize(background_size, size, source.path, video_path);
      try {
        return TrainBackground(VideoReplay(source.path, 0, source.frames, false), options);
      } catch (const Error& e) {
        const std::string what = e.what();
        if (what.rfind(source.path, 0) == 0) throw;
        throw Error(source.path + ": " + what);
      }
    }
    case BackgroundSource::Kind::LeadingFrames:
      if (source.frames < 2)
        throw Error("BackgroundSource::frames " + std::to_string(source.frames) + ": expected at least 2 background frames");
      return TrainBackground(VideoReplay(video_path, 0, source.frames, true), options);
    case BackgroundSource::Kind::FrameRange:
      return TrainBackground(
          VideoReplay(video_path, source.first, source.last >= 0 ? source.last - source.first + 1 : 0, true), options);
    case BackgroundSource::Kind::Estimate: {
      BackgroundEstimate result = EstimateBackground(video_path, source.estimate);
      if (result.trusted) LogInfo(result.Summary());
      else LogWarning(video_path + ": " + result.Summary());
      if (image) *image = result.image;
      BackgroundModel model = BackgroundFromImage(result.image, options);
      if (estimate) *estimate = std::move(result);
      return model;
    }
  }
  throw Error("unknown background source");
}

Segmenter MakeSegmenter(const BackgroundSource& source, const std::string& video_path,
                        const SegmenterOptions& options, BackgroundEstimate* estimate) {
  cv::Mat image;
  BackgroundModel model = TrainFromSource(source, video_path, options.model, &image, estimate);
  if (!image.empty()) return Segmenter(std::move(model), std::move(image), options);
  return Segmenter(std::move(model), options);
}

}  // namespace hdtrack::seg
