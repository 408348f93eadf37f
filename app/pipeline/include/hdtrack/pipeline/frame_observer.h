#pragma once
// What a frame tells the tracker (track_session.h): its observation (person or not, origin
// cue, stature reading, cost scale) and the scorer that weighs candidate poses on it. Two
// observers: SilhouetteObserver (Horprasert segmentation, seg::EstimateOrigin, the OSMesa
// silhouette scorer) and LandmarkObserver (2D landmarks, core/tracking/landmark_scorer.h).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/tracking/landmark_scorer.h"
#include "hdtrack/core/tracking/observation.h"
#include "hdtrack/core/tracking/pose_scorer.h"
#include "hdtrack/core/body/projection.h"
#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/core/tracking/tracker.h"
#include "hdtrack/segmentation/segmenter.h"

namespace hdtrack::render {
class SilhouetteScorer;
}

namespace hdtrack::pipeline {

struct FrameInput {
  long index = 0;       // frame number (increasing; landmark rows may skip frames)
  double time_s = 0;    // the row's time_s
  cv::Mat image;        // BGR CV_8UC3: segmented (silhouettes) or drawn on (overlay); may be empty with landmarks
  std::optional<Landmarks2d> landmarks;  // pixels, NaN where missing (landmarks)
};

// What the read-ahead learns from the frames it holds.
struct ReadAheadCues {
  std::vector<Eigen::Vector2d> ground_track;  // origin cues (x, y mm) that give the walking direction
  std::vector<double> apparent_statures_mm;   // one per whole-person frame
  bool heading_exact = true;                   // false: only the sense along a parallel view is known
};

class FrameObserver {
 public:
  virtual ~FrameObserver() = default;
  // Read-ahead: takes what `frame` tells of the heading and the stature (cue_stature_mm:
  // the stature origin cues assume). False once it has enough (the frame is not used).
  virtual bool ReadAhead(const FrameInput& frame, double cue_stature_mm, int heading_frames, int stature_readings) = 0;
  virtual const ReadAheadCues& Cues() const = 0;
  // Whether the cues carry stature readings (the session then chooses the stature).
  virtual bool ReadsStature() const = 0;
  // The blob's apparent height over the stature for `tracker`'s model (stature readings).
  virtual double ApparentHeightPerStature(const Tracker& tracker) const { return tracker.LandmarkHeightPerStature(); }
  // Tracking starts with this stature: the scorer is set up, the read-ahead's state forgotten.
  virtual void Start(double stature_mm) = 0;
  // The frame's observation; the scorer weighs candidates on this frame until the next call.
  virtual FrameObservation Observe(const FrameInput& frame, const Tracker& tracker) = 0;
  virtual PoseScorer& Scorer() = 0;
  // How rows are drawn (overlay): the projection, and the camera when the figure can be rendered.
  virtual const ImageProjection& Projection() const = 0;
  virtual const Camera* RenderCamera() const = 0;
  // The stature the overlay draws with when the session chose none.
  virtual double DrawingStatureMm(const Tracker& tracker) const = 0;
};

struct SilhouetteOptions {
  cv::Size score_size{160, 120};  // resolution silhouettes are compared at
  int threads = 0;                // scoring workers (0 = one per hardware thread)
  double colour_weight = 30;      // colour-layout term (0 = binary silhouettes only)

  bool IsValid(std::string* why) const;
};

// Silhouettes: each frame segmented against the background, the origin cue from the
// blob, candidates rendered as cone-and-sphere silhouettes and compared (render/silhouette.h).
class SilhouetteObserver : public FrameObserver {
 public:
  SilhouetteObserver(const Camera& camera, seg::Segmenter segmenter, const SilhouetteOptions& options);
  ~SilhouetteObserver() override;
  bool ReadAhead(const FrameInput& frame, double cue_stature_mm, int heading_frames, int stature_readings) override;
  const ReadAheadCues& Cues() const override { return cues_; }
  bool ReadsStature() const override { return true; }
  double ApparentHeightPerStature(const Tracker& tracker) const override;
  void Start(double stature_mm) override;
  FrameObservation Observe(const FrameInput& frame, const Tracker& tracker) override;
  PoseScorer& Scorer() override;
  const ImageProjection& Projection() const override { return projection_; }
  const Camera* RenderCamera() const override { return &camera_; }
  double DrawingStatureMm(const Tracker& tracker) const override { return tracker.StatureMm(); }

 private:
  void CheckSize(const FrameInput& frame) const;

  Camera camera_;
  ImageProjection projection_;
  seg::Segmenter segmenter_;
  SilhouetteOptions options_;
  std::unique_ptr<render::SilhouetteScorer> scorer_;  // from Start (needs the stature)
  ReadAheadCues cues_;
  bool first_stretch_over_ = false;
};

// 2D landmarks (paper section 4), perspective through a camera or a parallel view.
class LandmarkObserver : public FrameObserver {
 public:
  explicit LandmarkObserver(const ImageProjection& projection);
  bool ReadAhead(const FrameInput& frame, double cue_stature_mm, int heading_frames, int stature_readings) override;
  const ReadAheadCues& Cues() const override { return cues_; }
  bool ReadsStature() const override { return false; }
  void Start(double) override {}
  FrameObservation Observe(const FrameInput& frame, const Tracker& tracker) override;
  PoseScorer& Scorer() override { return scorer_; }
  const ImageProjection& Projection() const override { return projection_; }
  const Camera* RenderCamera() const override { return projection_.PerspectiveCamera(); }
  double DrawingStatureMm(const Tracker& tracker) const override;

 private:
  ImageProjection projection_;
  LandmarkScorer scorer_;
  ReadAheadCues cues_;
  int rows_seen_ = 0;
};

}  // namespace hdtrack::pipeline
