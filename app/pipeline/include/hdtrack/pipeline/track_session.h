#pragma once
// The tracking pipeline as a library (what `hdtrack track` runs): frames go in one at a
// time with their time, tracked rows come out. A session is
//   observer  -> what a frame tells the tracker: silhouettes (Horprasert segmentation,
//                origin cue, OSMesa scorer) or 2D landmarks (observers.h);
//   read-ahead -> the first frames are held (at most ReadAheadOptions::max_frames) while
//                they give the walking direction and the stature, then tracked;
//   tracker   -> core/tracking/tracker.h, one Step per frame;
//   smoother  -> fixed-lag smoothing of the rows (core/tracking/track_smoother.h);
//   outputs   -> any of CSV, BVH, overlay, TRC, joint angles (track_outputs.h).
// Each part beyond the tracker can be left out (ReadAheadOptions::enabled, smooth = 0,
// no outputs). With neither read-ahead nor smoothing every Push returns its own row.
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/body/stature.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/tracking/track_smoother.h"
#include "hdtrack/core/tracking/tracker.h"
#include "hdtrack/pipeline/frame_observer.h"
#include "hdtrack/pipeline/shape_file.h"
#include "hdtrack/pipeline/track_outputs.h"

namespace hdtrack::pipeline {

// The frames held before tracking starts: the walking direction from the origin cues of
// the first stretch with a person, readings of the stature from every frame showing the
// whole person (core/body/stature.h).
struct ReadAheadOptions {
  bool enabled = true;
  int heading_frames = 30;             // frames of the first stretch with a person
  int stature_readings = 60;           // whole-person frames wanted for the stature
  long max_frames = 600;               // frames held at most (their images are kept)
  // ... and at most this many megabytes of their images (1024: 600 frames up to 1024x576;
  // a 1080p video's read-ahead ends after 173 frames instead of holding 3.7 GB).
  double max_held_mb = 1024;
  double heading_min_travel_mm = 250;  // ground travel that gives the walking direction

  // False with `why` naming the field and the rule it breaks (why may be null).
  bool IsValid(std::string* why) const;
};

// Beyond this the smoother's binomial weights reach every other frame of a stride.
inline constexpr int kMaxSmoothLag = 10;

struct SessionOptions {
  TrackerOptions tracker;  // stature_mm 0: estimated (read-ahead, else the tracker's own)
  ReadAheadOptions read_ahead;
  int smooth = 2;          // fixed-lag smoothing, frames either side, <= kMaxSmoothLag (0 = raw rows)
  double fps = 30;         // of the outputs (BVH, TRC, overlay video)
  long max_frames = 0;     // frames tracked at most (0 = all); later frames only feed the read-ahead
  std::string source_name = "frames";  // what errors and warnings call the input
  // The person's shape given (core/body/person_shape.h; `track --shape FILE`): applied from
  // the first frame, not estimated. Empty: estimated when tracker.shape_frames > 0.
  std::optional<PersonShape> shape;
  // Estimate the shape first from the read-ahead's frames (tracked once for it alone), so
  // that every row has it (true), or only while tracking, from the end of the first window.
  bool shape_pass = true;

  bool IsValid(std::string* why) const;
  void Check() const;  // throws Error with IsValid's reason
};

struct SessionCounts {
  long frames_in = 0;  // frames tracked
  long rows = 0, ok = 0, lost = 0, no_person = 0;  // rows emitted
  long facing_against_motion = 0;  // frames tracked facing away from the motion (walking backwards)
};

// Where the time goes (seconds), for the caller's report.
struct SessionTiming {
  double observe = 0, score = 0, track = 0, output = 0;
  long candidates = 0;
};

class TrackSession {
 public:
  // `model` must outlive the session. Options are checked (Error naming the field).
  TrackSession(const HierarchicalModel& model, std::unique_ptr<FrameObserver> observer, const SessionOptions& options);
  ~TrackSession();
  TrackSession(const TrackSession&) = delete;
  TrackSession& operator=(const TrackSession&) = delete;

  // Before the first frame; opened when tracking starts (after the read-ahead).
  void AddOutput(std::unique_ptr<TrackOutput> output);
  // Stops tracking before the next frame when it returns true (e.g. Ctrl-C).
  void SetStopCheck(std::function<bool()> should_stop) { should_stop_ = std::move(should_stop); }

  // One frame (frames in order; the image is copied when held). Returns the rows that
  // became final with it: none while reading ahead or within the smoothing lag, several
  // when the read-ahead ends.
  std::span<const TrackRow> Push(const FrameInput& frame);
  // A video frame: index = frames pushed so far, time = index / fps.
  std::span<const TrackRow> Push(const cv::Mat& image);
  // At the end of the input: tracks the frames still held, flushes the smoother and
  // closes the outputs. Returns the last rows.
  std::span<const TrackRow> Finish();

  // False once max_frames frames are tracked and the read-ahead is over.
  bool WantsFrames() const;
  bool Stopped() const { return stopped_; }
  const SessionCounts& Counts() const { return counts_; }
  const SessionTiming& Timing() const { return timing_; }
  // CPU time the observer's scoring workers have used so far (s): with Timing().score it
  // tells how busy they kept the cores.
  double ScoringCpuSeconds() const { return observer_->ScoringCpuSeconds(); }
  // The stature tracked with, once tracking started, when the observer reads statures
  // (silhouettes); empty with landmarks (the tracker estimates it from the first frames).
  const std::optional<StatureEstimate>& Stature() const { return stature_; }
  long FramesReadAhead() const { return frames_read_ahead_; }
  const Tracker* CurrentTracker() const { return tracker_.get(); }
  // The person's shape tracked with (given, estimated, or the model's), once tracking started.
  std::optional<ShapeRecord> Shape() const;

 private:
  class TimedScorer;
  void EndReadAhead();
  void Start();         // the tracker, then the outputs
  void StartTracker();  // the stature, the tracker, the observer's scorer
  bool ShapePassWanted() const;
  void ShapePass(const std::vector<FrameInput>& held);
  struct ShapePassResult {
    PersonShape shape;
    int windows = 0;
    long frames_used = 0;
  };
  std::optional<ShapePassResult> pass_shape_;
  // `owned`: frame.image is the session's own copy (a held frame), kept for drawing uncopied.
  void Track(const FrameInput& frame, bool owned = false);
  void Emit(const TrackRow& row);

  const HierarchicalModel& model_;
  std::unique_ptr<FrameObserver> observer_;
  SessionOptions options_;
  std::vector<std::unique_ptr<TrackOutput>> outputs_;
  std::function<bool()> should_stop_;
  std::unique_ptr<Tracker> tracker_;
  std::unique_ptr<TimedScorer> scorer_;
  TrackSmoother smoother_;
  bool reading_ahead_ = true, started_ = false, stopped_ = false, finished_ = false;
  std::vector<FrameInput> held_;       // read-ahead frames
  std::deque<cv::Mat> pending_images_;  // images of the rows the smoother holds (when an output draws them)
  std::vector<TrackRow> ready_;        // what the last call returns
  long frames_pushed_ = 0, frames_read_ahead_ = 0;
  double held_bytes_ = 0;
  std::optional<StatureEstimate> stature_;
  SessionCounts counts_;
  SessionTiming timing_;
  bool facing_against_motion_ = false;  // the last tracked frame's
};

}  // namespace hdtrack::pipeline
