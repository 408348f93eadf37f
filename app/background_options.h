#pragma once
// The background-subtraction options shared by the commands that segment video
// (`hdtrack segment`, `hdtrack track`): where the empty scene comes from and the model's
// main settings, added to a subcommand in one call.
#include <CLI/CLI.hpp>
#include <string>

#include "hdtrack/segmentation/segmenter.h"

namespace hdtrack::app {

struct BackgroundArgs {
  std::string background;  // --background: image or video of the empty scene, or "auto"
  std::string bg_frames;   // --bg-frames: N (the first N frames, default 30) or A:B (frames A to B)
  std::string background_out;  // --background-out: write the background image used
  // --detection-rate, --noise-floor, --min-blob-area bound to their fields (their defaults
  // are the segmenter's); the rest as seg::SegmenterOptions has them.
  seg::SegmenterOptions segmenter;
};

// Background frames with neither --background nor --bg-frames: the first this many.
inline constexpr int kDefaultBackgroundFrames = 30;

// Adds --background, --bg-frames (mutually exclusive), --background-out, --detection-rate,
// --noise-floor and --min-blob-area to `cli`, writing into `args` (which must outlive the parse).
void AddBackgroundOptions(CLI::App* cli, BackgroundArgs& args);

// The background source the options name (--bg-frames 30 when neither is given).
seg::BackgroundSource BackgroundSourceFrom(const BackgroundArgs& args);

// Segmenter options with the model and blob settings of `args` (the rest default).
seg::SegmenterOptions SegmenterOptionsFrom(const BackgroundArgs& args);

// The segmenter for `video_path` from the options: trains (or, with --background auto,
// estimates) the background, logs where it came from and writes --background-out (for an
// estimate with its record, <stem>.json). With `reuse`, an estimate is made once per run:
// when `reuse` holds one (an earlier call's, for the same video) it is used again, else the
// one made is kept there (`track --camera auto --background auto` estimates the camera first).
seg::Segmenter MakeSegmenterFrom(const BackgroundArgs& args, const std::string& video_path,
                                 const seg::SegmenterOptions& options, seg::BackgroundEstimate* reuse = nullptr);

}  // namespace hdtrack::app
