#include "flag_names.h"

#include <string_view>

namespace hdtrack::app {
namespace {

struct FlagName {
  std::string_view library;  // as the library writes it
  std::string_view command;  // as the commands say it
};

// Longest phrases first where one contains another.
constexpr FlagName kFlagNames[] = {
    {"MocapOptions::mm_per_unit", "--mocap-scale"},                          // core/io/mocap.h
    {"ParseViewAngle(view)", "--view"},                                      // render/view_camera.h
    {"PlaceViewCamera: cannot place", "--view: cannot place"},
    {"(frame fewer poses, or place the camera yourself)", "(use --frames to render part of it, or give --camera)"},
    {"BackgroundSource::FromFrameSpec(spec)", "--bg-frames"},                // segmentation/segmenter.h
    {"BackgroundSource::frames", "--bg-frames"},
    {"ParseBoardSize(text)", "--board"},                                     // calibration/checkerboard.h
    {"ParseSensor(text)", "--sensor"},                                       // calibration/tsai.h
    {"GroundView(ground)", "--ground"},                                      // calibration/calibrate.h
    {"not one of the boards' images", "not one of the --images"},
    {"WalkCalibrationOptions::hfov_deg", "--hfov"},                          // calibration/walk_calibration.h
};

}  // namespace

std::string WithFlagNames(std::string message) {
  for (const FlagName& name : kFlagNames)
    for (std::size_t at = message.find(name.library); at != std::string::npos;
         at = message.find(name.library, at + name.command.size()))
      message.replace(at, name.library.size(), name.command);
  return message;
}

}  // namespace hdtrack::app
