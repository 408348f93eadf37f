#include "background_options.h"

namespace hdtrack::app {

void AddBackgroundOptions(CLI::App* cli, BackgroundArgs& args) {
  auto* background = cli->add_option("--background", args.background,
                                     "Empty scene: an image, or a video whose frames train the background model");
  auto* bg_frames = cli->add_option("--bg-frames", args.bg_frames,
                                    "The first N frames of the input video are the empty scene (default 30)");
  background->excludes(bg_frames);
  cli->add_option("--detection-rate", args.detection_rate,
                  "Share of training pixels each threshold keeps as background (default 0.999)");
  cli->add_option("--noise-floor", args.noise_floor,
                  "Noise (grey levels) assumed with a background image (default 2; raised to the first frame's)");
  cli->add_option("--min-blob-area", args.min_blob_area, "Smallest person blob, pixels (default 200)");
}

seg::BackgroundSource BackgroundSourceFrom(const BackgroundArgs& args) {
  if (!args.background.empty()) return seg::BackgroundSource::FromPath(args.background);
  return seg::BackgroundSource::LeadingFrames(args.bg_frames > 0 ? args.bg_frames : 30);
}

seg::SegmenterOptions SegmenterOptionsFrom(const BackgroundArgs& args) {
  seg::SegmenterOptions options;
  options.model.detection_rate = args.detection_rate;
  options.model.image_noise_sigma = args.noise_floor;
  options.blob.min_area = args.min_blob_area;
  return options;
}

}  // namespace hdtrack::app
