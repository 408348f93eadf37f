#include "hdtrack/pipeline/frame_observer.h"

#include <cmath>
#include <sstream>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/util/options_check.h"
#include "hdtrack/render/body_model.h"
#include "hdtrack/render/silhouette.h"
#include "hdtrack/segmentation/origin_cue.h"

namespace hdtrack::pipeline {

// The smallest scoring resolution that still shows a limb.
constexpr int kMinScoreSide = 8;
// Beyond this a chord cuts visibly into a limb a few pixels wide.
constexpr double kMaxChordTolerancePx = 2;

bool SilhouetteOptions::IsValid(std::string* why) const {
  OptionsCheck check("SilhouetteOptions", why);
  return check.That(score_size.width >= kMinScoreSide && score_size.height >= kMinScoreSide, "score_size",
                    "must be at least 8x8 pixels", std::to_string(score_size.width) + "x" + std::to_string(score_size.height)) &&
         check.That(root_score_size.area() == 0 ||
                        (root_score_size.width >= kMinScoreSide && root_score_size.height >= kMinScoreSide),
                    "root_score_size", "must be 0x0 (= score_size) or at least 8x8 pixels",
                    std::to_string(root_score_size.width) + "x" + std::to_string(root_score_size.height)) &&
         check.That(threads >= 0, "threads", "must be >= 0 (0 = one per hardware thread)", threads) &&
         check.That(std::isfinite(colour_weight) && colour_weight >= 0, "colour_weight", "must be finite and >= 0",
                    colour_weight) &&
         check.That(std::isfinite(chord_tolerance_px) && chord_tolerance_px > 0 && chord_tolerance_px <= kMaxChordTolerancePx,
                    "chord_tolerance_px", "must be in (0, 2] scoring pixels", chord_tolerance_px);
}

SilhouetteObserver::SilhouetteObserver(const Camera& camera, seg::Segmenter segmenter, const SilhouetteOptions& options)
    : camera_(camera), projection_(ImageProjection::Perspective(camera)), segmenter_(std::move(segmenter)),
      options_(options) {
  CheckOptions(options_);
}

class SilhouetteObserver::CoarseToFine : public PoseScorer {
 public:
  CoarseToFine(PoseScorer& fine, PoseScorer& root) : fine_(fine), root_(root) {}
  void Score(std::span<const Pose> candidates, std::span<double> costs) override { fine_.Score(candidates, costs); }
  PoseScorer& RootScorer() override { return root_; }
  bool ScoresShape() const override { return fine_.ScoresShape(); }
  void SetWidthScales(const WidthScales& widths) override {
    fine_.SetWidthScales(widths);
    root_.SetWidthScales(widths);
  }
  void KeepObservation(int slot) override { fine_.KeepObservation(slot); }
  void ScoreKept(int slot, std::span<const Pose> candidates, std::span<const WidthScales> widths,
                 std::span<double> costs) override {
    fine_.ScoreKept(slot, candidates, widths, costs);
  }

 private:
  PoseScorer& fine_;
  PoseScorer& root_;
};

SilhouetteObserver::~SilhouetteObserver() = default;

void SilhouetteObserver::CheckSize(const FrameInput& frame) const {
  if (frame.image.cols == camera_.width && frame.image.rows == camera_.height && frame.image.type() == CV_8UC3) return;
  std::ostringstream message;
  message << "frame " << frame.index << ": expected a BGR image of " << camera_.width << "x" << camera_.height
          << " (the camera's size), got " << frame.image.cols << "x" << frame.image.rows << " with "
          << frame.image.channels() << " channels";
  throw Error(message.str());
}

// Heading from the origin cues of the first stretch of frames with a person; stature
// readings from every frame showing the whole person on the ground.
bool SilhouetteObserver::ReadAhead(const FrameInput& frame, double cue_stature_mm, int heading_frames,
                                   int stature_readings) {
  const bool heading_done = first_stretch_over_ || static_cast<int>(cues_.ground_track.size()) >= heading_frames;
  const bool stature_done = static_cast<int>(cues_.apparent_statures_mm.size()) >= stature_readings;
  if (heading_done && stature_done) return false;
  CheckSize(frame);
  const seg::SegmentResult& result = segmenter_.Segment(frame.image);
  if (!result.person) {
    first_stretch_over_ = first_stretch_over_ || !cues_.ground_track.empty();
    return true;
  }
  const auto cue = seg::EstimateOrigin(*result.person, camera_, cue_stature_mm);
  if (!cue) return true;
  if (!heading_done) cues_.ground_track.push_back(cue->origin_mm.head<2>());
  if (cue->ground_valid && cue->feet_in_view && cue->head_in_view && std::isfinite(cue->apparent_stature_mm))
    cues_.apparent_statures_mm.push_back(cue->apparent_stature_mm);
  return true;
}

// The blob's apparent height while walking over the stature: the model's walking
// poses' landmark height per stature (head centre over the lowest foot landmark),
// plus the head sphere's radius above it and the toe cone's below.
double SilhouetteObserver::ApparentHeightPerStature(const Tracker& tracker) const {
  return tracker.LandmarkHeightPerStature() + kHeadRadiusFraction + render::BodyRatios{}.toe;
}

void SilhouetteObserver::Start(double stature_mm) {
  segmenter_.Reset();  // the read-ahead's blob is not the first tracked frame's previous one
  const render::BodyShape shape{.stature_mm = stature_mm, .ratios = {}};
  const render::SilhouetteScorer::Options scorer_options{
      .threads = options_.threads, .tolerance_px = options_.chord_tolerance_px, .colour_weight = options_.colour_weight};
  coarse_to_fine_.reset();
  root_scorer_.reset();
  scorer_ = std::make_unique<render::SilhouetteScorer>(camera_, shape, options_.score_size.width,
                                                       options_.score_size.height, scorer_options);
  if (options_.root_score_size.area() > 0 && options_.root_score_size != options_.score_size) {
    root_scorer_ = std::make_unique<render::SilhouetteScorer>(camera_, shape, options_.root_score_size.width,
                                                              options_.root_score_size.height, scorer_options);
    coarse_to_fine_ = std::make_unique<CoarseToFine>(*scorer_, *root_scorer_);
  }
}

FrameObservation SilhouetteObserver::Observe(const FrameInput& frame, const Tracker& tracker) {
  if (!scorer_) throw Error("SilhouetteObserver: Observe before Start");
  CheckSize(frame);
  const seg::SegmentResult& segmented = segmenter_.Segment(frame.image);
  FrameObservation observation;
  observation.person = segmented.person.has_value();
  if (!observation.person) return observation;
  if (const auto cue = seg::EstimateOrigin(*segmented.person, camera_, tracker.StatureMm())) {
    observation.origin_mm = cue->origin_mm;
    if (std::isfinite(cue->apparent_stature_mm)) observation.stature_mm = cue->apparent_stature_mm;
  }
  scorer_->SetForeground(segmented.foreground, segmented.uncertain);
  scorer_->SetColour(frame.image);  // (nothing but the checks with colour_weight 0)
  if (root_scorer_) {
    root_scorer_->SetForeground(segmented.foreground, segmented.uncertain);
    root_scorer_->SetColour(frame.image);
  }
  observation.cost_scale = std::max(1, cv::countNonZero(scorer_->ScoringForeground()));
  return observation;
}

PoseScorer& SilhouetteObserver::Scorer() {
  if (!scorer_) throw Error("SilhouetteObserver: Scorer before Start");
  if (coarse_to_fine_) return *coarse_to_fine_;
  return *scorer_;
}

double SilhouetteObserver::ScoringCpuSeconds() const {
  return (scorer_ ? scorer_->WorkerCpuSeconds() : 0) + (root_scorer_ ? root_scorer_->WorkerCpuSeconds() : 0);
}

LandmarkObserver::LandmarkObserver(const ImageProjection& projection) : projection_(projection), scorer_(projection) {
  cues_.heading_exact = !projection_.IsParallel();
}

namespace {
const Landmarks2d& LandmarksOf(const FrameInput& frame) {
  if (!frame.landmarks) throw Error("frame " + std::to_string(frame.index) + ": expected 2D landmarks, got none");
  return *frame.landmarks;
}
}  // namespace

// Heading from the origin cues of the first rows (the landmarks need no segmentation).
bool LandmarkObserver::ReadAhead(const FrameInput& frame, double cue_stature_mm, int heading_frames, int) {
  if (rows_seen_ >= heading_frames) return false;
  ++rows_seen_;
  if (const auto origin = OriginFromLandmarks(LandmarksOf(frame), projection_, cue_stature_mm))
    cues_.ground_track.push_back(origin->head<2>());
  return true;
}

FrameObservation LandmarkObserver::Observe(const FrameInput& frame, const Tracker& tracker) {
  const Landmarks2d& landmarks = LandmarksOf(frame);
  scorer_.SetLandmarks(landmarks);
  FrameObservation observation = LandmarkObservation(scorer_, landmarks, tracker.StatureMm());
  if (projection_.IsParallel() && observation.person) {
    // Stature in a parallel view: the landmarks' height in mm over the model's ratio.
    observation.stature_mm = scorer_.FigureHeightPx() / projection_.PxPerMm() / tracker.LandmarkHeightPerStature();
  }
  return observation;
}

double LandmarkObserver::DrawingStatureMm(const Tracker& tracker) const {
  return tracker.Options().stature_mm > 0 ? tracker.Options().stature_mm : tracker.ModelStatureMm();
}

}  // namespace hdtrack::pipeline
