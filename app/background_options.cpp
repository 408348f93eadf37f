#include "background_options.h"

#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"

namespace hdtrack::app {

void AddBackgroundOptions(CLI::App* cli, BackgroundArgs& args) {
  auto* background = cli->add_option(
      "--background", args.background,
      "Empty scene: an image, a video whose frames train the background model, or 'auto' (estimated from the "
      "input video: median of frames sampled over the clip, re-estimated without what moved)");
  auto* bg_frames = cli->add_option(
      "--bg-frames", args.bg_frames,
      "Frames of the input video that show the empty scene: N (the first N, default " +
          std::to_string(kDefaultBackgroundFrames) + ") or A:B (frames A to B inclusive, from 0; A: to the end)");
  background->excludes(bg_frames);
  cli->add_option("--background-out", args.background_out,
                  "Write the background image used (PNG; with --background auto also its record, <stem>.json)");
  cli->add_option("--detection-rate", args.segmenter.model.detection_rate,
                  "Share of training pixels each threshold keeps as background")
      ->capture_default_str();
  cli->add_option("--noise-floor", args.segmenter.model.image_noise_sigma,
                  "Noise (grey levels) assumed with a background image (raised to the first frame's)")
      ->capture_default_str();
  cli->add_option("--min-blob-area", args.segmenter.blob.min_area, "Smallest person blob, pixels")
      ->capture_default_str();
  cli->add_option("--shadow-uncertain-gain", args.segmenter.model.texture.uncertain_gain,
                  "Shadow candidates that fail the texture test but keep at least this share of the background's "
                  "brightness are foreground of uncertain class, which track weighs as neither foreground nor "
                  "background (1: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
}

seg::BackgroundSource BackgroundSourceFrom(const BackgroundArgs& args) {
  if (args.background == "auto") return seg::BackgroundSource::Estimated();
  if (!args.background.empty()) return seg::BackgroundSource::FromPath(args.background);
  if (!args.bg_frames.empty()) return seg::BackgroundSource::FromFrameSpec(args.bg_frames);
  return seg::BackgroundSource::LeadingFrames(kDefaultBackgroundFrames);
}

seg::SegmenterOptions SegmenterOptionsFrom(const BackgroundArgs& args) { return args.segmenter; }

seg::Segmenter MakeSegmenterFrom(const BackgroundArgs& args, const std::string& video_path,
                                 const seg::SegmenterOptions& options, seg::BackgroundEstimate* reuse) {
  const seg::BackgroundSource source = BackgroundSourceFrom(args);
  const bool estimated = source.kind == seg::BackgroundSource::Kind::Estimate;
  if (estimated && reuse && !reuse->image.empty()) {
    LogInfo("background: the estimate from " + video_path + " made for the camera, used again");
    return seg::Segmenter(seg::BackgroundFromImage(reuse->image, options.model), reuse->image, options);
  }
  LogInfo("background: " + source.Describe(video_path));
  seg::BackgroundEstimate estimate;
  seg::Segmenter segmenter = seg::MakeSegmenter(source, video_path, options, &estimate);
  if (estimated && reuse) *reuse = estimate;
  if (args.background_out.empty()) return segmenter;
  if (source.kind == seg::BackgroundSource::Kind::Estimate) {
    seg::SaveBackgroundEstimate(estimate, args.background_out);
  } else {
    cv::Mat mean;
    segmenter.Model().Mean().convertTo(mean, CV_8UC3);
    WriteImageAtomically(args.background_out, mean);
  }
  LogInfo("background: wrote " + args.background_out);
  return segmenter;
}

}  // namespace hdtrack::app
