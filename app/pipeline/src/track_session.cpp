#include "hdtrack/pipeline/track_session.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/util/options_check.h"

namespace hdtrack::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

}  // namespace

bool ReadAheadOptions::IsValid(std::string* why) const {
  OptionsCheck check("ReadAheadOptions", why);
  return check.That(heading_frames >= 2, "heading_frames", "must be >= 2 (a direction needs two positions)",
                    heading_frames) &&
         check.That(stature_readings >= 1, "stature_readings", "must be >= 1", stature_readings) &&
         check.That(max_frames >= 1, "max_frames", "must be >= 1", max_frames) &&
         check.That(max_held_mb > 0, "max_held_mb", "must be > 0", max_held_mb) &&
         check.That(std::isfinite(heading_min_travel_mm) && heading_min_travel_mm >= 0, "heading_min_travel_mm",
                    "must be finite and >= 0", heading_min_travel_mm);
}

bool SessionOptions::IsValid(std::string* why) const {
  OptionsCheck check("SessionOptions", why);
  if (!tracker.IsValid(why) || !read_ahead.IsValid(why)) return false;
  return check.That(smooth >= 0 && smooth <= kMaxSmoothLag, "smooth", "must be in [0, kMaxSmoothLag = 10]", smooth) &&
         check.That(std::isfinite(fps) && fps > 0, "fps", "must be finite and > 0", fps) &&
         check.That(max_frames >= 0, "max_frames", "must be >= 0 (0 = all)", max_frames);
}

void SessionOptions::Check() const { CheckOptions(*this); }

// Forwards to the observer's scorer and adds up the time spent in it.
class TrackSession::TimedScorer : public PoseScorer {
 public:
  TimedScorer(PoseScorer& inner, SessionTiming& timing) : inner_(inner), timing_(timing) {
    if (&inner.RootScorer() != &inner) root_ = std::make_unique<TimedScorer>(inner.RootScorer(), timing);
  }
  void Score(std::span<const Pose> candidates, std::span<double> costs) override {
    const auto start = Clock::now();
    inner_.Score(candidates, costs);
    timing_.score += Seconds(start);
    timing_.candidates += static_cast<long>(candidates.size());
  }
  PoseScorer& RootScorer() override { return root_ ? *root_ : *this; }
  bool ScoresShape() const override { return inner_.ScoresShape(); }
  void SetWidthScales(const WidthScales& widths) override { inner_.SetWidthScales(widths); }
  void KeepObservation(int slot) override { inner_.KeepObservation(slot); }
  void ScoreKept(int slot, std::span<const Pose> candidates, std::span<const WidthScales> widths,
                 std::span<double> costs) override {
    const auto start = Clock::now();
    inner_.ScoreKept(slot, candidates, widths, costs);
    timing_.score += Seconds(start);
    timing_.candidates += static_cast<long>(candidates.size());
  }

 private:
  PoseScorer& inner_;
  SessionTiming& timing_;
  std::unique_ptr<TimedScorer> root_;  // when the inner scorer has its own for the root particles
};

TrackSession::TrackSession(const HierarchicalModel& model, std::unique_ptr<FrameObserver> observer,
                           const SessionOptions& options)
    : model_(model), observer_(std::move(observer)), options_(options), smoother_(options.smooth) {
  options_.Check();
  if (!observer_) throw Error("TrackSession: no observer");
  if (!observer_->ReadsStature() && !(options_.tracker.stature_mm > 0) && !observer_->Projection().IsParallel())
    throw Error(options_.source_name + ": landmarks in a perspective view need TrackerOptions::stature_mm (> 0): "
                "their size alone gives no depth");
  reading_ahead_ = options_.read_ahead.enabled;
}

TrackSession::~TrackSession() = default;

void TrackSession::AddOutput(std::unique_ptr<TrackOutput> output) {
  if (started_) throw Error("TrackSession::AddOutput: tracking has started");
  outputs_.push_back(std::move(output));
}

bool TrackSession::WantsFrames() const {
  if (stopped_ || finished_) return false;
  return reading_ahead_ || options_.max_frames <= 0 || counts_.frames_in < options_.max_frames;
}

std::span<const TrackRow> TrackSession::Push(const cv::Mat& image) {
  FrameInput frame;
  frame.index = frames_pushed_;
  frame.time_s = static_cast<double>(frames_pushed_) / options_.fps;
  frame.image = image;
  return Push(frame);
}

std::span<const TrackRow> TrackSession::Push(const FrameInput& frame) {
  if (finished_) throw Error("TrackSession::Push after Finish");
  ready_.clear();
  ++frames_pushed_;
  if (reading_ahead_) {
    const double cue_stature =
        options_.tracker.stature_mm > 0 ? options_.tracker.stature_mm : options_.tracker.default_stature_mm;
    const auto start = Clock::now();
    const bool wanted = observer_->ReadAhead(frame, cue_stature, options_.read_ahead.heading_frames,
                                             observer_->ReadsStature() && options_.tracker.stature_mm <= 0
                                                 ? options_.read_ahead.stature_readings
                                                 : 0);
    timing_.observe += Seconds(start);
    held_.push_back(frame);
    held_.back().image = frame.image.clone();
    held_bytes_ += static_cast<double>(frame.image.total() * frame.image.elemSize());
    constexpr double kBytesPerMb = 1024.0 * 1024.0;
    // With the shape pass, the read-ahead holds at least one shape window.
    const long shape_hold = ShapePassWanted() ? options_.tracker.shape_frames : 0;
    if ((!wanted && static_cast<long>(held_.size()) >= shape_hold) ||
        static_cast<long>(held_.size()) >= options_.read_ahead.max_frames ||
        held_bytes_ >= options_.read_ahead.max_held_mb * kBytesPerMb)
      EndReadAhead();
    return ready_;
  }
  if (!started_) Start();
  Track(frame);
  return ready_;
}

// The stature (given, or chosen from the read-ahead's readings) and the heading hint,
// then the held frames are tracked.
void TrackSession::EndReadAhead() {
  reading_ahead_ = false;
  frames_read_ahead_ = static_cast<long>(held_.size());
  std::vector<FrameInput> held = std::move(held_);
  held_.clear();
  held_bytes_ = 0;
  if (ShapePassWanted() && !held.empty()) ShapePass(held);
  Start();
  for (const FrameInput& frame : held) Track(frame, /*owned=*/true);
}

bool TrackSession::ShapePassWanted() const {
  return options_.shape_pass && !options_.shape && options_.tracker.shape_frames > 0 && observer_->ReadsStature();
}

// The held frames tracked once for the person's shape alone (no rows): the tracking proper
// then starts with it, from the first frame.
void TrackSession::ShapePass(const std::vector<FrameInput>& held) {
  StartTracker();
  for (const FrameInput& frame : held) {
    if (should_stop_ && should_stop_()) return;
    auto start = Clock::now();
    const FrameObservation observation = observer_->Observe(frame, *tracker_);
    timing_.observe += Seconds(start);
    start = Clock::now();
    tracker_->Step(observation, *scorer_);
    timing_.track += Seconds(start);
    if (tracker_->ShapeApplied()) break;
  }
  if (!tracker_->ShapeApplied()) tracker_->EstimateShapeNow(*scorer_, options_.tracker.shape_frames / 2);
  if (!tracker_->ShapeApplied()) {
    LogVerbose(options_.source_name + ": too few frames tracked in the read-ahead for the shape; it is estimated "
               "while tracking");
    return;
  }
  pass_shape_ = ShapePassResult{tracker_->Shape(), tracker_->ShapeWindows(), tracker_->ShapeFramesUsed()};
  if (const auto shape = Shape())
    LogInfo("the person's shape estimated from " + std::to_string(shape->frames_used) + " of the first frames: " +
            DescribeShape(*shape));
}

void TrackSession::Start() {
  StartTracker();
  if (pass_shape_) tracker_->SetEstimatedShape(pass_shape_->shape, pass_shape_->windows, pass_shape_->frames_used);

  TrackStart start;
  start.fps = options_.fps;
  start.stature_mm = stature_ ? stature_->stature_mm : observer_->DrawingStatureMm(*tracker_);
  start.projection = &observer_->Projection();
  start.camera = observer_->RenderCamera();
  for (auto& output : outputs_) output->Begin(start);
}

void TrackSession::StartTracker() {
  started_ = true;
  scorer_.reset();  // (it refers to the observer's scorer, which Start replaces)
  TrackerOptions tracker_options = options_.tracker;
  const ReadAheadCues& cues = observer_->Cues();
  if (observer_->ReadsStature()) {
    if (tracker_options.stature_mm > 0) {
      stature_ = StatureEstimate{};
      stature_->stature_mm = tracker_options.stature_mm;
      stature_->source = StatureSource::Given;
    } else {
      const Tracker unscaled(model_, tracker_options);  // the model's proportions, for the height ratio
      stature_ = EstimateStature(cues.apparent_statures_mm, observer_->ApparentHeightPerStature(unscaled),
                                 tracker_options.default_stature_mm);
    }
    tracker_options.stature_mm = stature_->stature_mm;
  }
  tracker_ = std::make_unique<Tracker>(model_, tracker_options);
  const std::deque<Eigen::Vector2d> track(cues.ground_track.begin(), cues.ground_track.end());
  if (options_.read_ahead.enabled)
    if (const auto heading = HeadingFromTrack(track, options_.read_ahead.heading_min_travel_mm))
      tracker_->SetMotionHeadingHint(*heading, cues.heading_exact);
  if (options_.shape) tracker_->SetShape(*options_.shape);
  observer_->Start(tracker_->StatureMm());
  scorer_ = std::make_unique<TimedScorer>(observer_->Scorer(), timing_);
}

void TrackSession::Track(const FrameInput& frame, bool owned) {
  if (stopped_ || (options_.max_frames > 0 && counts_.frames_in >= options_.max_frames)) return;
  if (should_stop_ && should_stop_()) {
    stopped_ = true;
    return;
  }
  auto start = Clock::now();
  const FrameObservation observation = observer_->Observe(frame, *tracker_);
  timing_.observe += Seconds(start);

  start = Clock::now();
  const TrackerFrame result = tracker_->Step(observation, *scorer_);
  timing_.track += Seconds(start);
  if (result.pose && result.facing_against_motion != facing_against_motion_) {
    facing_against_motion_ = result.facing_against_motion;
    LogInfo("frame " + std::to_string(frame.index) +
            (facing_against_motion_ ? ": the person faces against the direction they move (walks backwards); "
                                      "tracked facing that way, the walk played backward"
                                    : ": the person faces the direction they move again"));
  }
  counts_.facing_against_motion += result.pose && result.facing_against_motion;
  if (result.info.shape_updated) {
    if (const auto shape = Shape())
      LogInfo("frame " + std::to_string(frame.index) + ": the person's shape " +
              (tracker_->ShapeWindows() > 1 ? "refined" : "estimated") + " from " +
              std::to_string(shape->frames_used) + " frames: " + DescribeShape(*shape));
  }
  if (result.info.facing_tested) {
    char text[160];
    std::snprintf(text, sizeof text, "frame %ld: facing evidence %+.4f (> 0: turned around fits better)%s", frame.index,
                  result.info.facing_evidence, result.info.facing_flipped ? ", turned around" : "");
    LogVerbose(text);
  }

  start = Clock::now();
  TrackRow row;
  row.frame = frame.index;
  row.time_s = frame.time_s;
  row.status = result.status;
  row.pose = result.pose;
  if (result.pose) row.fitness = result.confidence;
  ++counts_.frames_in;
  bool draws = false;
  for (const auto& output : outputs_) draws = draws || output->DrawsFrames();
  if (draws) pending_images_.push_back(owned ? frame.image : frame.image.clone());
  if (const auto smoothed = smoother_.Push(row)) Emit(*smoothed);
  timing_.output += Seconds(start);
}

void TrackSession::Emit(const TrackRow& row) {
  ++counts_.rows;
  counts_.ok += row.status == TrackStatus::Ok;
  counts_.lost += row.status == TrackStatus::Lost;
  counts_.no_person += row.status == TrackStatus::NoPerson;
  cv::Mat image;
  if (!pending_images_.empty()) {
    image = pending_images_.front();
    pending_images_.pop_front();
  }
  for (auto& output : outputs_) output->Write(row, image);
  ready_.push_back(row);
}

std::optional<ShapeRecord> TrackSession::Shape() const {
  if (!tracker_) return std::nullopt;
  ShapeRecord record;
  record.shape = tracker_->Shape();
  record.source = tracker_->ShapeGiven() ? ShapeSource::Given
                  : tracker_->ShapeApplied() ? ShapeSource::Estimated
                                             : ShapeSource::Model;
  record.stature_mm = tracker_->StatureMm();
  record.windows = tracker_->ShapeWindows();
  record.frames_used = tracker_->ShapeFramesUsed();
  record.bones_mm = tracker_->PersonBoneLengths();
  return record;
}

std::span<const TrackRow> TrackSession::Finish() {
  ready_.clear();
  if (finished_) return ready_;
  if (reading_ahead_) EndReadAhead();
  if (!started_) Start();
  const auto start = Clock::now();
  for (const TrackRow& row : smoother_.Flush()) Emit(row);
  TrackEnd end;
  if (tracker_ && tracker_->ShapeApplied()) end.bone_lengths = tracker_->PersonBoneLengths();
  for (auto& output : outputs_) output->End(end);
  for (auto& output : outputs_) output->Close();
  timing_.output += Seconds(start);
  finished_ = true;
  return ready_;
}

}  // namespace hdtrack::pipeline
