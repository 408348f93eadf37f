// Tracks a video frame by frame with the installed hdtrack libraries (find_package(hdtrack)):
// a pipeline TrackSession (hdtrack/pipeline/track_session.h) with background subtraction,
// origin cues and the condensation tracker scoring rendered silhouettes; the stature is
// given, so no frames are read ahead, and nothing is smoothed: each frame in, its row out.
//   track_frames VIDEO CAMERA.yml MODEL.hdm BACKGROUND.png STATURE_MM
#include <cstdio>
#include <memory>
#include <string>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/pipeline/track_session.h"

int main(int argc, char** argv) try {
  using namespace hdtrack;
  if (argc != 6) {
    std::fprintf(stderr, "usage: %s VIDEO CAMERA.yml MODEL.hdm BACKGROUND.png STATURE_MM\n", argv[0]);
    return 2;
  }
  const Camera camera = LoadCamera(argv[2]);
  const HierarchicalModel model = LoadModel(argv[3]);
  pipeline::SessionOptions options;
  options.tracker.stature_mm = std::stod(argv[5]);
  options.read_ahead.enabled = false;
  options.smooth = 0;
  auto observer = std::make_unique<pipeline::SilhouetteObserver>(
      camera, seg::MakeSegmenter(seg::BackgroundSource::FromPath(argv[4]), argv[1]), pipeline::SilhouetteOptions{});
  pipeline::TrackSession session(model, std::move(observer), options);

  VideoReader video(argv[1]);
  std::printf("frame,status,pelvis_x_mm,pelvis_y_mm,pelvis_z_mm\n");
  for (cv::Mat frame; video.Read(frame);) {
    for (const TrackRow& row : session.Push(frame)) {
      std::printf("%ld,%s", row.frame, std::string(TrackStatusName(row.status)).c_str());
      if (row.pose) std::printf(",%.1f,%.1f,%.1f", (*row.pose)(0, 0), (*row.pose)(1, 0), (*row.pose)(2, 0));
      std::printf("\n");
    }
  }
  session.Finish();
  return 0;
} catch (const hdtrack::Error& e) {
  std::fprintf(stderr, "track_frames: error: %s\n", e.what());
  return 1;
}
