#include "hdtrack/segmentation/segmenter.h"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/error.h"
#include "hdtrack/core/log.h"
#include "hdtrack/core/video.h"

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

const SegmentResult& Segmenter::Segment(const cv::Mat& frame_bgr) {
  if (first_frame_) CalibrateOnFirstFrame(frame_bgr);
  if (options_.classes || options_.update_rate > 0) {
    model_.Classify(frame_bgr, result_.raw_foreground, &result_.classes, options_.parallel);
    if (options_.update_rate > 0) model_.Update(frame_bgr, result_.classes, options_.update_rate);
  } else {
    model_.Classify(frame_bgr, result_.raw_foreground, nullptr, options_.parallel);
    result_.classes.release();
  }
  result_.person = finder_.Find(result_.raw_foreground, result_.foreground);
  result_.foreground_fraction =
      static_cast<double>(cv::countNonZero(result_.foreground)) / static_cast<double>(result_.foreground.total());
  return result_;
}

// ---- background sources ----

BackgroundSource BackgroundSource::FromPath(const std::string& path) {
  if (!fs::exists(path)) throw Error(path + ": background file not found (expected an image or a video)");
  return cv::haveImageReader(path) ? Image(path) : Video(path);
}

std::string BackgroundSource::Describe(const std::string& video_path) const {
  switch (kind) {
    case Kind::Image:
      return "background image " + path;
    case Kind::Video:
      return "background video " + path + (frames > 0 ? " (at most " + std::to_string(frames) + " frames)" : "");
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

// Replays the first `limit` frames (0 = all) of a video, re-opening it on each replay.
FrameReplay VideoReplay(const std::string& path, int limit, bool require_limit) {
  return [path, limit, require_limit](const FrameVisitor& visit) {
    VideoReader reader(path);
    cv::Mat frame;
    while ((limit == 0 || reader.FramesRead() < limit) && reader.Read(frame)) {
      try {
        visit(frame);
      } catch (const Error& e) {
        throw Error(path + ": " + e.what());
      }
    }
    if (reader.EndedEarly()) LogWarning(path + ": video ends after " + std::to_string(reader.FramesRead()) +
                                        " frames of " + std::to_string(reader.FrameCountHint()) + " (truncated?)");
    if (require_limit && reader.FramesRead() < limit)
      throw Error(path + ": has only " + std::to_string(reader.FramesRead()) + " frames, " + std::to_string(limit) +
                  " background frames were asked for");
  };
}

}  // namespace

BackgroundModel TrainFromSource(const BackgroundSource& source, const std::string& video_path,
                                const ModelOptions& options, cv::Mat* image) {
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
        return TrainBackground(VideoReplay(source.path, source.frames, false), options);
      } catch (const Error& e) {
        const std::string what = e.what();
        if (what.rfind(source.path, 0) == 0) throw;
        throw Error(source.path + ": " + what);
      }
    }
    case BackgroundSource::Kind::LeadingFrames:
      if (source.frames < 2)
        throw Error("--bg-frames " + std::to_string(source.frames) + ": expected at least 2 background frames");
      return TrainBackground(VideoReplay(video_path, source.frames, true), options);
  }
  throw Error("unknown background source");
}

Segmenter MakeSegmenter(const BackgroundSource& source, const std::string& video_path,
                        const SegmenterOptions& options) {
  cv::Mat image;
  BackgroundModel model = TrainFromSource(source, video_path, options.model, &image);
  if (!image.empty()) return Segmenter(std::move(model), std::move(image), options);
  return Segmenter(std::move(model), options);
}

}  // namespace hdtrack::seg
