// hdtrack track: the main job (SPEC section 3). Binds the command line to the tracking
// pipeline (app/pipeline, hdtrack/pipeline/track_session.h): the camera, model and
// background are loaded here, the video is read once, frame by frame, into a TrackSession
// (silhouettes or 2D landmarks), which tracks and writes the outputs.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>

#include "background_options.h"
#include "command.h"
#include "gait_lab_outputs.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/util/options_check.h"
#include "hdtrack/core/body/stature.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/tracking/tracker_option_table.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/pipeline/shape_file.h"
#include "hdtrack/pipeline/track_session.h"
#include "interrupt.h"
#include "progress.h"
#include "walk_camera.h"

namespace hdtrack::app {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

// Frame rate of the outputs when neither --fps nor the video gives one.
constexpr double kDefaultFps = 30;
// Pattern-search iterations after the refinement with landmarks (cheap to weigh; silhouettes
// keep TrackerOptions' default).
constexpr int kLandmarkPolishIterations = 20;
// The overlay's plain canvas with landmarks and neither a video nor a camera.
const cv::Size kLandmarkCanvasSize(640, 480);
const cv::Scalar kLandmarkCanvasColour(30, 30, 30);
// Upper bound of --polish (each iteration weighs every part again).
constexpr int kMaxPolishIterations = 100;
// Upper bound of --particles (a typo's 10^6 would take minutes a frame).
constexpr int kMaxParticles = 100000;

// The options of `hdtrack track`: paths and view settings here, everything the pipeline
// takes in its own options structs (their defaults are the command's).
struct TrackArgs {
  std::string video, camera, model, out, overlay, bvh, landmarks, parallel;
  std::string camera_out;  // the camera tracked with (the estimate, with --camera auto)
  std::string shape, shape_out;  // --shape FILE (reused), --shape-out FILE (default beside --out)
  BackgroundArgs background;
  GaitLabArgs gait_lab;  // --trc, --angles, --angles-plot
  WalkCameraArgs walk_camera;
  pipeline::SessionOptions session;
  pipeline::SilhouetteOptions silhouettes;
  std::string score_size;  // WIDTHxHEIGHT; empty: SilhouetteOptions' default
  std::string root_score_size;  // WIDTHxHEIGHT, or "same"; empty: SilhouetteOptions' default
  std::optional<int> polish;  // default: TrackerOptions' for silhouettes, kLandmarkPolishIterations for landmarks
  double px_per_mm = 0;
  std::vector<double> origin_px = {0, 0};
  double fps = 0;  // 0: the video's, else kDefaultFps
  bool timing = false;
  std::vector<std::string> tune;  // --tune KEY=VALUE
};

// --tune KEY=VALUE: any TrackerOptions field by name (core/tracking/tracker_option_table.h).
void ApplyTuning(const std::vector<std::string>& settings, TrackerOptions& options) {
  for (const std::string& setting : settings) {
    const auto equals = setting.find('=');
    if (equals == std::string::npos) throw Error("--tune: expected KEY=VALUE, got '" + setting + "'");
    try {
      SetTrackerOption(options, setting.substr(0, equals), setting.substr(equals + 1));
    } catch (const Error& e) {
      throw Error("--tune " + setting + ": " + e.what());
    }
  }
}

cv::Size ParseSize(const std::string& text, const std::string& option) {
  int w = 0, h = 0;
  char x = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &w, &x, &h) != 3 || (x != 'x' && x != 'X'))
    throw Error(option + ": expected WIDTHxHEIGHT (e.g. 160x120), got '" + text + "'");
  return {w, h};
}

// The pipeline's options from the command line, checked (errors name the field).
pipeline::SessionOptions SessionOptionsFrom(const TrackArgs& args, double fps, const std::string& source) {
  pipeline::SessionOptions options = args.session;
  options.fps = fps;
  options.source_name = source;
  if (!args.landmarks.empty()) options.tracker.polish_iterations = kLandmarkPolishIterations;
  if (args.polish) options.tracker.polish_iterations = *args.polish;
  ApplyTuning(args.tune, options.tracker);
  if (!args.shape.empty()) options.shape = pipeline::ReadShapeJson(args.shape);
  options.Check();
  return options;
}

void AddOutputs(const TrackArgs& args, pipeline::TrackSession& session) {
  session.AddOutput(std::make_unique<pipeline::CsvOutput>(args.out));
  if (!args.overlay.empty()) session.AddOutput(std::make_unique<pipeline::OverlayOutput>(args.overlay));
  if (!args.bvh.empty()) session.AddOutput(std::make_unique<pipeline::BvhOutput>(args.bvh));
  AddGaitLabOutputs(args.gait_lab, session);
}

void LogStature(const TrackArgs& args, const StatureEstimate& estimate, long frames_read) {
  const std::string mm = std::to_string(static_cast<int>(std::lround(estimate.stature_mm)));
  if (estimate.source == StatureSource::Given) return;
  if (estimate.source == StatureSource::Fallback)
    LogWarning(args.video + ": cannot estimate the stature (" + estimate.why_fallback + " in the first " +
               std::to_string(frames_read) + " frames); tracking with " + mm + " mm: give --stature-mm if it is known");
  else
    LogInfo("stature estimated from " + std::to_string(estimate.frames_used) + " frames (" +
            std::to_string(estimate.frames_rejected) + " rejected): " + mm + " mm (give --stature-mm to set it)");
}

void Report(const TrackArgs& args, const pipeline::TrackSession& session, double decode_seconds, double wall_seconds,
            bool interrupted) {
  const pipeline::SessionCounts& counts = session.Counts();
  const pipeline::SessionTiming& timing = session.Timing();
  char line[512];
  std::snprintf(line, sizeof line, "%s%ld frames in %.1f s (%.1f fps): %ld ok, %ld lost, %ld no_person -> %s",
                interrupted ? "interrupted: " : "", counts.rows, wall_seconds, counts.rows / std::max(wall_seconds, 1e-9),
                counts.ok, counts.lost, counts.no_person, args.out.c_str());
  LogInfo(line);
  if (counts.facing_against_motion > 0)
    LogInfo(std::to_string(counts.facing_against_motion) +
            " frames tracked facing against the direction of motion (walking backwards)");
  if (counts.rows == 0) return;
  const double per_frame_ms = 1000.0 / counts.rows;
  std::snprintf(line, sizeof line,
                "time per frame: decode %.2f ms, segmentation %.2f ms, scoring %.2f ms (%.0f candidates, "
                "%.0f / s; workers' CPU %.2f ms), rest of the tracker %.2f ms, output %.2f ms",
                decode_seconds * per_frame_ms, timing.observe * per_frame_ms, timing.score * per_frame_ms,
                double(timing.candidates) / counts.rows, timing.candidates / std::max(timing.score, 1e-9),
                session.ScoringCpuSeconds() * per_frame_ms,
                (timing.track - timing.score) * per_frame_ms, timing.output * per_frame_ms);
  if (args.timing)
    std::printf("%s\n", line);
  else
    LogVerbose(line);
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
  const double given_stature = args.session.tracker.stature_mm;
  seg::BackgroundEstimate background_estimate;  // with --camera auto --background auto: estimated once
  const Camera camera = LoadOrEstimateCamera(args.camera, args.video, args.background,
                                             {given_stature, args.walk_camera.hfov_deg}, &background_estimate);
  if (!args.camera_out.empty()) {
    SaveCamera(camera, args.camera_out);
    LogInfo("camera written to " + args.camera_out);
  }
  const HierarchicalModel model = LoadTrackingModel(args);
  pipeline::SilhouetteOptions silhouettes = args.silhouettes;
  if (!args.score_size.empty()) silhouettes.score_size = ParseSize(args.score_size, "--score-size");
  if (args.root_score_size == "same")
    silhouettes.root_score_size = cv::Size(0, 0);
  else if (!args.root_score_size.empty())
    silhouettes.root_score_size = ParseSize(args.root_score_size, "--root-score-size");
  CheckOptions(silhouettes);
  seg::Segmenter segmenter =
      MakeSegmenterFrom(args.background, args.video, SegmenterOptionsFrom(args.background), &background_estimate);

  VideoReader video(args.video);  // the tracking pass: each frame decoded once, read ahead and tracked
  if (video.Width() != camera.width || video.Height() != camera.height)
    throw Error(args.video + ": frames are " + std::to_string(video.Width()) + "x" + std::to_string(video.Height()) +
                " but " + args.camera + " is calibrated for " + std::to_string(camera.width) + "x" +
                std::to_string(camera.height));
  const double fps = args.fps > 0 ? args.fps : (video.Fps() > 0 ? video.Fps() : kDefaultFps);
  pipeline::TrackSession session(model,
                                 std::make_unique<pipeline::SilhouetteObserver>(camera, std::move(segmenter), silhouettes),
                                 SessionOptionsFrom(args, fps, args.video));
  AddOutputs(args, session);

  InterruptGuard guard;
  session.SetStopCheck(Interrupted);
  const long max_frames = args.session.max_frames;
  Progress progress("track", max_frames > 0 ? std::min(max_frames, video.FrameCountHint()) : video.FrameCountHint());
  const auto start = Clock::now();
  double decode_seconds = 0;
  bool stature_logged = false;
  cv::Mat frame;
  while (!Interrupted() && session.WantsFrames()) {
    const auto t = Clock::now();
    if (!video.Read(frame)) break;
    decode_seconds += Seconds(t);
    const long index = video.FramesRead() - 1;
    session.Push(pipeline::FrameInput{.index = index, .time_s = static_cast<double>(index) / fps, .image = frame,
                                      .landmarks = std::nullopt});
    if (!stature_logged && session.Stature()) {
      LogStature(args, *session.Stature(), session.FramesReadAhead());
      stature_logged = true;
    }
    progress.Update(session.Counts().frames_in);
  }
  const bool interrupted = Interrupted();
  if (!interrupted && video.EndedEarly())
    LogWarning(args.video + ": the stream ended at frame " + std::to_string(video.FramesRead()) +
               ", before the " + std::to_string(video.FrameCountHint()) + " frames its container announces (truncated?)");
  progress.Finish();
  session.Finish();
  if (!stature_logged && session.Stature()) LogStature(args, *session.Stature(), session.FramesReadAhead());
  pipeline::WriteTrackInfo(args.out, *session.Stature(), session.Counts().rows,
                           session.Counts().facing_against_motion);
  if (const auto shape = session.Shape()) {
    const std::string path = args.shape_out.empty() ? pipeline::ShapePathBeside(args.out) : args.shape_out;
    pipeline::WriteShapeJson(path, *shape);
    const char* source = shape->source == pipeline::ShapeSource::Estimated ? "estimated"
                         : shape->source == pipeline::ShapeSource::Given   ? "given"
                                                                           : "the model's (not estimated)";
    LogInfo(std::string("shape ") + source + ": " + pipeline::DescribeShape(*shape) + " -> " + path);
  }
  Report(args, session, decode_seconds, Seconds(start), interrupted);
  return interrupted ? kInterruptedExit : 0;
}

ImageProjection LandmarkProjection(const TrackArgs& args) {
  if (!args.parallel.empty()) {
    const auto view = ParallelViewFromName(args.parallel);
    if (!view) throw Error("--parallel: expected side or front, got '" + args.parallel + "'");
    if (!(args.px_per_mm > 0)) throw Error("--parallel needs --px-per-mm (the view's scale, pixels per millimetre)");
    return ImageProjection::Parallel(*view, args.px_per_mm, Eigen::Vector2d(args.origin_px[0], args.origin_px[1]));
  }
  if (args.camera.empty()) throw Error("--landmarks needs --camera (perspective) or --parallel side|front");
  return ImageProjection::Perspective(LoadCamera(args.camera));
}

int TrackLandmarkFile(const TrackArgs& args) {
  const ImageProjection projection = LandmarkProjection(args);
  const HierarchicalModel model = LoadTrackingModel(args);
  if (args.session.tracker.stature_mm <= 0 && !projection.IsParallel())
    throw Error("--landmarks with a perspective camera needs --stature-mm");
  const std::vector<LandmarkRow> rows = ReadLandmarksCsv(args.landmarks);
  if (rows.empty()) throw Error(args.landmarks + ": no landmark rows");
  std::unique_ptr<VideoReader> video;  // only the overlay's background
  if (!args.video.empty()) video = std::make_unique<VideoReader>(args.video);
  const double fps = args.fps > 0 ? args.fps : (video && video->Fps() > 0 ? video->Fps() : kDefaultFps);
  pipeline::TrackSession session(model, std::make_unique<pipeline::LandmarkObserver>(projection),
                                 SessionOptionsFrom(args, fps, args.landmarks));
  AddOutputs(args, session);
  // Without a video the overlay is drawn on a plain canvas of the camera's size.
  const Camera* camera = projection.PerspectiveCamera();
  const cv::Mat canvas(camera ? cv::Size(camera->width, camera->height) : kLandmarkCanvasSize, CV_8UC3,
                       kLandmarkCanvasColour);
  cv::Mat frame;

  InterruptGuard guard;
  session.SetStopCheck(Interrupted);
  Progress progress("track", static_cast<long>(rows.size()));
  const auto start = Clock::now();
  for (const LandmarkRow& row : rows) {
    if (Interrupted() || !session.WantsFrames()) break;
    cv::Mat background;
    if (!args.overlay.empty()) {
      background = canvas;
      if (video) {
        // The video frame of this landmark row (rows may skip frames).
        while (video->FramesRead() <= row.frame && video->Read(frame)) {
        }
        if (video->FramesRead() == row.frame + 1) background = frame;
      }
    }
    session.Push({.index = row.frame, .time_s = static_cast<double>(row.frame) / fps, .image = background,
                  .landmarks = row.uv});
    progress.Update(session.Counts().frames_in);
  }
  const bool interrupted = Interrupted();
  progress.Finish();
  session.Finish();
  Report(args, session, 0, Seconds(start), interrupted);
  return interrupted ? kInterruptedExit : 0;
}

int RunTrack(const TrackArgs& args) {
  if (args.origin_px.size() != 2) throw Error("--origin-px: expected two numbers U,V");
  if (!args.camera_out.empty() && !args.landmarks.empty())
    throw Error("--camera-out writes the camera silhouette tracking used: not with --landmarks");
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
  cli->add_option("--camera-out", args->camera_out,
                  "Also write the camera tracked with to this camera.yml (with --camera auto: the camera estimated "
                  "from the walk, to project the track with or to reuse)");
  cli->add_option("--model", args->model, "model.hdm (hdtrack train)")->required()->check(CLI::ExistingFile);
  AddBackgroundOptions(cli, args->background);
  TrackerOptions& tracker = args->session.tracker;
  cli->add_option("--stature-mm", tracker.stature_mm, "The person's stature (default: estimated from the first frames)")
      ->check(CLI::Range(kMinTrackedStatureMm, kMaxTrackedStatureMm));
  cli->add_option("--shape", args->shape,
                  "Reuse a person's shape (a shape.json written by an earlier track): proportions and widths "
                  "applied from the first frame, not estimated")
      ->check(CLI::ExistingFile);
  cli->add_option("--shape-frames", tracker.shape_frames,
                  "Frames per window of the shape estimate (the person's proportions and widths from the "
                  "silhouettes, estimated over the first window and refined over each later one; 0 = off: the "
                  "model's proportions and default widths)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cli->add_option("--shape-out", args->shape_out,
                  "Where the shape is written (default: beside --out, track.shape.json)");
  cli->add_option("--particles", tracker.particles, "Samples per frame in the root eigenspace (paper: about 250)")
      ->capture_default_str()
      ->check(CLI::Range(2, kMaxParticles));
  cli->add_option("--levels", tracker.levels, "all: root then part refinement; root: the root eigenspace only")
      ->transform(CLI::CheckedTransformer(std::map<std::string, TrackLevels>{{"all", TrackLevels::All},
                                                                             {"root", TrackLevels::Root}}))
      ->default_str("all");
  cli->add_option("--seed", tracker.seed, "Random seed (the same seed gives the same track)")->capture_default_str();
  cli->add_option("--part-samples", tracker.part_samples, "Samples per body part in each refinement pass")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli->add_option("--refine-passes", tracker.refine_passes, "Refinement passes over the parts (paper: 1)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--polish", args->polish,
                  "Pattern-search iterations on the placement and each part after the refinement (default 2 for "
                  "silhouettes, 20 for landmarks)")
      ->check(CLI::Range(0, kMaxPolishIterations));
  cli->add_option("--smooth", args->session.smooth,
                  "Smooth the output over this many frames either side (binomial weights; rows come out as many "
                  "frames late; 0 = the raw per-frame estimates)")
      ->capture_default_str()
      ->check(CLI::Range(0, pipeline::kMaxSmoothLag));
  const cv::Size default_score_size = pipeline::SilhouetteOptions{}.score_size;
  cli->add_option("--score-size", args->score_size, "Resolution silhouettes are compared at, WIDTHxHEIGHT")
      ->default_str(std::to_string(default_score_size.width) + "x" + std::to_string(default_score_size.height));
  const cv::Size default_root_size = pipeline::SilhouetteOptions{}.root_score_size;
  cli->add_option("--root-score-size", args->root_score_size,
                  "Resolution the root particles are compared at, WIDTHxHEIGHT, or 'same' (= --score-size): "
                  "coarse to fine, the refinement stays at --score-size")
      ->default_str(default_root_size.area() > 0
                        ? std::to_string(default_root_size.width) + "x" + std::to_string(default_root_size.height)
                        : "same");
  cli->add_option("--colour-weight", args->silhouettes.colour_weight,
                  "Weight of the colour-layout term: each rendered body part should cover pixels of one colour "
                  "(chromaticity scatter per part, in pixels; 0 = binary silhouettes only)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--chord-tolerance", args->silhouettes.chord_tolerance_px,
                  "Outline chord tolerance in scoring pixels: how far a scored silhouette's straight edges may "
                  "cut inside the true cone-and-sphere outline (larger: fewer vertices, faster)")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 2.0));
  cli->add_option("--threads", args->silhouettes.threads, "Scoring workers, one OSMesa context each (0 = one per hardware thread)")->capture_default_str();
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
  cli->add_option("--max-frames", args->session.max_frames, "Stop after this many frames (0 = all)");
  cli->add_option("--out", args->out, "track.csv (SPEC section 4), flushed row by row")->required();
  cli->add_option("--overlay", args->overlay, "Overlay video: fitted figure and skeleton, side view beside it");
  cli->add_option("--bvh", args->bvh, "BVH export of the tracked motion (loads in Blender)");
  AddGaitLabOptions(cli, args->gait_lab);
  cli->add_option("--tune", args->tune,
                  "Any tracker setting, KEY=VALUE: a TrackerOptions field by name (core/tracking/tracker.h, "
                  "core/tracking/tracker_option_table.h), repeatable");
  cli->add_flag("--timing", args->timing, "Print where the time goes (also with --verbose)");
  return {cli, [args] { return RunTrack(*args); }};
}

}  // namespace hdtrack::app
