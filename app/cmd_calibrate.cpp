// hdtrack calibrate: checkerboard images (Tsai's or Zhang's method) or world/image
// point pairs (Tsai's method) -> camera.yml, with per-image and overall reprojection
// RMS, Tsai's normalised calibration error, rejected images and why.
#include <glob.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "background_options.h"
#include "command.h"
#include "flag_names.h"
#include "walk_camera.h"
#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/calibration/calibrate.h"
#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"

namespace hdtrack::app {
namespace {

struct CalibrateOptions {
  std::vector<std::string> images;
  std::string board, points, sensor, image_size, centre, ground, out, report;
  std::string method = "tsai", objective = "image";
  double square_mm = 0;
  bool willson = false, leave_one_out = false, compare = false;
  std::string from_video, align_to;
  WalkCameraArgs walk;
  BackgroundArgs background;
};

bool IsImageFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

// Files as given; folders -> their image files; glob patterns expanded (sorted).
std::vector<std::string> ExpandImages(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (const std::string& a : args) {
    if (std::filesystem::is_directory(a)) {
      std::vector<std::string> files;
      for (const auto& e : std::filesystem::directory_iterator(a))
        if (e.is_regular_file() && IsImageFile(e.path())) files.push_back(e.path().string());
      if (files.empty()) throw Error(a + ": folder holds no images (jpg, png, bmp, tif)");
      std::sort(files.begin(), files.end());
      out.insert(out.end(), files.begin(), files.end());
    } else if (a.find_first_of("*?[") != std::string::npos) {
      glob_t g{};
      const int rc = glob(a.c_str(), 0, nullptr, &g);
      if (rc == 0)
        for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
      globfree(&g);
      if (rc != 0) throw Error("--images " + a + ": no file matches the pattern");
    } else {
      out.push_back(a);
    }
  }
  return out;
}

std::pair<double, double> ParsePair(const std::string& text, const char* option, char separator) {
  double a = 0, b = 0;
  char sep = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%lf%c%lf%c", &a, &sep, &b, &extra) != 3 || std::tolower(sep) != separator)
    throw Error(std::string(option) + " '" + text + "': expected two numbers separated by '" + separator + "'");
  return {a, b};
}

std::string Fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

void PrintErrors(const calib::CalibrationErrors& e) {
  auto line = [](const char* what, const calib::ErrorStats& s, const char* unit) {
    std::printf("  %-28s mean %.6f  stddev %.6f  max %.6f  rms %.6f %s\n", what, s.mean, s.stddev, s.max, s.rms, unit);
  };
  line("distorted image-plane error", e.distorted_px, "px");
  line("undistorted image-plane error", e.undistorted_px, "px");
  line("object-space error", e.object_mm, "mm");
  std::printf("  normalised calibration error %.6f\n", e.normalised.mean);
}

void PrintIntrinsics(const calib::MethodReport& r, const Camera& ground, const std::string& ground_name) {
  if (r.tsai) {
    const calib::TsaiResult& t = *r.tsai;
    const TsaiIntrinsics& in = t.intrinsics;
    // Without a data sheet the sensor unit is one pixel (SensorFromImageSize).
    const bool pixel_units = in.dx == 1 && in.dy == 1 && in.dpx == 1 && in.dpy == 1;
    std::printf("  f = %.6f %s   kappa1 = %.6e 1/%s^2   Cx, Cy = %.6f, %.6f px   sx = %.6f\n", in.f_mm,
                pixel_units ? "px" : "mm", in.kappa1, pixel_units ? "px" : "mm", in.cx, in.cy, in.sx);
    std::printf("  sensor: Ncx %g, Nfx %g, dx %g, dy %g, dpx %g, dpy %g mm\n", in.ncx, in.nfx, in.dx, in.dy, in.dpx, in.dpy);
  } else {
    const Eigen::Matrix<double, 5, 1>& d = ground.distortion;
    std::printf("  k1 %.6f  k2 %.6f  p1 %.6f  p2 %.6f  k3 %.6f\n", d[0], d[1], d[2], d[3], d[4]);
  }
  std::printf("  fx, fy = %.3f, %.3f px   cx, cy = %.3f, %.3f px\n", ground.fx, ground.fy, ground.cx, ground.cy);
  const Eigen::Vector3d a = calib::WillsonAnglesFromRotation(ground.rotation) * 180 / M_PI;
  const Eigen::Vector3d& t = ground.translation;
  const Eigen::Vector3d c = ground.Centre();
  std::printf("  world frame from %s: T = (%.4f, %.4f, %.4f) mm, Rx, Ry, Rz = (%.6f, %.6f, %.6f) deg,\n"
              "    camera centre (%.1f, %.1f, %.1f) mm\n",
              ground_name.c_str(), t.x(), t.y(), t.z(), a.x(), a.y(), a.z(), c.x(), c.y(), c.z());
}

void PrintMethodReport(const calib::MethodReport& r, const std::vector<calib::View>& views, std::size_t ground) {
  if (r.tsai) {
    const calib::TsaiResult& t = *r.tsai;
    std::printf("\nTsai (%s, %zu view%s; refined: f, kappa1%s%s and each pose)\n", t.coplanar ? "coplanar" : "non-coplanar",
                views.size(), views.size() == 1 ? "" : "s", t.centre_refined ? ", Cx, Cy" : "", t.sx_refined ? ", sx" : "");
  } else {
    std::printf("\nZhang (cv::calibrateCamera, default flags; %zu views)\n", views.size());
  }
  PrintIntrinsics(r, r.cameras[ground], views[ground].name);
  std::printf("  per-image RMS (px):\n");
  for (std::size_t i = 0; i < views.size(); ++i) {
    std::printf("    %-24s %.4f", views[i].name.c_str(), r.per_view[i].distorted_px.rms);
    if (!r.held_out_rms_px.empty()) std::printf("   held out %.4f", r.held_out_rms_px[i]);
    std::printf("\n");
  }
  PrintErrors(r.overall);
  std::printf("  overall RMS %.4f px over %zu points\n", r.overall.distorted_px.rms, r.overall.distorted_px.count);
  if (!r.held_out_rms_px.empty()) std::printf("  leave-one-out: mean held-out RMS %.4f px\n", r.HeldOutMeanPx());
}

nlohmann::json ReportJson(const calib::MethodReport& r, const std::vector<calib::View>& views, std::size_t ground) {
  const Camera& c = r.cameras[ground];
  nlohmann::json j = {{"method", calib::MethodName(r.method)},
                      {"rms_px", r.overall.distorted_px.rms},
                      {"normalised_calibration_error", r.overall.normalised.mean},
                      {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}};
  if (r.tsai) {
    const TsaiIntrinsics& in = r.tsai->intrinsics;
    j["tsai"] = {{"f_mm", in.f_mm}, {"kappa1", in.kappa1}, {"cx", in.cx}, {"cy", in.cy}, {"sx", in.sx}};
  } else {
    j["k1"] = c.distortion[0];
  }
  nlohmann::json per_view = nlohmann::json::array();
  for (std::size_t i = 0; i < views.size(); ++i) {
    nlohmann::json v = {{"name", views[i].name}, {"rms_px", r.per_view[i].distorted_px.rms}};
    if (!r.held_out_rms_px.empty()) v["held_out_rms_px"] = r.held_out_rms_px[i];
    per_view.push_back(v);
  }
  j["views"] = per_view;
  if (!r.held_out_rms_px.empty()) j["held_out_mean_rms_px"] = r.HeldOutMeanPx();
  return j;
}

void WriteJson(const nlohmann::json& j, const std::string& path) { WriteFileAtomically(path, j.dump(2) + "\n"); }

// --from-video: the camera from the walking person (no checkerboard).
int RunFromVideo(const CalibrateOptions& o) {
  const calib::WalkCalibration c = CameraFromWalkVideo(o.from_video, o.background, o.walk);
  Camera camera = c.camera;
  if (!o.align_to.empty()) {
    // A walk fixes the floor but not where on it the world's origin and axes lie: take those from the other camera.
    const Camera other = LoadCamera(o.align_to);
    camera = calib::AttitudeCamera(camera.width, camera.height, camera.fx, c.height_mm, c.pitch_deg, c.roll_deg,
                                   other.Centre().x(), other.Centre().y(), calib::AttitudeOf(other).yaw_deg);
    camera.reprojection_rms_px = c.rms_px;
  }
  SaveCamera(camera, o.out);
  std::printf("\nWrote %s (from the walk in %s)\n", o.out.c_str(), o.from_video.c_str());
  if (!o.report.empty()) {
    nlohmann::json j;
    j["video"] = o.from_video;
    j["height_mm"] = c.height_mm;
    j["pitch_deg"] = c.pitch_deg;
    j["roll_deg"] = c.roll_deg;
    j["focal_px"] = c.focal_px;
    j["hfov_deg"] = c.hfov_deg;
    j["focal_estimated"] = c.focal_estimated;
    j["focal_note"] = WithFlagNames(c.focal_note);
    j["focal_relative_error"] = c.focal_relative_error;
    j["height_error_mm"] = c.height_error_mm;
    j["pitch_error_deg"] = c.pitch_error_deg;
    j["roll_error_deg"] = c.roll_error_deg;
    j["frames_with_person"] = c.observations;
    j["frames_used"] = c.used;
    j["rejected_frames"] = c.rejected_frames;
    j["rms_px"] = c.rms_px;
    j["walking_height_mm"] = c.walking_height_mm;
    j["height_above_floor_rms_mm"] = c.height_above_floor_rms_mm;
    j["height_above_floor_sd_percent"] = c.height_above_floor_sd_percent;
    WriteJson(j, o.report);
  }
  return 0;
}

int Run(const CalibrateOptions& o) {
  if (!o.from_video.empty()) {
    if (!o.images.empty() || !o.points.empty()) throw Error("--from-video excludes --images and --points");
    return RunFromVideo(o);
  }
  if (o.images.empty() == o.points.empty())
    throw Error("give either --images (checkerboards), --points (point pairs) or --from-video (a walk)");
  const calib::Method method = o.method == "zhang" ? calib::Method::kZhang : calib::Method::kTsai;
  if (o.willson && (method != calib::Method::kTsai || o.points.empty()))
    throw Error("--willson applies to --points with --method tsai");

  calib::CalibrationSetup setup;
  setup.tsai.objective = o.objective == "sensor" ? calib::TsaiObjective::kUndistortedSensor : calib::TsaiObjective::kImagePixels;
  setup.willson = o.willson;
  setup.leave_one_out = o.leave_one_out;
  std::vector<calib::View> views;
  std::size_t ground = 0;
  nlohmann::json json;

  if (!o.images.empty()) {
    if (o.board.empty() || !(o.square_mm > 0)) throw Error("--images needs --board WxH and --square MM");
    if (!o.image_size.empty()) throw Error("--image-size applies to --points (images carry their size)");
    const calib::BoardSize board = calib::ParseBoardSize(o.board);
    const std::vector<std::string> images = ExpandImages(o.images);
    LogInfo("detecting " + o.board + " checkerboards in " + std::to_string(images.size()) + " images");
    const calib::BoardSet boards = calib::DetectBoards(images, board, o.square_mm);
    ground = calib::GroundView(boards, o.ground);
    views = boards.views;
    setup.width = boards.width;
    setup.height = boards.height;
    std::printf("Checkerboard %s, %s mm squares: found in %zu of %zu images (%dx%d)\n", o.board.c_str(),
                Fixed(o.square_mm, 3).c_str(), boards.views.size(), images.size(), boards.width, boards.height);
    nlohmann::json list = nlohmann::json::array();
    std::size_t rejected = 0;
    for (const calib::BoardDetection& d : boards.detections) {
      list.push_back({{"path", d.path}, {"found", d.found}, {"reason", d.reason}});
      if (!d.found) ++rejected;
    }
    json["images"] = list;
    if (rejected) {
      std::printf("Rejected %zu image%s:\n", rejected, rejected == 1 ? "" : "s");
      for (const calib::BoardDetection& d : boards.detections)
        if (!d.found) std::printf("  %s: %s\n", d.path.c_str(), d.reason.c_str());
    }
  } else {
    if (!o.ground.empty()) throw Error("--ground applies to --images; the points' own frame is the world frame");
    calib::View v{std::filesystem::path(o.points).filename().string(), calib::LoadPointPairs(o.points)};
    if (!o.image_size.empty()) {
      const auto [w, h] = ParsePair(o.image_size, "--image-size", 'x');
      setup.width = static_cast<int>(w);
      setup.height = static_cast<int>(h);
      if (setup.width <= 0 || setup.height <= 0 || w != setup.width || h != setup.height)
        throw Error("--image-size '" + o.image_size + "': expected positive whole numbers WxH");
    } else {
      double max_x = 0, max_y = 0;
      for (const calib::PointPair& p : v.points) {
        max_x = std::max(max_x, p.image.x());
        max_y = std::max(max_y, p.image.y());
      }
      setup.width = static_cast<int>(std::ceil(max_x + 1));
      setup.height = static_cast<int>(std::ceil(max_y + 1));
      LogInfo("image size not given (--image-size): using " + std::to_string(setup.width) + "x" +
              std::to_string(setup.height) + " from the points' extent");
    }
    std::printf("%s: %zu point pairs (%s)\n", o.points.c_str(), v.points.size(),
                calib::IsCoplanarZ0(v.points) ? "coplanar, z = 0" : "non-coplanar");
    views.push_back(std::move(v));
  }

  setup.sensor = o.sensor.empty() ? calib::SensorFromImageSize(setup.width, setup.height)
                                  : calib::ParseSensor(o.sensor, setup.width, setup.height);
  if (o.sensor.empty() && method == calib::Method::kTsai)
    LogInfo("no --sensor: one sensor unit per pixel (f in pixels, kappa1 in 1/pixel^2)");
  if (!o.centre.empty()) {
    const auto [cx, cy] = ParsePair(o.centre, "--centre", ',');
    setup.sensor.cx = cx;
    setup.sensor.cy = cy;
  }

  std::vector<calib::Method> methods = {method};
  if (o.compare) methods.push_back(method == calib::Method::kTsai ? calib::Method::kZhang : calib::Method::kTsai);
  std::vector<calib::MethodReport> reports;
  for (calib::Method m : methods) {
    calib::CalibrationSetup s = setup;
    if (m != method) s.willson = false;
    if (o.leave_one_out) LogInfo(std::string("leave-one-out with ") + calib::MethodName(m) + ": " +
                                 std::to_string(views.size()) + " calibrations");
    reports.push_back(calib::Calibrate(m, views, s));
    PrintMethodReport(reports.back(), views, ground);
    json["methods"].push_back(ReportJson(reports.back(), views, ground));
  }

  const Camera& camera = reports.front().cameras[ground];
  SaveCamera(camera, o.out);
  std::printf("\nWrote %s (%s, world frame from %s, reprojection RMS %.4f px)\n", o.out.c_str(), calib::MethodName(method),
              views[ground].name.c_str(), camera.reprojection_rms_px);
  if (!o.report.empty()) WriteJson(json, o.report);
  return 0;
}

}  // namespace

Command RegisterCalibrate(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Calibrate the camera from checkerboard images (Tsai's method, or Zhang's through OpenCV),\n"
      "from world/image point pairs (Tsai's method) or from a person walking in a video; writes camera.yml");
  auto* images = cmd->add_option("--images", o->images, "Checkerboard images: files, folders or glob patterns");
  cmd->add_option("--board", o->board, "Inner corners of the checkerboard, WxH (e.g. 9x6)");
  cmd->add_option("--square", o->square_mm, "Checkerboard square size, mm");
  cmd->add_option("--method", o->method, "tsai (default) or zhang (cv::calibrateCamera)")
      ->check(CLI::IsMember({"tsai", "zhang"}));
  cmd->add_option("--ground", o->ground,
                  "Image whose board fixes the world frame (board plane z = 0, z towards the camera); default: the "
                  "first image with a board");
  auto* points = cmd->add_option("--points", o->points,
                                 "World/image point pairs, one a line: x y z Xf Yf (mm, pixels; Willson's *_cd.dat)");
  cmd->add_option("--sensor", o->sensor,
                  "Tsai sensor Ncx,Nfx,dx,dy,dpx,dpy (mm); default: one unit per pixel, Ncx = Nfx = image width");
  cmd->add_option("--image-size", o->image_size, "Image size WxH for --points; default: from the points' extent");
  cmd->add_option("--centre", o->centre, "Starting image centre Cx,Cy (px) for Tsai; default: the middle of the image");
  cmd->add_option("--objective", o->objective,
                  "What Tsai's non-linear stages minimise: image (distorted image error, px; default) or sensor "
                  "(Willson's undistorted sensor-plane error)")
      ->check(CLI::IsMember({"image", "sensor"}));
  cmd->add_flag("--willson", o->willson,
                "Willson's v3.0b3 procedure step for step (--points, Tsai): reproduces his published results");
  cmd->add_flag("--leave-one-out", o->leave_one_out,
                "Also calibrate on all views but one and reproject the held-out view after estimating only its pose");
  cmd->add_flag("--compare", o->compare, "Also calibrate with the other method and print its figures");
  cmd->add_option("--report", o->report, "Also write the figures as JSON to this file");
  cmd->add_option("--out", o->out, "camera.yml to write (OpenCV FileStorage YAML)")->required();
  images->excludes(points);
  cmd->add_option("--from-video", o->from_video,
                  "Calibrate from a person walking on a flat floor in this video (no checkerboard): height, pitch, "
                  "roll and, with enough perspective, the focal length")
      ->check(CLI::ExistingFile);
  AddWalkCameraOptions(cmd, o->walk, true);
  cmd->add_option("--align-to", o->align_to,
                  "With --from-video: put the estimated camera at this camera's floor position and yaw (which a walk "
                  "cannot tell), to compare tracks with a known camera's")
      ->check(CLI::ExistingFile);
  AddBackgroundOptions(cmd, o->background);
  return {cmd, [o] { return Run(*o); }};
}

}  // namespace hdtrack::app
