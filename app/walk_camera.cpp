#include "walk_camera.h"

#include <cstdio>
#include <map>
#include <vector>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/segmentation/head_foot.h"
#include "flag_names.h"
#include "progress.h"

namespace hdtrack::app {
namespace {

struct WalkPoints {
  std::vector<calib::WalkObservation> observations;
  long frames = 0, without_person = 0;
  std::map<seg::HeadFootReject, long> rejected;
};

WalkPoints FindWalkPoints(const std::string& video_path, seg::Segmenter& segmenter) {
  VideoReader video(video_path);
  Progress progress("calibrate: head and foot points", video.FrameCountHint());
  WalkPoints walk;
  cv::Mat frame;
  while (video.Read(frame)) {
    const long index = video.FramesRead() - 1;
    const seg::SegmentResult& result = segmenter.Segment(frame);
    progress.Update(index + 1);
    if (!result.person) {
      ++walk.without_person;
      continue;
    }
    seg::HeadFootReject reason = seg::HeadFootReject::None;
    const auto points = seg::FindHeadFoot(result.foreground, *result.person, {}, &reason);
    if (!points) {
      ++walk.rejected[reason];
      continue;
    }
    walk.observations.push_back({index, points->head_px, points->foot_px});
  }
  progress.Finish();
  walk.frames = video.FramesRead();
  return walk;
}

void ReportFrames(const WalkPoints& walk) {
  std::printf("Camera from the walk: %ld frames, %zu with the whole person (%ld without a person", walk.frames,
              walk.observations.size(), walk.without_person);
  for (const auto& [reason, count] : walk.rejected)
    std::printf(", %ld %s", count, seg::HeadFootRejectName(reason));
  std::printf(")\n");
}

void ReportResult(const calib::WalkCalibration& c, const calib::WalkCalibrationOptions& options, bool stature_given) {
  std::printf("  %d frames kept by the robust fit", c.used);
  if (!c.rejected_frames.empty()) std::printf(" (%zu left out as outliers)", c.rejected_frames.size());
  std::printf("\n");
  std::printf("  assumed: stature %.0f mm%s, walking head height %.0f mm (x%.3f); flat floor; principal point at "
              "the image centre, square pixels, no distortion\n",
              options.stature_mm, stature_given ? " (given)" : " (not given: an assumed adult's, give --stature-mm)",
              c.walking_height_mm, options.walking_height_per_stature);
  std::printf("  focal length %.1f px (horizontal field of view %.1f deg): %s\n", c.focal_px, c.hfov_deg,
              WithFlagNames(c.focal_note).c_str());
  std::printf("  height %.0f mm (+- %.0f), pitch %.2f deg down (+- %.2f), roll %.2f deg (+- %.2f)\n", c.height_mm,
              c.height_error_mm, c.pitch_deg, c.pitch_error_deg, c.roll_deg, c.roll_error_deg);
  std::printf("  fit: head/foot RMS %.2f px; height above the floor RMS %.0f mm (spread %.1f %% of the walking "
              "height)\n",
              c.rms_px, c.height_above_floor_rms_mm, c.height_above_floor_sd_percent);
  if (c.height_above_floor_sd_percent > 5)
    LogWarning("the person's height above the floor varies by " + std::to_string(c.height_above_floor_sd_percent) +
               " % from frame to frame: the floor may not be flat, or the segmentation cuts off head or feet");
}

}  // namespace

void AddWalkCameraOptions(CLI::App* cli, WalkCameraArgs& args, bool stature_option) {
  if (stature_option)
    cli->add_option("--stature-mm", args.stature_mm,
                    "With --from-video: the person's stature (default: an assumed 1700 mm; the camera height scales "
                    "with it)")
        ->check(CLI::Range(1000.0, 2300.0));
  cli->add_option("--hfov", args.hfov_deg,
                  "With --from-video / --camera auto: the horizontal field of view, degrees (default: estimated when "
                  "the walk shows enough perspective, else a phone camera's 69.4)")
      ->check(CLI::Range(10.0, 150.0));
}

calib::WalkCalibration CameraFromWalkVideo(const std::string& video, const BackgroundArgs& background,
                                           const WalkCameraArgs& args, seg::BackgroundEstimate* reuse) {
  BackgroundArgs bg = background;
  if (bg.background.empty() && bg.bg_frames.empty()) bg.background = "auto";
  seg::Segmenter segmenter = MakeSegmenterFrom(bg, video, SegmenterOptionsFrom(bg), reuse);
  const WalkPoints walk = FindWalkPoints(video, segmenter);
  calib::WalkCalibrationOptions options;
  if (args.stature_mm > 0) options.stature_mm = args.stature_mm;
  if (args.hfov_deg > 0) options.hfov_deg = args.hfov_deg;
  ReportFrames(walk);
  calib::WalkCalibration result;
  try {
    result = calib::CalibrateFromWalk(walk.observations, segmenter.Model().Width(), segmenter.Model().Height(), options);
  } catch (const Error& e) {
    throw Error(video + ": " + e.what());
  }
  ReportResult(result, options, args.stature_mm > 0);
  return result;
}

Camera LoadOrEstimateCamera(const std::string& path, const std::string& video, const BackgroundArgs& background,
                            const WalkCameraArgs& args, seg::BackgroundEstimate* reuse) {
  if (path != "auto") return LoadCamera(path);
  if (video.empty()) throw Error("--camera auto needs --video (the camera is estimated from the walk in it)");
  LogInfo("--camera auto: estimating the camera from the walk in " + video);
  return CameraFromWalkVideo(video, background, args, reuse).camera;
}

}  // namespace hdtrack::app
