#pragma once
// A camera from the walking person in a video (`hdtrack calibrate --from-video`,
// `hdtrack track --camera auto`): segment every frame, take the head and foot points of the
// whole-person frames, fit the camera (calibration/walk_calibration.h) and report.
#include <string>

#include "background_options.h"
#include "hdtrack/calibration/walk_calibration.h"
#include "hdtrack/core/body/camera.h"

namespace hdtrack::app {

struct WalkCameraArgs {
  double stature_mm = 0;  // 0: assumed (calib::WalkCalibrationOptions' default)
  double hfov_deg = 0;    // 0: estimated when the walk allows, else an assumed phone camera's
};

// Adds --stature-mm (unless the command has its own) and --hfov.
void AddWalkCameraOptions(CLI::App* cli, WalkCameraArgs& args, bool stature_option);

// Runs the whole chain on `video` and prints what was assumed, the estimate and its fit.
// With neither --background nor --bg-frames the background is estimated from the video.
// `reuse`: as MakeSegmenterFrom's (the background estimate kept for the tracking pass).
calib::WalkCalibration CameraFromWalkVideo(const std::string& video, const BackgroundArgs& background,
                                           const WalkCameraArgs& args, seg::BackgroundEstimate* reuse = nullptr);

// `path`, or with "auto" the camera estimated from the walk in `video` (CameraFromWalkVideo).
Camera LoadOrEstimateCamera(const std::string& path, const std::string& video, const BackgroundArgs& background,
                            const WalkCameraArgs& args, seg::BackgroundEstimate* reuse = nullptr);

}  // namespace hdtrack::app
