// hdtrack eval: accuracy of a track CSV against a truth CSV (SPEC section 3).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.h"
#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/tracking/joint_angles.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/tracking/metrics.h"

namespace hdtrack::app {
namespace {

namespace fs = std::filesystem;

struct EvalArgs {
  std::string truth, estimate, camera, parallel, plot, truth_angles;
  double figure_px = 160;
  bool json = false, per_frame = false;
};

// Parallel view scaled so the truth's mean figure height is `figure_px` pixels
// (the paper's "figure 160 px tall"); the 2D error in % of height is the same at any scale.
ImageProjection ParallelProjectionForTruth(ParallelView view, double figure_px, const std::vector<TrackRow>& truth) {
  double height_sum = 0;
  long count = 0;
  for (const TrackRow& row : truth) {
    if (!row.pose) continue;
    height_sum += row.pose->row(2).maxCoeff() - row.pose->row(2).minCoeff();
    ++count;
  }
  if (count == 0 || height_sum <= 0) throw Error("truth has no frame with a person: cannot scale the parallel view");
  return ImageProjection::Parallel(view, figure_px / (height_sum / count), Eigen::Vector2d::Zero());
}

nlohmann::json StatsJson(const ErrorStats& stats) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"mean", number(stats.mean)}, {"stddev", number(stats.stddev)}, {"median", number(stats.median)},
          {"max", number(stats.max)}, {"count", stats.count}};
}

nlohmann::json ToJson(const Evaluation& e, const EvalArgs& args) {
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json json;
  json["truth"] = args.truth;
  json["estimate"] = args.estimate;
  json["frames"] = {{"truth_rows", e.truth_rows}, {"estimate_rows", e.estimate_rows},
                    {"with_person", e.frames_with_person}, {"estimated", e.frames_estimated},
                    {"tracked", e.frames_tracked}, {"lost", e.frames_lost},
                    {"no_person_reported", e.frames_no_person_reported}, {"false_positives", e.false_positives},
                    {"estimate_rows_unmatched", e.estimate_rows_unmatched}, {"tracked_percent", e.tracked_percent},
                    {"legs_swapped", e.frames_legs_swapped}};
  json["mpjpe_mm"] = StatsJson(e.mpjpe_mm);
  json["mpjpe_pelvis_aligned_mm"] = StatsJson(e.mpjpe_aligned_mm);
  for (int p = 0; p < kNumParts; ++p) {
    const std::string name(PartName(static_cast<Part>(p)));
    json["parts"][name] = {{"mpjpe_mm", StatsJson(e.part_mm[p])},
                           {"mpjpe_pelvis_aligned_mm", StatsJson(e.part_aligned_mm[p])}};
  }
  for (int j = 0; j < kNumJoints; ++j) json["joints_mean_mm"][std::string(JointName(j))] = number(e.joint_mean_mm[j]);
  if (e.has_2d) {
    json["error_2d"] = {{"px", StatsJson(e.error_px)}, {"figure_height_px", StatsJson(e.figure_height_px)},
                        {"percent_of_figure_height", number(e.error_percent_of_height)}};
  }
  nlohmann::json frames = nlohmann::json::array();
  for (const FrameEvaluation& f : e.frames) {
    nlohmann::json row = {{"frame", f.frame},
                          {"time_s", f.time_s},
                          {"estimate_status", f.estimate_status ? nlohmann::json(std::string(TrackStatusName(*f.estimate_status)))
                                                                : nlohmann::json(nullptr)},
                          {"has_person", f.has_person},
                          {"mpjpe_mm", number(f.mpjpe_mm)},
                          {"mpjpe_pelvis_aligned_mm", number(f.mpjpe_aligned_mm)}};
    if (f.has_estimate) row["legs_swapped"] = f.legs_swapped;
    if (e.has_2d) row["error_px"] = number(f.error_px);
    frames.push_back(row);
  }
  json["per_frame"] = frames;
  return json;
}

void PrintText(const Evaluation& e, const EvalArgs& args) {
  std::printf("frames: %ld truth rows, %ld with a person; %ld estimate rows\n", e.truth_rows, e.frames_with_person,
              e.estimate_rows);
  std::printf("tracked (status ok): %ld of %ld = %.1f %%; lost %ld, no_person %ld, no estimate %ld; "
              "false positives %ld\n",
              e.frames_tracked, e.frames_with_person, e.tracked_percent, e.frames_lost, e.frames_no_person_reported,
              e.frames_with_person - e.frames_estimated, e.false_positives);
  if (e.estimate_rows_unmatched > 0)
    std::printf("estimate rows with no truth frame: %ld (ignored)\n", e.estimate_rows_unmatched);
  if (e.frames_estimated == 0) {
    std::printf("no frame has both a truth and an estimated pose: no error to report\n");
    return;
  }
  std::printf("errors over the %ld frames with an estimate:\n", e.frames_estimated);
  std::printf("%-18s %10s %10s %10s %10s\n", "MPJPE (mm)", "mean", "sd", "median", "max");
  auto line = [](const char* name, const ErrorStats& s) {
    std::printf("%-18s %10.1f %10.1f %10.1f %10.1f\n", name, s.mean, s.stddev, s.median, s.max);
  };
  line("absolute", e.mpjpe_mm);
  line("pelvis-aligned", e.mpjpe_aligned_mm);
  std::printf("legs swapped (left and right the wrong way round): %ld of %ld frames = %.1f %%\n",
              e.frames_legs_swapped, e.frames_estimated,
              100.0 * static_cast<double>(e.frames_legs_swapped) / static_cast<double>(e.frames_estimated));
  std::printf("%-18s %10s %15s\n", "part (mean mm)", "absolute", "pelvis-aligned");
  for (int p = 1; p < kNumParts; ++p)
    std::printf("%-18s %10.1f %15.1f\n", std::string(PartName(static_cast<Part>(p))).c_str(), e.part_mm[p].mean,
                e.part_aligned_mm[p].mean);
  if (e.has_2d)
    std::printf("2D error: mean %.2f px (sd %.2f), figure height %.1f px: %.2f %% of figure height\n",
                e.error_px.mean, e.error_px.stddev, e.figure_height_px.mean, e.error_percent_of_height);
  if (args.per_frame) {
    std::printf("%8s %10s %10s %15s %5s%s\n", "frame", "status", "MPJPE mm", "aligned mm", "legs",
                e.has_2d ? "   2D px" : "");
    for (const FrameEvaluation& f : e.frames) {
      const std::string status = f.estimate_status ? std::string(TrackStatusName(*f.estimate_status)) : "-";
      const char* legs = !f.has_estimate ? "-" : f.legs_swapped ? "swap" : "ok";
      std::printf("%8ld %10s %10.1f %15.1f %5s", f.frame, status.c_str(), f.mpjpe_mm, f.mpjpe_aligned_mm, legs);
      if (e.has_2d) std::printf(" %8.2f", f.error_px);
      std::printf("\n");
    }
  }
}

// One panel of the plot: per-frame curves over a shared frame axis. Frames
// without an estimate are shaded, and curves break there.
struct Curve {
  std::vector<double> values;
  cv::Scalar colour;
  std::string label;
};

void DrawPanel(cv::Mat& image, cv::Rect area, const std::vector<FrameEvaluation>& frames,
               const std::vector<Curve>& curves, const std::string& unit) {
  const cv::Scalar axis_colour(60, 60, 60), grid_colour(225, 225, 225);
  double max_value = 0;
  for (const Curve& c : curves)
    for (double v : c.values)
      if (std::isfinite(v)) max_value = std::max(max_value, v);
  if (max_value <= 0) max_value = 1;
  // A round top for the axis: 1, 2 or 5 times a power of ten.
  const double magnitude = std::pow(10.0, std::floor(std::log10(max_value)));
  double top = magnitude;
  for (double step : {1.0, 2.0, 5.0, 10.0})
    if (step * magnitude >= max_value) {
      top = step * magnitude;
      break;
    }
  const long first = frames.front().frame, last = std::max(frames.back().frame, first + 1);
  auto x_of = [&](long frame) {
    return area.x + static_cast<int>(std::lround(double(frame - first) / double(last - first) * area.width));
  };
  auto y_of = [&](double v) { return area.y + area.height - static_cast<int>(std::lround(v / top * area.height)); };

  for (const FrameEvaluation& f : frames)
    if (f.has_person && !f.has_estimate) {
      const int x = x_of(f.frame);
      cv::rectangle(image, cv::Point(x - 1, area.y), cv::Point(x + 1, area.y + area.height), cv::Scalar(235, 235, 235),
                    cv::FILLED);
    }
  for (int tick = 0; tick <= 5; ++tick) {
    const double v = top * tick / 5;
    const int y = y_of(v);
    cv::line(image, {area.x, y}, {area.x + area.width, y}, grid_colour, 1);
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    cv::putText(image, text, {area.x - 48, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, axis_colour, 1, cv::LINE_AA);
  }
  cv::rectangle(image, area, axis_colour, 1);
  cv::putText(image, unit, {area.x - 48, area.y - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis_colour, 1, cv::LINE_AA);
  for (const Curve& c : curves) {
    for (size_t i = 1; i < frames.size(); ++i) {
      if (!std::isfinite(c.values[i - 1]) || !std::isfinite(c.values[i])) continue;
      cv::line(image, {x_of(frames[i - 1].frame), y_of(c.values[i - 1])}, {x_of(frames[i].frame), y_of(c.values[i])},
               c.colour, 2, cv::LINE_AA);
    }
  }
  int legend_x = area.x + 10;
  for (const Curve& c : curves) {
    cv::line(image, {legend_x, area.y + 14}, {legend_x + 24, area.y + 14}, c.colour, 2, cv::LINE_AA);
    cv::putText(image, c.label, {legend_x + 30, area.y + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis_colour, 1,
                cv::LINE_AA);
    legend_x += 40 + 9 * static_cast<int>(c.label.size());
  }
}

void WritePlot(const Evaluation& e, const std::string& path) {
  if (e.frames.empty()) throw Error(path + ": nothing to plot (the truth has no rows)");
  const int width = 1000, panel_height = 260, margin_left = 70, margin_right = 20, margin_top = 40;
  const int panels = e.has_2d ? 2 : 1;
  const int height = margin_top + panels * (panel_height + 60);
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<Curve> mm_curves = {{{}, cv::Scalar(200, 90, 30), "MPJPE absolute"},
                                  {{}, cv::Scalar(40, 40, 210), "MPJPE pelvis-aligned"}};
  Curve px_curve{{}, cv::Scalar(40, 150, 40), "2D error"};
  for (const FrameEvaluation& f : e.frames) {
    mm_curves[0].values.push_back(f.mpjpe_mm);
    mm_curves[1].values.push_back(f.mpjpe_aligned_mm);
    px_curve.values.push_back(f.error_px);
  }
  char title[200];
  std::snprintf(title, sizeof title, "Tracking error per frame: MPJPE %.1f mm absolute, %.1f mm pelvis-aligned, %.1f %% tracked",
                e.mpjpe_mm.mean, e.mpjpe_aligned_mm.mean, e.tracked_percent);
  cv::putText(image, title, {margin_left, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const int plot_width = width - margin_left - margin_right;
  DrawPanel(image, cv::Rect(margin_left, margin_top + 20, plot_width, panel_height), e.frames, mm_curves, "mm");
  if (e.has_2d)
    DrawPanel(image, cv::Rect(margin_left, margin_top + 20 + panel_height + 60, plot_width, panel_height), e.frames,
              {px_curve}, "px");
  cv::putText(image, "frame " + std::to_string(e.frames.front().frame) + " .. " + std::to_string(e.frames.back().frame),
              {margin_left, height - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);

  WriteImageAtomically(path, image);
}

// Joint angles (core/tracking/joint_angles.h): the mean absolute difference per angle.
nlohmann::json GaitAngleErrorsJson(const GaitAngleErrors& errors) {
  nlohmann::json json = {{"frames", errors.frames}};
  for (int a = 0; a < kNumGaitAngles; ++a)
    json[std::string(GaitAngleName(a))] =
        std::isfinite(errors.mean_abs_deg[a]) ? nlohmann::json(errors.mean_abs_deg[a]) : nlohmann::json(nullptr);
  return json;
}

void PrintGaitAngleErrors(const GaitAngleErrors& errors) {
  if (errors.frames == 0) return;
  std::printf("joint angles, mean absolute error (deg) over %ld frames:", errors.frames);
  for (int a = 0; a < kNumGaitAngles; ++a)
    std::printf("%s %s %.1f", a ? "," : "", std::string(GaitAngleName(a)).c_str(), errors.mean_abs_deg[a]);
  std::printf("\n");
}

void WriteTruthAngles(const std::vector<TrackRow>& truth, const std::string& path) {
  GaitAnglesCsvWriter writer(path);
  for (const TrackRow& row : truth) writer.Write(row, ComputeGaitAngles(row));
  writer.Close();
  LogInfo("truth joint angles written to " + path);
}

int RunEval(const EvalArgs& args) {
  const std::vector<TrackRow> truth = ReadTrackCsv(args.truth);
  const std::vector<TrackRow> estimate = ReadTrackCsv(args.estimate);
  std::optional<ImageProjection> projection;
  if (!args.camera.empty()) projection = ImageProjection::Perspective(LoadCamera(args.camera));
  if (!args.parallel.empty()) {
    const auto view = ParallelViewFromName(args.parallel);
    if (!view) throw Error("--parallel: expected side or front, got '" + args.parallel + "'");
    projection = ParallelProjectionForTruth(*view, args.figure_px, truth);
  }
  const Evaluation evaluation = Evaluate(truth, estimate, projection ? &*projection : nullptr);
  const GaitAngleErrors angle_errors = CompareGaitAngles(truth, estimate);
  if (args.json) {
    nlohmann::json json = ToJson(evaluation, args);
    json["gait_angles_mean_abs_error_deg"] = GaitAngleErrorsJson(angle_errors);
    std::printf("%s\n", json.dump(2).c_str());
  } else {
    PrintText(evaluation, args);
    PrintGaitAngleErrors(angle_errors);
  }
  if (!args.truth_angles.empty()) WriteTruthAngles(truth, args.truth_angles);
  if (!args.plot.empty()) {
    WritePlot(evaluation, args.plot);
    LogInfo("plot written to " + args.plot);
  }
  return 0;
}

}  // namespace

Command RegisterEval(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cli = app.add_subcommand("eval", "Accuracy of a track against the truth: MPJPE (mm) overall, per part "
                                             "and per frame, absolute and pelvis-aligned; 2D error with a camera");
  cli->add_option("--truth", args->truth, "Truth CSV (hdtrack synth --truth)")->required()->check(CLI::ExistingFile);
  cli->add_option("--estimate", args->estimate, "Track CSV (hdtrack track --out)")->required()->check(CLI::ExistingFile);
  auto* camera = cli->add_option("--camera", args->camera, "camera.yml: also report the 2D error in pixels and in % "
                                                           "of figure height")
                     ->check(CLI::ExistingFile);
  cli->add_option("--parallel", args->parallel, "2D error in a parallel side|front view instead of a camera")
      ->check(CLI::IsMember({"side", "front"}))
      ->excludes(camera);
  cli->add_option("--figure-px", args->figure_px, "With --parallel: scale so the truth figure is this many px tall")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli->add_flag("--json", args->json, "Print the figures (and the per-frame errors) as JSON");
  cli->add_flag("--per-frame", args->per_frame, "Also print the per-frame table");
  cli->add_option("--plot", args->plot, "Write a PNG plot of the error per frame");
  cli->add_option("--truth-angles", args->truth_angles,
                  "Write the truth's joint angles per frame (the CSV of track --angles) to compare with a track's");
  return {cli, [args] { return RunEval(*args); }};
}

}  // namespace hdtrack::app
