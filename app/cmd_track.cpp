// hdtrack track: the main job (SPEC section 3). Frames are streamed: decode,
// segment (Horprasert), origin cue, one tracker step weighed through the OSMesa
// silhouette scorer (or 2D landmarks), and the row written and flushed at once.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <filesystem>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include "background_options.h"
#include "walk_camera.h"
#include "command.h"
#include "gait_lab_outputs.h"
#include "hdtrack/core/bvh_export.h"
#include "hdtrack/core/camera.h"
#include "hdtrack/core/error.h"
#include "hdtrack/core/hierarchical_model.h"
#include "hdtrack/core/landmark_scorer.h"
#include "hdtrack/core/log.h"
#include "hdtrack/core/mocap.h"
#include "hdtrack/core/stature.h"
#include "hdtrack/core/track_csv.h"
#include "hdtrack/core/track_smoother.h"
#include "hdtrack/core/tracker.h"
#include "hdtrack/core/video.h"
#include "hdtrack/render/overlay.h"
#include "hdtrack/render/silhouette.h"
#include "hdtrack/segmentation/origin_cue.h"
#include "hdtrack/segmentation/segmenter.h"
#include "interrupt.h"
#include "progress.h"

namespace hdtrack::app {
namespace {

using Clock = std::chrono::steady_clock;

struct TrackArgs {
  std::string video, camera, model, out, overlay, bvh, landmarks, parallel;
  BackgroundArgs background;
  GaitLabArgs gait_lab;  // --trc, --angles, --angles-plot
  WalkCameraArgs walk_camera;
  double stature_mm = 0;
  int particles = 250;
  std::string levels = "all";
  std::uint64_t seed = 1;
  int part_samples = 30;
  int refine_passes = 1;
  int smooth = 2;   // fixed-lag smoothing of the output, frames (0 = off)
  int polish = -1;  // pattern-search iterations; -1: 2 for silhouettes, 20 for landmarks (cheap to weigh)
  std::string score_size = "160x120";
  double colour_weight = 30;  // colour-layout term of the silhouette cost (0 = binary silhouettes only)
  int threads = 2;
  double px_per_mm = 0;
  std::vector<double> origin_px = {0, 0};
  double fps = 0;
  long max_frames = 0;
  bool timing = false;
  std::vector<std::string> tune;  // --tune KEY=VALUE
};

// --tune KEY=VALUE: the tracker's other settings (tracker.h TrackerOptions), for
// experiments; unknown keys and bad values are errors.
void ApplyTuning(const std::vector<std::string>& settings, TrackerOptions& options) {
  for (const std::string& setting : settings) {
    const auto equals = setting.find('=');
    if (equals == std::string::npos) throw Error("--tune: expected KEY=VALUE, got '" + setting + "'");
    const std::string key = setting.substr(0, equals), text = setting.substr(equals + 1);
    double value = 0;
    try {
      size_t used = 0;
      value = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      throw Error("--tune " + key + ": expected a number, got '" + text + "'");
    }
    auto as_int = [&] { return static_cast<int>(std::lround(value)); };
    if (key == "diffusion") options.diffusion = value;
    else if (key == "momentum") options.momentum = value;
    else if (key == "hmm_drift") options.hmm_drift = value != 0;
    else if (key == "start_iterations") options.start_iterations = as_int();
    else if (key == "c_target_ess") { options.fitness_scale = FitnessScale::TargetEss; options.c_target_ess = value; }
    else if (key == "c_spread") { options.fitness_scale = FitnessScale::Spread; options.c_spread = value; }
    else if (key == "c_fixed") { options.fitness_scale = FitnessScale::Fixed; options.c_fixed = value; }
    else if (key == "part_local") options.part_sampling = value != 0 ? PartSampling::AroundEstimate : PartSampling::Cluster;
    else if (key == "part_local_scale") options.part_local_scale = value;
    else if (key == "placement_samples") options.placement_samples = as_int();
    else if (key == "offset_sigma_mm") options.offset_sigma_mm = value;
    else if (key == "height_sigma_mm") options.height_sigma_mm = value;
    else if (key == "start_offset_sigma_mm") options.start_offset_sigma_mm = value;
    else if (key == "heading_sigma_rad") options.heading_sigma_rad = value;
    else if (key == "heading_motion_pull") options.heading_motion_pull = value;
    else if (key == "heading_reseed_rad") options.heading_reseed_rad = value;
    else if (key == "ground_contact") options.ground_contact = value != 0;
    else if (key == "lost_confidence") options.lost_confidence = value;
    else if (key == "lost_frames_to_restart") options.lost_frames_to_restart = as_int();
    else if (key == "recovery_prior_floor") options.recovery_prior_floor = value;
    else if (key == "polish_iterations") options.polish_iterations = as_int();
    else if (key == "polish_step") options.polish_step = value;
    else if (key == "mode_estimate") options.mode_estimate = value != 0;
    else if (key == "mode_kernel_sigmas") options.mode_kernel_sigmas = value;
    else throw Error("--tune: unknown setting '" + key + "' (see core/tracker.h TrackerOptions)");
  }
}

// Where the time goes, for the report at the end.
struct Timing {
  double decode = 0, segment = 0, score = 0, track = 0, output = 0;
  long candidates = 0;
  double Total() const { return decode + segment + track + output; }
};

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// Forwards to a scorer and adds up the time spent in it.
class TimedScorer : public PoseScorer {
 public:
  TimedScorer(PoseScorer& inner, Timing& timing) : inner_(inner), timing_(timing) {}
  void Score(std::span<const Pose> candidates, std::span<double> costs) override {
    const auto start = Clock::now();
    inner_.Score(candidates, costs);
    timing_.score += Seconds(start);
    timing_.candidates += static_cast<long>(candidates.size());
  }

 private:
  PoseScorer& inner_;
  Timing& timing_;
};

cv::Size ParseSize(const std::string& text, const std::string& option) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X') || w < 8 || h < 8)
    throw Error(option + ": expected WIDTHxHEIGHT (e.g. 160x120), got '" + text + "'");
  return {w, h};
}

TrackerOptions TrackerOptionsFrom(const TrackArgs& args) {
  TrackerOptions options;
  options.particles = args.particles;
  options.levels = args.levels == "root" ? TrackLevels::Root : TrackLevels::All;
  options.seed = args.seed;
  options.part_samples = args.part_samples;
  options.refine_passes = args.refine_passes;
  options.polish_iterations = args.polish >= 0 ? args.polish : (args.landmarks.empty() ? 2 : 20);
  options.stature_mm = args.stature_mm;
  ApplyTuning(args.tune, options);
  return options;
}

// What the video tells before tracking starts (read ahead, then the video is read again
// from the start): the walking direction, from the origin cues' ground track over the first
// stretch of frames with a person, and readings of the stature: the blob's apparent stature
// (seg::OriginCue: the height of the box-top ray above the feet on the ground) in every frame
// showing the whole person, wherever they are in the first kReadAheadLimit frames (core/stature.h).
// A stooping walk still reads low: give --stature-mm when it is known.
constexpr int kHeadingFrames = 30;          // frames of the first stretch with a person
constexpr int kStatureReadings = 60;        // whole-person frames wanted for the stature
constexpr long kReadAheadLimit = 600;       // frames read at most before tracking starts
constexpr double kHeadingMinTravelMm = 250;  // ground travel that gives the walking direction

struct ReadAhead {
  std::optional<double> heading;
  std::vector<double> apparent_statures;  // mm, one per whole-person frame
  long frames_read = 0;
};

ReadAhead ReadAheadFrames(const std::string& video_path, seg::Segmenter& segmenter, const Camera& camera,
                          double stature_mm) {
  VideoReader reader(video_path);
  ReadAhead ahead;
  std::deque<Eigen::Vector2d> track;
  bool first_stretch_over = false;
  cv::Mat frame;
  while (reader.FramesRead() < kReadAheadLimit && reader.Read(frame)) {
    const bool heading_done = first_stretch_over || static_cast<int>(track.size()) >= kHeadingFrames;
    const bool stature_done = stature_mm > 0 || static_cast<int>(ahead.apparent_statures.size()) >= kStatureReadings;
    if (heading_done && stature_done) break;
    const seg::SegmentResult& result = segmenter.Segment(frame);
    if (!result.person) {
      first_stretch_over = first_stretch_over || !track.empty();
      continue;
    }
    const auto cue = seg::EstimateOrigin(*result.person, camera, stature_mm > 0 ? stature_mm : kDefaultStatureMm);
    if (!cue) continue;
    if (!heading_done) track.push_back(cue->origin_mm.head<2>());
    if (cue->ground_valid && cue->feet_in_view && cue->head_in_view && std::isfinite(cue->apparent_stature_mm))
      ahead.apparent_statures.push_back(cue->apparent_stature_mm);
  }
  ahead.frames_read = reader.FramesRead();
  segmenter.Reset();
  ahead.heading = HeadingFromTrack(track, kHeadingMinTravelMm);
  return ahead;
}

// The blob's apparent height while walking over the stature: the model's walking
// poses' landmark height per stature (head centre over the lowest foot landmark),
// plus the head sphere's radius above it and the toe cone's below.
double ApparentHeightPerStature(const Tracker& tracker) {
  return tracker.LandmarkHeightPerStature() + kHeadRadiusFraction + render::BodyRatios{}.toe;
}

// The stature to track with: given, estimated from the read-ahead, or (with a warning)
// the default when the video does not show it.
StatureEstimate ChooseStature(const TrackArgs& args, const ReadAhead& ahead, double height_per_stature) {
  if (args.stature_mm > 0)
    return {.stature_mm = args.stature_mm, .source = StatureSource::Given};
  StatureEstimate estimate = EstimateStature(ahead.apparent_statures, height_per_stature, kDefaultStatureMm);
  const std::string mm = std::to_string(static_cast<int>(std::lround(estimate.stature_mm)));
  if (estimate.source == StatureSource::Fallback)
    LogWarning(args.video + ": cannot estimate the stature (" + estimate.why_fallback + " in the first " +
               std::to_string(ahead.frames_read) + " frames); tracking with " + mm +
               " mm: give --stature-mm if it is known");
  else
    LogInfo("stature estimated from " + std::to_string(estimate.frames_used) + " frames (" +
            std::to_string(estimate.frames_rejected) + " rejected): " + mm + " mm (give --stature-mm to set it)");
  return estimate;
}

// What the track was made with, beside the CSV (`track.csv` -> `track.json`).
void WriteTrackInfo(const std::string& csv_path, const StatureEstimate& stature, long frames) {
  std::filesystem::path path(csv_path);
  path.replace_extension(".json");
  nlohmann::json info;
  info["stature_mm"] = std::lround(stature.stature_mm);
  info["stature_source"] = std::string(StatureSourceName(stature.source));
  info["stature_frames_used"] = stature.frames_used;
  info["stature_frames_rejected"] = stature.frames_rejected;
  if (!stature.why_fallback.empty()) info["stature_why_fallback"] = stature.why_fallback;
  info["frames"] = frames;
  const std::string partial = path.string() + ".partial";
  {
    std::ofstream out(partial);
    out << info.dump(2) << "\n";
    if (!out) throw Error(partial + ": cannot write");
  }
  std::filesystem::rename(partial, path);
}

// Overlay (paper figure 10): the frame with the fitted figure tinted and outlined and
// its skeleton, a side view of the 3D skeleton beside it, frame number and status.
class OverlayWriter {
 public:
  OverlayWriter(const std::string& path, double fps, const ImageProjection& projection, const Camera* camera,
                double stature_mm)
      : path_(path), fps_(fps), projection_(projection), stature_mm_(stature_mm) {
    if (camera) renderer_ = std::make_unique<render::SilhouetteRenderer>(*camera, render::BodyShape{stature_mm});
  }
  void Write(const cv::Mat& frame, const TrackRow& row) {
    cv::Mat canvas = frame.clone();
    if (row.pose) {
      if (renderer_) {
        renderer_->Render(*row.pose, mask_);
        render::TintMask(canvas, mask_, cv::Scalar(60, 200, 255), 0.3);
        render::DrawMaskOutline(canvas, mask_, cv::Scalar(0, 220, 255), 1);
      }
      render::DrawSkeleton(canvas, projection_, *row.pose, 2);
    }
    char label[96];
    std::snprintf(label, sizeof label, "frame %ld  %s", row.frame, std::string(TrackStatusName(row.status)).c_str());
    std::string text = label;
    if (row.fitness) {
      std::snprintf(label, sizeof label, "  fitness %.2f", *row.fitness);
      text += label;
    }
    render::DrawLabel(canvas, text);
    const cv::Size panel_size(canvas.rows * 3 / 4, canvas.rows);
    cv::Mat side = row.pose ? render::SideViewPanel(*row.pose, panel_size, stature_mm_)
                            : cv::Mat(panel_size, CV_8UC3, cv::Scalar(40, 40, 40));
    const cv::Mat composed = render::SideBySide(canvas, side);
    if (!writer_) writer_ = std::make_unique<VideoWriter>(path_, fps_, composed.size());
    writer_->Write(composed);
  }
  void Close() {
    if (writer_) writer_->Close();
  }

 private:
  std::string path_;
  double fps_;
  ImageProjection projection_;
  double stature_mm_;
  std::unique_ptr<render::SilhouetteRenderer> renderer_;
  std::unique_ptr<VideoWriter> writer_;
  cv::Mat mask_;
};

// The outputs every mode shares: the CSV (flushed per row), overlay, BVH poses.
// The outputs every mode shares: the CSV (flushed per row), overlay, BVH poses, all fed
// through the fixed-lag smoother (rows, and the frames the overlay draws them on, come
// out `--smooth` frames late).
struct Outputs {
  explicit Outputs(int smooth_lag) : smoother(smooth_lag) {}
  std::unique_ptr<TrackCsvWriter> csv;
  std::unique_ptr<OverlayWriter> overlay;
  TrackSmoother smoother;
  std::deque<cv::Mat> pending_frames;  // overlay frames of the rows the smoother holds
  PoseSequence bvh_poses;  // kept only with --bvh: 432 bytes a frame
  GaitLabOutputs gait_lab;
  bool want_bvh = false;
  long frames_in = 0;  // rows given to Add
  long rows = 0, ok = 0, lost = 0, no_person = 0;  // rows written

  void Add(const TrackRow& row, const cv::Mat* frame) {
    ++frames_in;
    if (overlay) pending_frames.push_back(frame ? frame->clone() : cv::Mat());
    if (const auto ready = smoother.Push(row)) Emit(*ready);
  }
  void Flush() {
    for (const TrackRow& row : smoother.Flush()) Emit(row);
  }

 private:
  void Emit(const TrackRow& row) {
    csv->Write(row);
    ++rows;
    ok += row.status == TrackStatus::Ok;
    lost += row.status == TrackStatus::Lost;
    no_person += row.status == TrackStatus::NoPerson;
    if (overlay) {
      if (!pending_frames.front().empty()) overlay->Write(pending_frames.front(), row);
      pending_frames.pop_front();
    }
    if (want_bvh) bvh_poses.push_back(row.pose ? *row.pose : Pose::Constant(NAN));
    gait_lab.Write(row);
  }
};

TrackRow RowFrom(long frame, double fps, const TrackerFrame& result) {
  TrackRow row;
  row.frame = frame;
  row.time_s = frame / fps;
  row.status = result.status;
  row.pose = result.pose;
  if (result.pose) row.fitness = result.confidence;
  return row;
}

void Report(const TrackArgs& args, const Outputs& outputs, const Timing& timing, double wall_seconds, bool interrupted) {
  const double fps = outputs.rows / std::max(wall_seconds, 1e-9);
  char line[512];
  std::snprintf(line, sizeof line, "%s%ld frames in %.1f s (%.1f fps): %ld ok, %ld lost, %ld no_person -> %s",
                interrupted ? "interrupted: " : "", outputs.rows, wall_seconds, fps, outputs.ok, outputs.lost,
                outputs.no_person, args.out.c_str());
  LogInfo(line);
  if (outputs.rows == 0) return;
  const double per_frame_ms = 1000.0 / outputs.rows;
  std::snprintf(line, sizeof line,
                "time per frame: decode %.2f ms, segmentation %.2f ms, scoring %.2f ms (%.0f candidates, "
                "%.0f / s), rest of the tracker %.2f ms, output %.2f ms",
                timing.decode * per_frame_ms, timing.segment * per_frame_ms, timing.score * per_frame_ms,
                double(timing.candidates) / outputs.rows, timing.candidates / std::max(timing.score, 1e-9),
                (timing.track - timing.score) * per_frame_ms, timing.output * per_frame_ms);
  if (args.timing)
    std::printf("%s\n", line);
  else
    LogVerbose(line);
}

void Finish(const TrackArgs& args, Outputs& outputs, double fps) {
  outputs.Flush();
  outputs.csv->Close();
  if (outputs.overlay) outputs.overlay->Close();
  outputs.gait_lab.Close();
  if (outputs.want_bvh) {
    bool any = false;
    for (const Pose& pose : outputs.bvh_poses) any = any || std::isfinite(pose(0, 0));
    if (any)
      WriteBvh(args.bvh, outputs.bvh_poses, fps);
    else
      LogWarning(args.bvh + " not written: no frame has an estimate");
  }
}

HierarchicalModel LoadTrackingModel(const TrackArgs& args) {
  HierarchicalModel model = LoadModel(args.model);
  if (model.View() != ModelView::ThreeD) {
    const std::string view(ModelViewName(model.View()));
    if (args.landmarks.empty() || args.parallel != view)
      throw Error(args.model + ": a 2D model (" + view + " view) tracks only 2D landmarks in that view: use --landmarks "
                  "FILE --parallel " + view);
  }
  return model;
}

int TrackSilhouettes(const TrackArgs& args) {
  if (args.video.empty() || args.camera.empty())
    throw Error("silhouette tracking needs --video and --camera (or give --landmarks)");
  const Camera camera =
      LoadOrEstimateCamera(args.camera, args.video, args.background, {args.stature_mm, args.walk_camera.hfov_deg});
  const HierarchicalModel model = LoadTrackingModel(args);
  const cv::Size score_size = ParseSize(args.score_size, "--score-size");

  seg::Segmenter segmenter =
      MakeSegmenterFrom(args.background, args.video, SegmenterOptionsFrom(args.background));
  const ReadAhead ahead = ReadAheadFrames(args.video, segmenter, camera, args.stature_mm);
  const StatureEstimate stature_estimate =
      ChooseStature(args, ahead, ApparentHeightPerStature(Tracker(model, TrackerOptionsFrom(args))));
  const double stature = stature_estimate.stature_mm;
  VideoReader video(args.video);
  if (video.Width() != camera.width || video.Height() != camera.height)
    throw Error(args.video + ": frames are " + std::to_string(video.Width()) + "x" + std::to_string(video.Height()) +
                " but " + args.camera + " is calibrated for " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height));
  const double fps = args.fps > 0 ? args.fps : (video.Fps() > 0 ? video.Fps() : 30.0);

  render::SilhouetteScorer silhouettes(camera, render::BodyShape{stature}, score_size.width, score_size.height,
                                       {.threads = args.threads, .colour_weight = args.colour_weight});
  Timing timing;
  TimedScorer scorer(silhouettes, timing);
  TrackerOptions options = TrackerOptionsFrom(args);
  options.stature_mm = stature;
  Tracker tracker(model, options);
  if (ahead.heading) tracker.SetMotionHeadingHint(*ahead.heading);

  Outputs outputs(args.smooth);
  outputs.csv = std::make_unique<TrackCsvWriter>(args.out);
  if (!args.overlay.empty())
    outputs.overlay = std::make_unique<OverlayWriter>(args.overlay, fps, ImageProjection::Perspective(camera), &camera,
                                                      stature);
  outputs.want_bvh = !args.bvh.empty();
  outputs.gait_lab.Open(args.gait_lab, fps);

  InterruptGuard guard;
  Progress progress("track", args.max_frames > 0 ? std::min(args.max_frames, video.FrameCountHint())
                                                 : video.FrameCountHint());
  const auto start = Clock::now();
  cv::Mat frame;
  while (!Interrupted() && (args.max_frames <= 0 || outputs.frames_in < args.max_frames)) {
    auto t = Clock::now();
    if (!video.Read(frame)) break;
    timing.decode += Seconds(t);
    const long index = video.FramesRead() - 1;

    t = Clock::now();
    const seg::SegmentResult& segmented = segmenter.Segment(frame);
    FrameObservation observation;
    observation.person = segmented.person.has_value();
    if (observation.person) {
      if (const auto cue = seg::EstimateOrigin(*segmented.person, camera, stature)) {
        observation.origin_mm = cue->origin_mm;
        if (std::isfinite(cue->apparent_stature_mm)) observation.stature_mm = cue->apparent_stature_mm;
      }
      silhouettes.SetForeground(segmented.foreground);
      silhouettes.SetColour(frame);  // (nothing but the checks with --colour-weight 0)
      observation.cost_scale = std::max(1, cv::countNonZero(silhouettes.ScoringForeground()));
    }
    timing.segment += Seconds(t);

    t = Clock::now();
    const TrackerFrame result = tracker.Step(observation, scorer);
    timing.track += Seconds(t);

    t = Clock::now();
    outputs.Add(RowFrom(index, fps, result), &frame);
    timing.output += Seconds(t);
    progress.Update(outputs.frames_in);
  }
  const bool interrupted = Interrupted();
  if (!interrupted && video.EndedEarly())
    LogWarning(args.video + ": the stream ended at frame " + std::to_string(video.FramesRead()) +
               ", before the " + std::to_string(video.FrameCountHint()) + " frames its container announces (truncated?)");
  progress.Finish();
  const auto t = Clock::now();
  Finish(args, outputs, fps);
  WriteTrackInfo(args.out, stature_estimate, outputs.rows);
  timing.output += Seconds(t);
  Report(args, outputs, timing, Seconds(start), interrupted);
  return interrupted ? kInterruptedExit : 0;
}

ImageProjection LandmarkProjection(const TrackArgs& args, std::optional<Camera>& camera) {
  if (!args.parallel.empty()) {
    const auto view = ParallelViewFromName(args.parallel);
    if (!view) throw Error("--parallel: expected side or front, got '" + args.parallel + "'");
    if (!(args.px_per_mm > 0)) throw Error("--parallel needs --px-per-mm (the view's scale, pixels per millimetre)");
    return ImageProjection::Parallel(*view, args.px_per_mm, Eigen::Vector2d(args.origin_px[0], args.origin_px[1]));
  }
  if (args.camera.empty()) throw Error("--landmarks needs --camera (perspective) or --parallel side|front");
  camera = LoadCamera(args.camera);
  return ImageProjection::Perspective(*camera);
}

int TrackLandmarkFile(const TrackArgs& args) {
  std::optional<Camera> camera;
  const ImageProjection projection = LandmarkProjection(args, camera);
  const HierarchicalModel model = LoadTrackingModel(args);
  if (args.stature_mm <= 0 && !projection.IsParallel())
    throw Error("--landmarks with a perspective camera needs --stature-mm");
  const std::vector<LandmarkRow> rows = ReadLandmarksCsv(args.landmarks);
  if (rows.empty()) throw Error(args.landmarks + ": no landmark rows");
  std::unique_ptr<VideoReader> video;
  if (!args.video.empty()) video = std::make_unique<VideoReader>(args.video);
  const double fps = args.fps > 0 ? args.fps : (video && video->Fps() > 0 ? video->Fps() : 30.0);

  LandmarkScorer landmarks(projection);
  Timing timing;
  TimedScorer scorer(landmarks, timing);
  Tracker tracker(model, TrackerOptionsFrom(args));
  {  // The walking direction from the first rows' origin cues (the file is read already).
    std::deque<Eigen::Vector2d> track;
    for (size_t i = 0; i < rows.size() && i < 30; ++i)
      if (const auto origin = OriginFromLandmarks(rows[i].uv, projection, tracker.StatureMm()))
        track.push_back(origin->head<2>());
    if (const auto heading = HeadingFromTrack(track, 250)) tracker.SetMotionHeadingHint(*heading, !projection.IsParallel());
  }
  Outputs outputs(args.smooth);
  outputs.csv = std::make_unique<TrackCsvWriter>(args.out);
  outputs.want_bvh = !args.bvh.empty();
  outputs.gait_lab.Open(args.gait_lab, fps);
  const double overlay_stature = args.stature_mm > 0 ? args.stature_mm : tracker.ModelStatureMm();
  if (!args.overlay.empty())
    outputs.overlay = std::make_unique<OverlayWriter>(args.overlay, fps, projection, camera ? &*camera : nullptr,
                                                      overlay_stature);
  // Without a video the overlay is drawn on a plain canvas of the camera's size (or 640x480).
  const cv::Size canvas_size = camera ? cv::Size(camera->width, camera->height) : cv::Size(640, 480);
  cv::Mat canvas(canvas_size, CV_8UC3, cv::Scalar(30, 30, 30)), frame;

  InterruptGuard guard;
  Progress progress("track", static_cast<long>(rows.size()));
  const auto start = Clock::now();
  for (const LandmarkRow& row : rows) {
    if (Interrupted() || (args.max_frames > 0 && outputs.frames_in >= args.max_frames)) break;
    const cv::Mat* background = &canvas;
    if (video && outputs.overlay) {
      // The video frame of this landmark row (rows may skip frames).
      while (video->FramesRead() <= row.frame && video->Read(frame)) {
      }
      if (video->FramesRead() == row.frame + 1) background = &frame;
    }
    auto t = Clock::now();
    landmarks.SetLandmarks(row.uv);
    FrameObservation observation = LandmarkObservation(landmarks, row.uv, tracker.StatureMm());
    if (projection.IsParallel() && observation.person) {
      // Stature in a parallel view: the landmarks' height in mm over the model's ratio.
      observation.stature_mm = landmarks.FigureHeightPx() / projection.PxPerMm() / tracker.LandmarkHeightPerStature();
    }
    const TrackerFrame result = tracker.Step(observation, scorer);
    timing.track += Seconds(t);
    t = Clock::now();
    outputs.Add(RowFrom(row.frame, fps, result), background);
    timing.output += Seconds(t);
    progress.Update(outputs.frames_in);
  }
  const bool interrupted = Interrupted();
  progress.Finish();
  Finish(args, outputs, fps);
  Report(args, outputs, timing, Seconds(start), interrupted);
  return interrupted ? kInterruptedExit : 0;
}

int RunTrack(const TrackArgs& args) {
  if (args.particles < 2) throw Error("--particles: expected at least 2, got " + std::to_string(args.particles));
  if (args.origin_px.size() != 2) throw Error("--origin-px: expected two numbers U,V");
  return args.landmarks.empty() ? TrackSilhouettes(args) : TrackLandmarkFile(args);
}

}  // namespace

Command RegisterTrack(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cli = app.add_subcommand(
      "track", "Track a walking person in 3D from one calibrated camera: silhouettes (background subtraction) or 2D "
               "landmarks, condensation with the model's HMM and hierarchical refinement; writes track.csv row by row");
  cli->add_option("--video", args->video, "Input video (streamed)")->check(CLI::ExistingFile);
  cli->add_option("--camera", args->camera,
                  "camera.yml (hdtrack calibrate, or synth --camera-out), or auto: estimated from the walk first "
                  "(as calibrate --from-video; with --hfov)")
      ->check(CLI::ExistingFile | CLI::IsMember({"auto"}));
  AddWalkCameraOptions(cli, args->walk_camera, false);
  cli->add_option("--model", args->model, "model.hdm (hdtrack train)")->required()->check(CLI::ExistingFile);
  AddBackgroundOptions(cli, args->background);
  cli->add_option("--stature-mm", args->stature_mm, "The person's stature (default: estimated from the first frames)")
      ->check(CLI::Range(1000.0, 2300.0));
  cli->add_option("--particles", args->particles, "Samples per frame in the root eigenspace (paper: about 250)")
      ->capture_default_str();
  cli->add_option("--levels", args->levels, "all: root then part refinement; root: the root eigenspace only")
      ->check(CLI::IsMember({"all", "root"}))
      ->capture_default_str();
  cli->add_option("--seed", args->seed, "Random seed (the same seed gives the same track)")->capture_default_str();
  cli->add_option("--part-samples", args->part_samples, "Samples per body part in each refinement pass")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli->add_option("--refine-passes", args->refine_passes, "Refinement passes over the parts (paper: 1)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--polish", args->polish,
                  "Pattern-search iterations on the placement and each part after the refinement (default 2 for "
                  "silhouettes, 20 for landmarks)")
      ->check(CLI::Range(0, 100));
  cli->add_option("--smooth", args->smooth,
                  "Smooth the output over this many frames either side (binomial weights; rows come out as many "
                  "frames late; 0 = the raw per-frame estimates)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10));
  cli->add_option("--score-size", args->score_size, "Resolution silhouettes are compared at")->capture_default_str();
  cli->add_option("--colour-weight", args->colour_weight,
                  "Weight of the colour-layout term: each rendered body part should cover pixels of one colour "
                  "(chromaticity scatter per part, in pixels; 0 = binary silhouettes only)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--threads", args->threads, "Scoring threads (one OSMesa context each)")->capture_default_str();
  cli->add_option("--landmarks", args->landmarks, "Track 2D landmarks (frame,<joint>_u,<joint>_v,...) instead of "
                                                  "silhouettes; --video is then optional (overlay background)")
      ->check(CLI::ExistingFile);
  cli->add_option("--parallel", args->parallel, "With --landmarks: a parallel side|front view instead of the camera")
      ->check(CLI::IsMember({"side", "front"}));
  cli->add_option("--px-per-mm", args->px_per_mm, "With --parallel: the view's scale");
  cli->add_option("--origin-px", args->origin_px, "With --parallel: pixel of the world origin, U V")
      ->expected(2)
      ->delimiter(',');
  cli->add_option("--fps", args->fps, "Frame rate for time_s and the outputs (default: the video's, else 30)");
  cli->add_option("--max-frames", args->max_frames, "Stop after this many frames (0 = all)");
  cli->add_option("--out", args->out, "track.csv (SPEC section 4), flushed row by row")->required();
  cli->add_option("--overlay", args->overlay, "Overlay video: fitted figure and skeleton, side view beside it");
  cli->add_option("--bvh", args->bvh, "BVH export of the tracked motion (loads in Blender)");
  AddGaitLabOptions(cli, args->gait_lab);
  cli->add_option("--tune", args->tune, "Other tracker settings, KEY=VALUE (core/tracker.h), repeatable");
  cli->add_flag("--timing", args->timing, "Print where the time goes (also with --verbose)");
  return {cli, [args] { return RunTrack(*args); }};
}

}  // namespace hdtrack::app
