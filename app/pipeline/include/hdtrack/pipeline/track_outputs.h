#pragma once
// What a tracking session writes (track_session.h), each a part the caller adds or leaves
// out: the track CSV (SPEC section 4, flushed row by row), a BVH of the motion, the overlay
// video, and for gait labs the OpenSim TRC markers and the sagittal joint angles (CSV and
// plot). Rows come in frame order, smoothed; `track.json` (what the track was made with)
// is written by WriteTrackInfo at the end.
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hdtrack/core/body/body_build.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/tracking/joint_angles.h"
#include "hdtrack/core/body/projection.h"
#include "hdtrack/core/body/stature.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/trc_export.h"
#include "hdtrack/core/io/video.h"

namespace hdtrack::render {
class SilhouetteRenderer;
}

namespace hdtrack::pipeline {

// What the outputs learn when tracking starts.
struct TrackStart {
  double fps = 30;
  double stature_mm = 0;             // the figure's stature (drawing, BVH proportions)
  const ImageProjection* projection = nullptr;  // how the frames were taken
  const Camera* camera = nullptr;     // when the figure can be rendered (perspective)
};

// What the outputs learn when tracking ends (before Close).
struct TrackEnd {
  std::optional<BoneLengths> bone_lengths;  // the person's (when their shape was estimated or given)
};

class TrackOutput {
 public:
  virtual ~TrackOutput() = default;
  virtual void Begin(const TrackStart& start) {}
  virtual void End(const TrackEnd& end) {}
  // Whether Write needs the frame's image (the session then holds it through the smoothing lag).
  virtual bool DrawsFrames() const { return false; }
  // One row; `image` is the frame's (empty unless DrawsFrames).
  virtual void Write(const TrackRow& row, const cv::Mat& image) = 0;
  virtual void Close() {}
};

// track.csv, opened at once (a bad path fails before any work), `path.partial` until Close.
class CsvOutput : public TrackOutput {
 public:
  explicit CsvOutput(const std::string& path) : writer_(path) {}
  void Write(const TrackRow& row, const cv::Mat&) override { writer_.Write(row); }
  void Close() override { writer_.Close(); }

 private:
  TrackCsvWriter writer_;
};

// A BVH of a canonical skeleton fitted to the whole track (core/io/bvh_export.h); poses are
// kept until Close (432 bytes a frame). Not written, with a warning, when no row has a pose.
// With the person's bone lengths (TrackEnd) every pose is retargeted to them first, so the
// skeleton has the person's estimated proportions (also in the frames before the estimate).
class BvhOutput : public TrackOutput {
 public:
  explicit BvhOutput(std::string path) : path_(std::move(path)) {}
  void Begin(const TrackStart& start) override { fps_ = start.fps; }
  void End(const TrackEnd& end) override { bone_lengths_ = end.bone_lengths; }
  void Write(const TrackRow& row, const cv::Mat&) override;
  void Close() override;

 private:
  std::string path_;
  double fps_ = 30;
  PoseSequence poses_;
  std::optional<BoneLengths> bone_lengths_;
};

// Overlay (paper figure 10): the frame with the fitted figure tinted and outlined and its
// skeleton, a side view of the 3D skeleton beside it, frame number and status.
class OverlayOutput : public TrackOutput {
 public:
  explicit OverlayOutput(std::string path);
  ~OverlayOutput() override;
  void Begin(const TrackStart& start) override;
  bool DrawsFrames() const override { return true; }
  void Write(const TrackRow& row, const cv::Mat& image) override;
  void Close() override;

 private:
  // Drawing and encoding run on a thread of their own (off the frame loop: an HD frame
  // costs milliseconds to draw and encode), fed through a queue of at most kQueuedFrames;
  // its OSMesa context (the figure's silhouette) is made on that thread. An error there
  // comes back from the next Write or from Close.
  static constexpr size_t kQueuedFrames = 4;
  void Loop();
  void Draw(const TrackRow& row, const cv::Mat& image);
  void Stop();
  void ThrowIfFailed();

  std::string path_;
  double fps_ = 30, stature_mm_ = 0;
  std::optional<ImageProjection> projection_;
  std::optional<Camera> camera_;
  std::unique_ptr<render::SilhouetteRenderer> renderer_;  // the drawing thread's
  std::unique_ptr<VideoWriter> writer_;
  cv::Mat mask_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<TrackRow, cv::Mat>> queue_;
  bool closing_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

// OpenSim marker file in Pose2Sim's TRC layout (core/io/trc_export.h).
class TrcOutput : public TrackOutput {
 public:
  explicit TrcOutput(std::string path) : path_(std::move(path)) {}
  void Begin(const TrackStart& start) override;
  void Write(const TrackRow& row, const cv::Mat&) override { writer_->Write(row); }
  void Close() override;

 private:
  std::string path_;
  std::unique_ptr<TrcWriter> writer_;
};

// Hip, knee and ankle flexion and trunk lean per frame (core/tracking/joint_angles.h): a CSV and/or
// a PNG plot over time (either path may be empty).
class GaitAnglesOutput : public TrackOutput {
 public:
  GaitAnglesOutput(const std::string& csv_path, std::string plot_path);
  void Write(const TrackRow& row, const cv::Mat&) override;
  void Close() override;

 private:
  std::unique_ptr<GaitAnglesCsvWriter> csv_;
  std::string plot_path_;
  std::vector<GaitAnglesRow> plot_rows_;
};

// `track.json` beside `csv_path` (its extension replaced): the stature, where it came from
// and from how many frames, and the number of rows. Written atomically.
// frames_walking_backwards: frames tracked facing against the direction of motion (core/tracker.h).
void WriteTrackInfo(const std::string& csv_path, const StatureEstimate& stature, long frames,
                    long frames_walking_backwards = 0);

}  // namespace hdtrack::pipeline
