// Tracks a video frame by frame with the installed hdtrack libraries
// (find_package(hdtrack)): background subtraction, origin cue, the condensation
// tracker scoring rendered silhouettes; prints one line per frame.
//   track_frames VIDEO CAMERA.yml MODEL.hdm BACKGROUND.png STATURE_MM
#include <cstdio>
#include <string>

#include "hdtrack/core/camera.h"
#include "hdtrack/core/error.h"
#include "hdtrack/core/hierarchical_model.h"
#include "hdtrack/core/tracker.h"
#include "hdtrack/core/video.h"
#include "hdtrack/render/silhouette.h"
#include "hdtrack/segmentation/origin_cue.h"
#include "hdtrack/segmentation/segmenter.h"

int main(int argc, char** argv) try {
  using namespace hdtrack;
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s VIDEO CAMERA.yml MODEL.hdm BACKGROUND.png STATURE_MM\n", argv[0]);
    return 2;
  }
  const std::string video_path = argv[1];
  const Camera camera = LoadCamera(argv[2]);
  const HierarchicalModel model = LoadModel(argv[3]);
  const double stature_mm = std::stod(argv[5]);
  seg::Segmenter segmenter = seg::MakeSegmenter(seg::BackgroundSource::FromPath(argv[4]), video_path);
  render::SilhouetteScorer scorer(camera, render::BodyShape{stature_mm});
  TrackerOptions options;
  options.stature_mm = stature_mm;
  Tracker tracker(model, options);

  VideoReader video(video_path);
  std::printf("frame,status,pelvis_x_mm,pelvis_y_mm,pelvis_z_mm\n");
  for (cv::Mat frame; video.Read(frame);) {
    const seg::SegmentResult& segmented = segmenter.Segment(frame);
    FrameObservation observation;
    observation.person = segmented.person.has_value();
    if (observation.person) {
      if (const auto cue = seg::EstimateOrigin(*segmented.person, camera, stature_mm)) observation.origin_mm = cue->origin_mm;
      scorer.SetForeground(segmented.foreground);
      scorer.SetColour(frame);
      observation.cost_scale = std::max(1, cv::countNonZero(scorer.ScoringForeground()));
    }
    const TrackerFrame result = tracker.Step(observation, scorer);
    std::printf("%ld,%s", video.FramesRead() - 1, std::string(TrackStatusName(result.status)).c_str());
    if (result.pose) std::printf(",%.1f,%.1f,%.1f", (*result.pose)(0, 0), (*result.pose)(1, 0), (*result.pose)(2, 0));
    std::printf("\n");
  }
  return 0;
} catch (const hdtrack::Error& e) {
  std::fprintf(stderr, "track_frames: error: %s\n", e.what());
  return 1;
}
