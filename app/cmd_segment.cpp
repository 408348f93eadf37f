// hdtrack segment: the background subtraction alone (SPEC section 3). One mask per frame,
// DIR/000000.png (255 = person; shadow and highlight count as background), optional class
// images, a per-frame table DIR/foreground.csv, and optional evaluation against truth masks
// (Horprasert beside OpenCV's MOG2) and against a truth CSV's pelvis (the origin cues).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/video/background_segm.hpp>

#include "background_options.h"
#include "interrupt.h"
#include "command.h"
#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/segmentation/evaluation.h"
#include "hdtrack/segmentation/origin_cue.h"
#include "hdtrack/segmentation/segmenter.h"
#include "progress.h"

namespace hdtrack::app {
namespace {

namespace fs = std::filesystem;

struct SegmentArgs {
  std::string video, out, truth_masks, camera, truth;
  BackgroundArgs background;
  bool classes = false, parallel = false, no_shadow_texture = false;
  double shadow_max_gain = seg::TextureTest{}.max_tested_gain;
  double update_rate = 0, stature_mm = 0;
};

std::string MaskPngName(long frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06ld.png", frame);
  return name;
}

// A mask at its final name is complete (core/util/atomic_file.h).
void WriteImage(const fs::path& dir, long frame, const cv::Mat& image) {
  WriteImageAtomically((dir / MaskPngName(frame)).string(), image, {cv::IMWRITE_PNG_COMPRESSION, 1});
}

// Pixel scores of one method over the evaluated frames, cleaned and raw.
struct MethodScores {
  std::string name;
  seg::MaskScore raw, cleaned;
};

// OpenCV's MOG2 with default parameters on the same frames, warmed up on the same
// background, its output cleaned by the same morphology (shadows, 127, count as background).
class Mog2Baseline {
 public:
  explicit Mog2Baseline(const seg::SegmenterOptions& options)
      : mog2_(cv::createBackgroundSubtractorMOG2()), finder_(options.cleanup, options.blob) {}
  void Warm(const cv::Mat& frame) { mog2_->apply(frame, output_); }
  void Score(const cv::Mat& frame, const cv::Mat* truth) {
    mog2_->apply(frame, output_);
    raw_ = output_ == 255;
    finder_.Find(raw_, cleaned_);
    if (truth) {
      scores_.raw.Add(raw_, *truth);
      scores_.cleaned.Add(cleaned_, *truth);
    }
  }
  const MethodScores& Scores() const { return scores_; }

 private:
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2_;
  seg::BlobFinder finder_;
  cv::Mat output_, raw_, cleaned_;
  MethodScores scores_{"mog2", {}, {}};
};

// Warms MOG2 on the background the Horprasert model was trained on.
void WarmMog2(Mog2Baseline& mog2, const seg::BackgroundSource& source, const seg::BackgroundModel& model,
              const std::string& video_path) {
  if (source.kind == seg::BackgroundSource::Kind::Estimate) {
    cv::Mat image;
    model.Mean().convertTo(image, CV_8UC3);
    for (int i = 0; i < 30; ++i) mog2.Warm(image);
  } else if (source.kind == seg::BackgroundSource::Kind::FrameRange) {
    VideoReader reader(video_path);
    cv::Mat frame;
    while ((source.last < 0 || reader.FramesRead() <= source.last) && reader.Read(frame))
      if (reader.FramesRead() > source.first) mog2.Warm(frame);
  } else if (source.kind == seg::BackgroundSource::Kind::Image) {
    const cv::Mat image = cv::imread(source.path, cv::IMREAD_COLOR);
    for (int i = 0; i < 30; ++i) mog2.Warm(image);
  } else if (source.kind == seg::BackgroundSource::Kind::Video) {
    VideoReader reader(source.path);
    cv::Mat frame;
    while ((source.frames == 0 || reader.FramesRead() < source.frames) && reader.Read(frame)) mog2.Warm(frame);
  }
  // LeadingFrames: MOG2 sees those frames in the main loop, like the Horprasert model did.
}

cv::Mat ReadTruthMask(const fs::path& dir, long frame, cv::Size size) {
  const fs::path path = dir / MaskPngName(frame);
  if (!fs::exists(path)) throw Error(path.string() + ": truth mask for frame " + std::to_string(frame) + " not found");
  const cv::Mat mask = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (mask.empty() || mask.size() != size)
    throw Error(path.string() + ": expected a " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                " single-channel mask");
  return mask > 127;
}

// Errors of an origin cue against the truth pelvis: distance statistics and the mean
// signed error (a constant bias shows up there, not in the spread).
struct OriginErrors {
  std::vector<double> distances;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  void Add(const Eigen::Vector3d& estimate, const Eigen::Vector3d& truth) {
    distances.push_back((estimate - truth).norm());
    sum += estimate - truth;
  }
  std::string Describe() const {
    if (distances.empty()) return "no frames";
    std::vector<double> sorted = distances;
    std::sort(sorted.begin(), sorted.end());
    double total = 0, total_squares = 0;
    for (double v : sorted) {
      total += v;
      total_squares += v * v;
    }
    const double n = static_cast<double>(sorted.size());
    const Eigen::Vector3d bias = sum / n;
    char text[200];
    std::snprintf(text, sizeof text, "mean %6.1f  median %6.1f  rms %6.1f  max %6.1f  bias (%.0f, %.0f, %.0f)  (%zu frames)",
                  total / n, sorted[sorted.size() / 2], std::sqrt(total_squares / n), sorted.back(), bias.x(),
                  bias.y(), bias.z(), sorted.size());
    return text;
  }
};

std::map<long, Eigen::Vector3d> TruthPelvis(const std::string& path) {
  std::map<long, Eigen::Vector3d> pelvis;
  for (const TrackRow& row : ReadTrackCsv(path))
    if (row.pose) pelvis[row.frame] = row.pose->col(static_cast<int>(Joint::Pelvis));
  return pelvis;
}

void PrintScores(const std::vector<const MethodScores*>& methods, long frames, const std::string& truth_dir) {
  std::printf("foreground F-measure over %ld frames against %s (shadows count as background)\n", frames,
              truth_dir.c_str());
  std::printf("%-22s %9s %9s %9s\n", "method", "precision", "recall", "F");
  for (const MethodScores* m : methods) {
    std::printf("%-22s %9.4f %9.4f %9.4f\n", (m->name + " (cleaned)").c_str(), m->cleaned.Precision(),
                m->cleaned.Recall(), m->cleaned.F());
    std::printf("%-22s %9.4f %9.4f %9.4f\n", (m->name + " (raw)").c_str(), m->raw.Precision(), m->raw.Recall(),
                m->raw.F());
  }
}

int RunSegment(SegmentArgs args) {
  VideoReader video(args.video);

  std::optional<Camera> camera;
  if (!args.camera.empty()) {
    camera = LoadCamera(args.camera);
    if (camera->width != video.Width() || camera->height != video.Height())
      throw Error(args.camera + ": camera is " + std::to_string(camera->width) + "x" + std::to_string(camera->height) +
                  ", the video " + args.video + " is " + std::to_string(video.Width()) + "x" +
                  std::to_string(video.Height()));
    if (args.stature_mm == 0)
      throw Error("--camera needs --stature-mm, the person's height in mm (500-2500): segment places the person "
                  "on the ground from it (track estimates it; segment does not)");
    if (!(args.stature_mm >= 500 && args.stature_mm <= 2500))
      throw Error("--stature-mm " + std::to_string(args.stature_mm) + ": expected the person's height, 500-2500 mm");
  }
  std::map<long, Eigen::Vector3d> truth_pelvis;
  if (!args.truth.empty()) {
    if (!camera) throw Error("--truth needs --camera and --stature-mm (the origin cues need the calibration)");
    truth_pelvis = TruthPelvis(args.truth);
  }

  seg::SegmenterOptions options = SegmenterOptionsFrom(args.background);
  options.classes = args.classes;
  options.parallel = args.parallel;
  options.update_rate = args.update_rate;
  options.model.texture.enabled = !args.no_shadow_texture;
  options.model.texture.max_tested_gain = args.shadow_max_gain;
  const seg::BackgroundSource source = BackgroundSourceFrom(args.background);
  seg::Segmenter segmenter = MakeSegmenterFrom(args.background, args.video, options);
  const seg::Thresholds& t = segmenter.Model().GetThresholds();
  LogVerbose("segment: thresholds tau_CD " + std::to_string(t.tau_cd) + ", tau_alpha " +
             std::to_string(t.tau_alpha_low) + " .. " + std::to_string(t.tau_alpha_high));

  const fs::path out(args.out);
  fs::create_directories(out);
  if (args.classes) fs::create_directories(out / "classes");
  std::string header = "frame,fraction,person,blob_x,blob_y,box_x,box_y,box_w,box_h,area";
  if (camera)
    header += ",paper_x,paper_y,paper_z,ground_x,ground_y,ground_z,ground_valid,apparent_stature,origin_x,origin_y,origin_z";
  FlushedCsvFile table((out / "foreground.csv").string(), header);

  const bool evaluate = !args.truth_masks.empty();
  const long first_scored = source.kind == seg::BackgroundSource::Kind::LeadingFrames ? source.frames : 0;
  MethodScores horprasert{"horprasert", {}, {}};
  std::optional<Mog2Baseline> mog2;
  if (evaluate) {
    mog2.emplace(options);
    WarmMog2(*mog2, source, segmenter.Model(), args.video);
  }
  OriginErrors paper_error, ground_error, fused_error;
  double distance_sum = 0;

  Progress progress("segment", video.FrameCountHint());
  cv::Mat frame, colour;
  double segment_seconds = 0;
  char cells[512];
  InterruptGuard guard;
  while (!Interrupted() && video.Read(frame)) {
    const long index = video.FramesRead() - 1;
    const auto start = std::chrono::steady_clock::now();
    const seg::SegmentResult& result = segmenter.Segment(frame);
    segment_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    WriteImage(out, index, result.foreground);
    if (args.classes) {
      seg::ColouriseClasses(result.classes, colour);
      WriteImage(out / "classes", index, colour);
    }
    std::string row = std::to_string(index);
    std::snprintf(cells, sizeof cells, ",%.6f", result.foreground_fraction);
    row += cells;
    if (result.person) {
      const seg::Blob& b = *result.person;
      std::snprintf(cells, sizeof cells, ",1,%.2f,%.2f,%d,%d,%d,%d,%d", b.centroid.x(), b.centroid.y(), b.box.x,
                    b.box.y, b.box.width, b.box.height, b.area);
      row += cells;
    } else {
      row += ",0,,,,,,,";
    }
    if (camera) {
      const std::optional<seg::OriginCue> cue =
          result.person ? seg::EstimateOrigin(*result.person, *camera, args.stature_mm) : std::nullopt;
      if (cue) {
        std::snprintf(cells, sizeof cells, ",%.1f,%.1f,%.1f,%.1f,%.1f,%.1f,%d,%.1f,%.1f,%.1f,%.1f",
                      cue->paper_origin_mm.x(), cue->paper_origin_mm.y(), cue->paper_origin_mm.z(),
                      cue->ground_origin_mm.x(), cue->ground_origin_mm.y(), cue->ground_origin_mm.z(),
                      cue->ground_valid ? 1 : 0, cue->apparent_stature_mm, cue->origin_mm.x(), cue->origin_mm.y(),
                      cue->origin_mm.z());
        row += cells;
        const auto truth = truth_pelvis.find(index);
        if (truth != truth_pelvis.end()) {
          paper_error.Add(cue->paper_origin_mm, truth->second);
          if (cue->ground_valid) ground_error.Add(cue->ground_origin_mm, truth->second);
          fused_error.Add(cue->origin_mm, truth->second);
          distance_sum += (camera->Centre() - truth->second).norm();
        }
      } else {
        row += ",,,,,,,,,,,";
      }
    }
    table.WriteLine(row);
    if (evaluate) {
      const bool scored = index >= first_scored;
      const cv::Mat truth = scored ? ReadTruthMask(args.truth_masks, index, frame.size()) : cv::Mat();
      if (scored) {
        horprasert.raw.Add(result.raw_foreground, truth);
        horprasert.cleaned.Add(result.foreground, truth);
      }
      mog2->Score(frame, scored ? &truth : nullptr);
    }
    progress.Update(index + 1);
  }
  progress.Finish();
  const bool interrupted = Interrupted();
  if (interrupted) LogWarning("segment: interrupted after frame " + std::to_string(video.FramesRead() - 1));
  if (!interrupted && video.EndedEarly())
    LogWarning(args.video + ": video ends at frame " + std::to_string(video.FramesRead()) + " of " +
               std::to_string(video.FrameCountHint()) + " (truncated?)");
  table.Close();
  const long frames = video.FramesRead();
  LogInfo("segment: " + std::to_string(frames) + " masks in " + out.string() + ", segmentation " +
          std::to_string(static_cast<int>(frames / std::max(segment_seconds, 1e-9))) +
          " frames/s (classification and cleanup, " + (args.parallel ? "thread pool" : "one thread") + ")");
  if (evaluate) PrintScores({&horprasert, &mog2->Scores()}, frames - first_scored, args.truth_masks);
  if (!truth_pelvis.empty()) {
    std::printf("origin cue error against the truth pelvis (mm; bias = mean signed error x, y, z)\n");
    std::printf("  paper (5/12 of box, depth from stature): %s\n", paper_error.Describe().c_str());
    std::printf("  ground (feet on z = 0, pelvis above):    %s\n", ground_error.Describe().c_str());
    std::printf("  fused (inverse variance, origin_x,y,z):  %s\n", fused_error.Describe().c_str());
    if (!fused_error.distances.empty())
      std::printf("  mean camera distance %.0f mm\n", distance_sum / fused_error.distances.size());
  }
  return interrupted ? kInterruptedExit : 0;
}

}  // namespace

Command RegisterSegment(CLI::App& app) {
  auto args = std::make_shared<SegmentArgs>();
  CLI::App* cli = app.add_subcommand("segment", "Background subtraction alone (Horprasert et al. 1999): one mask per frame");
  cli->add_option("--video", args->video, "Input video")->required();
  AddBackgroundOptions(cli, args->background);
  cli->add_option("--out", args->out, "Output folder: 000000.png, ... and foreground.csv")->required();
  cli->add_flag("--classes", args->classes, "Also write colour class images to OUT/classes/ "
                "(black background, white foreground, blue shadow, yellow highlight, orange uncertain)");
  cli->add_option("--update-rate", args->update_rate, "Slow update of background pixels' mean per frame (default 0)");
  cli->add_flag("--parallel", args->parallel, "Classify over all cores");
  cli->add_flag("--no-shadow-texture", args->no_shadow_texture,
                "Colour test alone: a shadow candidate stays shadow without checking the floor's texture under it");
  cli->add_option("--shadow-max-gain", args->shadow_max_gain,
                  "Shadow candidates keeping at least this share of the background's brightness stay shadow "
                  "untested (1: test every candidate)")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 1.0));
  cli->add_option("--truth-masks", args->truth_masks,
                  "Folder of truth masks (000000.png, ...): print F-measures of this and of OpenCV's MOG2");
  cli->add_option("--camera", args->camera, "camera.yml: add the origin cues (world mm) to foreground.csv");
  cli->add_option("--stature-mm", args->stature_mm, "The person's height in mm (with --camera)");
  cli->add_option("--truth", args->truth, "Truth CSV (synth --truth): print the origin cues' error against the pelvis");
  return {cli, [args] { return RunSegment(*args); }};
}

}  // namespace hdtrack::app
