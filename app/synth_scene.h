#pragma once
// The scenes real videos have, for `hdtrack synth` (issue 16 item 5): a static occluder in
// front of the walk, a lighting step and a slow drift, a second person walking through, and
// a pause (the person standing still, then walking on). Each is a pure function of its
// parameters, the camera and the walk, so that tests can check what is drawn.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack::app {

// A box standing on the floor between the camera and the middle of the walk.
enum class OccluderKind { Pillar, Table };
OccluderKind ParseOccluder(const std::string& name);  // "pillar" or "table"; else hdtrack::Error

struct Occluder {
  cv::Mat mask;    // CV_8U 255 where the occluder is seen
  cv::Mat colour;  // CV_8UC3, the occluder's pixels (valid under mask)
};

// The box: a pillar 300 mm x 300 mm, 2500 mm high; a table 1400 mm wide (along the walk),
// 700 mm deep, 750 mm high (solid to the floor: it hides the legs). Its centre stands on the
// floor 900 mm from the middle frame's pelvis towards the camera (horizontally).
Occluder MakeOccluder(OccluderKind kind, const Camera& camera, const PoseSequence& poses);
// frame := occluder where its mask is set.
void DrawOccluder(const Occluder& occluder, cv::Mat& frame);

// Global illumination: the gain on every pixel of frame `index` of `frames`: `drift` reached
// linearly at the last frame (1 at the first), times `step_gain` from `step_frame` on
// (step_frame < 0: no step).
struct Lighting {
  long step_frame = -1;
  double step_gain = 1;
  double drift = 1;
  bool Any() const { return step_frame >= 0 || drift != 1; }
  double Gain(long index, long frames) const;
};
void ApplyGain(double gain, cv::Mat& frame);  // BGR CV_8UC3, saturating

// The second person's walk: the first walk's motion (or another) turned to walk the other
// way through the middle of the first walk, `depth_mm` further from the camera (negative:
// nearer), starting `start_frame` frames into the first walk. Frames before the start or
// after its end have no pose.
std::vector<std::optional<Pose>> SecondWalker(const PoseSequence& second, const PoseSequence& first,
                                              const Camera& camera, double depth_mm, long start_frame);

// The first walk with frame `at` held for `frames` more frames (a person standing still).
void InsertPause(PoseSequence& poses, long at, long frames);

// "A,B" -> two numbers; hdtrack::Error naming `flag` otherwise.
std::pair<double, double> ParsePair(const std::string& flag, const std::string& text);

}  // namespace hdtrack::app
