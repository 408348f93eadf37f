// hdtrack synth: the test-data generator (SPEC section 3). A shaded figure (the tracker's
// cones and sphere, or with --body varied a person unlike them) driven by a BVH walk,
// filmed by a calibrated or placed camera over a background, written as video, truth CSV,
// 2D landmarks, per-frame masks, the camera and the clean background.
//
// Placement: the motion stays where core/io/mocap.h puts it (ground z = 0, heading kept);
// --stature-mm scales every coordinate by stature / clip stature about the world
// origin (the ground stays at z = 0). --view places the camera (render/view_camera.h).
// Same --seed, same frames: the procedural background, the surface texture and the
// per-frame sensor noise (Gaussian, SIGMA grey levels, seeded by seed and frame) all
// derive from it.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "command.h"
#include "hdtrack/calibration/checkerboard.h"
#include "hdtrack/calibration/walk_calibration.h"
#include "interrupt.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/body/projection.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/render/board_images.h"
#include "hdtrack/render/shaded.h"
#include "hdtrack/render/varied_body.h"
#include "hdtrack/render/view_camera.h"
#include "progress.h"
#include "synth_scene.h"

namespace hdtrack::app {
namespace {

namespace fs = std::filesystem;

struct SynthArgs {
  std::string mocap, mapping, camera, view, size = "640x480", background, out, truth, landmarks2d, masks, png_frames,
      camera_out, background_out, landmarks_parallel, board;
  std::vector<double> origin_px = {100, 400};
  double px_per_mm = 0.1;
  double square_mm = 25;
  int images = 12;
  double fps = 30, stature_mm = 0, noise = 0, texture = 0.15, mocap_scale = 0, shadow_darkness = 0.5;
  bool shadow = false;
  std::string clothes = "everyday", floor, body = "cones";
  // The scenes real videos have (synth_scene.h): empty / 1 / NaN: none.
  std::string occluder, light_step, second_person, pause, away;
  double light_drift = 1, second_depth_mm = 1500, second_start = NAN;
  unsigned seed = 1;
  int frames = 0, skip_frames = 0, antialias = 2;
  // With --view: the camera's height, pitch, roll and field of view (NaN: the placement's).
  double camera_height_mm = NAN, pitch_deg = NAN, roll_deg = NAN, hfov_deg = NAN, camera_distance_mm = NAN;
};

constexpr double kMinAimedDistanceMm = 2000;  // nearer, a pitched camera cannot frame a walk

// The placed view camera moved to the height, pitch, roll and field of view asked for, its
// yaw kept. It stands --camera-distance from the walk's centre M (horizontally); without it,
// pitched down (more than 1 degree) from above M, where its optical axis passes through M
// (when that is at least 2 m away), else at the placement's distance. Without --hfov the
// focal length scales with the distance, keeping the figure's size.
Camera AdjustViewCamera(const render::ViewPlacement& placement, const SynthArgs& args) {
  const Camera& placed = placement.camera;
  const calib::CameraAttitude attitude = calib::AttitudeOf(placed);
  const double height = std::isnan(args.camera_height_mm) ? attitude.height_mm : args.camera_height_mm;
  const double pitch = std::isnan(args.pitch_deg) ? attitude.pitch_deg : args.pitch_deg;
  const double roll = std::isnan(args.roll_deg) ? attitude.roll_deg : args.roll_deg;
  double distance = placement.distance_mm;
  const double rise = height - placement.target.z();
  const double aimed = pitch > 1 && rise > 0 ? rise / std::tan(pitch * M_PI / 180) : 0;
  if (!std::isnan(args.camera_distance_mm)) distance = args.camera_distance_mm;
  else if (aimed >= kMinAimedDistanceMm) distance = aimed;
  else if (pitch > 1)
    LogWarning("--pitch " + std::to_string(pitch) + " from " + std::to_string(static_cast<int>(height)) +
               " mm would aim at the walk from " + std::to_string(static_cast<int>(aimed)) +
               " mm; the camera stays at the placement's distance (give --camera-distance)");
  const double focal =
      std::isnan(args.hfov_deg) ? placed.fx * distance / placement.distance_mm : calib::FocalFromHfov(args.hfov_deg, placed.width);
  const double yaw = attitude.yaw_deg * M_PI / 180;
  const Eigen::Vector2d axis(-std::sin(yaw), std::cos(yaw));
  const Eigen::Vector2d position = placement.target.head<2>() - distance * axis;
  return calib::AttitudeCamera(placed.width, placed.height, focal, height, pitch, roll, position.x(), position.y(),
                               attitude.yaw_deg);
}

// "3-7, 12, 20-31" (sorted frames), "none" when empty.
std::string DescribeRanges(const std::vector<long>& frames) {
  if (frames.empty()) return "none";
  std::string out;
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    out += (out.empty() ? "" : ", ") + std::to_string(frames[i]) + (j > i ? "-" + std::to_string(frames[j]) : "");
    i = j + 1;
  }
  return out;
}

std::string FramePngName(long frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06ld.png", frame);
  return name;
}

// PNG written under a temporary name, then renamed: a file at its final name is complete.
void WritePng(const fs::path& path, const cv::Mat& image) {
  const fs::path partial = path.parent_path() / ("." + path.filename().string() + ".partial.png");
  if (!cv::imwrite(partial.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw Error(partial.string() + ": cannot write image");
  fs::rename(partial, path);
}

cv::Size ParseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw Error("--size '" + text + "': expected WIDTHxHEIGHT, e.g. 640x480 (16..8192)");
  return {w, h};
}

bool HasExtension(const std::string& path, std::initializer_list<const char*> extensions) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(c));
  for (const char* e : extensions)
    if (ext == e) return true;
  return false;
}

bool IsVideoPath(const std::string& path) { return HasExtension(path, {".mp4", ".avi", ".mov", ".mkv", ".m4v"}); }

// "#RRGGBB", "R,G,B" or a name -> BGR; empty when the text is none of these.
std::optional<cv::Vec3b> ParseColour(const std::string& text) {
  if (text.size() == 7 && text[0] == '#') {
    unsigned value = 0;
    if (std::sscanf(text.c_str() + 1, "%6x", &value) == 1)
      return cv::Vec3b(value & 0xff, (value >> 8) & 0xff, (value >> 16) & 0xff);
  }
  int r = 0, g = 0, b = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d%c", &r, &g, &b, &tail) == 3 && r >= 0 && g >= 0 && b >= 0 && r < 256 &&
      g < 256 && b < 256)
    return cv::Vec3b(b, g, r);
  static const std::pair<const char*, cv::Vec3b> kNames[] = {
      {"black", {0, 0, 0}},   {"white", {255, 255, 255}}, {"grey", {128, 128, 128}}, {"gray", {128, 128, 128}},
      {"green", {60, 150, 60}}, {"blue", {160, 90, 40}},  {"beige", {180, 200, 215}}};
  for (const auto& [name, bgr] : kNames)
    if (text == name) return bgr;
  return std::nullopt;
}

render::Clothes ParseClothes(const std::string& name) {
  if (name == "everyday") return render::Clothes::Everyday;
  if (name == "dark") return render::Clothes::Dark;
  if (name == "parts") return render::Clothes::Parts;
  if (name == "symmetric") return render::Clothes::Symmetric;
  if (name == "plain") return render::Clothes::Plain;
  throw Error("--clothes '" + name + "': expected everyday, dark, parts, symmetric or plain");
}

// The procedural floor (`--floor`): empty = the default blue-grey floor; dark and light
// floors are grey with a fine grain (a rubber or concrete floor's speckle, about 4 grey levels
// RMS at the pixel scale), the texture a shadow leaves visible and clothes cover.
struct FloorTone {
  cv::Vec3f colour;
  float blotch_scale = 1, grain_sigma = 0;
};

FloorTone FloorFromName(const std::string& name) {
  if (name.empty()) return {{120, 135, 150}, 1, 0};
  if (name == "dark") return {{72, 70, 74}, 0.4f, 6};
  if (name == "light") return {{185, 190, 195}, 0.8f, 6};
  throw Error("--floor '" + name + "': expected dark or light");
}

// A seeded empty scene: a wall above the horizon and a floor below it, both with soft
// blotches of colour (low-frequency noise) so that segmentation has texture to cope with.
cv::Mat ProceduralBackground(cv::Size size, const Camera& camera, unsigned seed, const FloorTone& floor) {
  cv::RNG rng(0x9E3779B9u ^ seed);
  cv::Mat image(size, CV_32FC3);
  // Horizon: where the level plane through the camera centre meets the image.
  const Eigen::Vector3d ahead = camera.Centre() + 1e6 * Eigen::Vector3d(camera.rotation(2, 0), camera.rotation(2, 1), 0);
  const double horizon = std::clamp(camera.Project(ahead).y(), 0.0, static_cast<double>(size.height));
  const cv::Vec3f wall(175, 185, 195);
  for (int r = 0; r < size.height; ++r) {
    const bool below = r >= horizon;
    const float t = below ? static_cast<float>((r - horizon) / std::max(1.0, size.height - horizon)) : 0;
    const cv::Vec3f base = below ? floor.colour * (0.85f + 0.3f * t) : wall * (0.9f + 0.1f * static_cast<float>(r / std::max(1.0, horizon)));
    for (int c = 0; c < size.width; ++c) image.at<cv::Vec3f>(r, c) = base;
  }
  // Blotches: mostly brightness, a little colour, a few tens of pixels across.
  const cv::Size coarse(std::max(4, size.width / 24), std::max(4, size.height / 24));
  cv::Mat brightness(coarse, CV_32F), tint(coarse, CV_32FC3);
  rng.fill(brightness, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(14));
  rng.fill(tint, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(4));
  cv::Mat blotches;
  cv::merge(std::vector<cv::Mat>(3, brightness), blotches);
  blotches += tint;
  cv::resize(blotches, blotches, size, 0, 0, cv::INTER_CUBIC);
  cv::GaussianBlur(blotches, blotches, cv::Size(0, 0), std::max(1.5, size.width / 160.0));
  const int floor_top = static_cast<int>(std::ceil(horizon));
  if (floor_top < size.height && (floor.blotch_scale != 1 || floor.grain_sigma > 0)) {
    const cv::Rect below(0, floor_top, size.width, size.height - floor_top);
    blotches(below) *= floor.blotch_scale;
    // Grain: white noise blurred over about a pixel, mostly brightness.
    cv::Mat grain(below.size(), CV_32F);
    rng.fill(grain, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(floor.grain_sigma * 1.6));
    cv::GaussianBlur(grain, grain, cv::Size(0, 0), 0.7);
    cv::Mat grain3;
    cv::merge(std::vector<cv::Mat>(3, grain), grain3);
    blotches(below) += grain3;
  }
  image += blotches;
  cv::Mat out;
  image.convertTo(out, CV_8UC3);
  return out;
}

// The empty scene, frame by frame: a fixed image (given, a colour or procedural) or a
// video's frames, resized to the output size, looping when the video is shorter.
class Background {
 public:
  Background(const std::string& spec, cv::Size size, const Camera& camera, unsigned seed, const std::string& floor)
      : size_(size) {
    if (spec.empty()) {
      still_ = ProceduralBackground(size, camera, seed, FloorFromName(floor));
      description_ = "procedural (seed " + std::to_string(seed) + (floor.empty() ? "" : ", " + floor + " floor") + ")";
    } else if (fs::exists(spec) && IsVideoPath(spec)) {
      video_path_ = spec;
      reader_ = std::make_unique<VideoReader>(spec);
      description_ = "video " + spec;
    } else if (fs::exists(spec)) {
      still_ = cv::imread(spec, cv::IMREAD_COLOR);
      if (still_.empty()) throw Error(spec + ": --background is neither a readable image nor a video");
      description_ = "image " + spec;
      Fit(still_);
    } else if (const auto colour = ParseColour(spec)) {
      still_ = cv::Mat(size, CV_8UC3, cv::Scalar((*colour)[0], (*colour)[1], (*colour)[2]));
      description_ = "colour " + spec;
    } else {
      throw Error("--background '" + spec + "': not an existing image or video file, and not a colour "
                  "(#RRGGBB, R,G,B or black|white|grey|green|blue|beige)");
    }
  }

  const cv::Mat& Next() {
    if (!reader_) return still_;
    if (!reader_->Read(frame_)) {
      if (reader_->FramesRead() == 0) throw Error(video_path_ + ": the background video has no frames");
      reader_ = std::make_unique<VideoReader>(video_path_);  // loop
      if (!reader_->Read(frame_)) throw Error(video_path_ + ": cannot reread the background video");
    }
    Fit(frame_);
    return frame_;
  }
  const std::string& Description() const { return description_; }

 private:
  void Fit(cv::Mat& image) const {
    if (image.size() != size_) cv::resize(image, image, size_, 0, 0, cv::INTER_AREA);
  }
  cv::Size size_;
  cv::Mat still_, frame_;
  std::string video_path_, description_;
  std::unique_ptr<VideoReader> reader_;
};

// Per-frame sensor noise, a function of (seed, frame) only.
void AddNoise(cv::Mat& frame, double sigma, unsigned seed, long index, cv::Mat& noise) {
  if (sigma <= 0) return;
  cv::RNG rng((static_cast<uint64_t>(seed) << 32) ^ (0x85EBCA6Bu * static_cast<uint64_t>(index + 1)));
  noise.create(frame.size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
  cv::Mat sum;
  frame.convertTo(sum, CV_16SC3);
  sum += noise;
  sum.convertTo(frame, CV_8UC3);
}

// Turns the motion about the vertical through the first pelvis so that it walks along
// +x: the direction of the pelvis displacement from the first to the last frame (the
// middle frame's heading when the pelvis moves less than 300 mm).
void TurnToWalkAlongX(PoseSequence& poses) {
  const Eigen::Vector3d first = poses.front().col(J(Joint::Pelvis));
  const double heading = WalkingHeading(poses, 300);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d pivot(first.x(), first.y(), 0);
  for (Pose& pose : poses) pose = (turn * (pose.colwise() - pivot)).colwise() + pivot;
}

// `--body varied`: a person the tracker's cones cannot reproduce, the build drawn by the seed
// (render/varied_body.h); the build is logged, so a figure can say whom it measured.
void DressVariedBody(unsigned seed, double stature, render::Clothes clothes, render::ShadingOptions& shading) {
  const render::PersonBuild build = render::DrawPersonBuild(seed);
  const bool outfit = clothes == render::Clothes::Everyday || clothes == render::Clothes::Dark;
  shading.colours = render::DressForBuild(shading.colours, build, outfit);
  shading.hair_colour = outfit ? render::HairColour(seed) : shading.colours[render::kHeadPiece];
  shading.surface = [build, stature](const Pose& pose, render::BodyMesh& mesh) {
    render::TessellateVariedBody(pose, stature, build, 48, mesh);
  };
  LogInfo("body: varied (seed " + std::to_string(seed) + "): " + render::DescribeBuild(build));
}

// --board: checkerboard images of a known camera (render/board_images.h) into the --out
// folder, board_00.png, ...; --camera-out writes the camera with the first image's
// placement (the frame `calibrate` gives by default: the board plane z = 0).
int RunSynthBoard(const SynthArgs& args) {
  const calib::BoardSize size = calib::ParseBoardSize(args.board);
  const render::BoardPattern board{size.columns, size.rows, args.square_mm};
  const cv::Size image_size = ParseSize(args.size);
  const double hfov = std::isnan(args.hfov_deg) ? 60.0 : args.hfov_deg;
  const double focal = calib::FocalFromHfov(hfov, image_size.width);
  Camera intrinsics = Camera::Pinhole(image_size.width, image_size.height, focal, focal, 0.5 * image_size.width - 0.5 + 3.0,
                                      0.5 * image_size.height - 0.5 - 2.0, Eigen::Matrix3d::Identity(),
                                      Eigen::Vector3d::Zero());
  intrinsics.distortion[0] = -0.06;  // a little barrel distortion, as a phone's lens has after its own correction
  const std::vector<Camera> views = render::BoardViews(intrinsics, board, args.images, args.seed);
  std::filesystem::create_directories(args.out);
  for (size_t i = 0; i < views.size(); ++i) {
    cv::Mat image = render::RenderBoardImage(views[i], board);
    if (args.noise > 0) {
      cv::Mat noise(image.size(), CV_32F);
      cv::theRNG().state = args.seed * 7919 + i;
      cv::randn(noise, 0, args.noise);
      image.convertTo(image, CV_32F);
      image += noise;
      image.convertTo(image, CV_8U);
    }
    char name[32];
    std::snprintf(name, sizeof name, "board_%02zu.png", i);
    const std::string path = (std::filesystem::path(args.out) / name).string();
    if (!cv::imwrite(path, image)) throw Error(path + ": cannot write the image");
  }
  if (!args.camera_out.empty()) SaveCamera(views.front(), args.camera_out);
  LogInfo("wrote " + std::to_string(views.size()) + " images of a " + args.board + " board (" +
          std::to_string(static_cast<int>(args.square_mm)) + " mm squares) to " + args.out + "; camera fx = fy = " +
          std::to_string(focal) + " px, k1 = -0.06" + (args.camera_out.empty() ? "" : ", written to " + args.camera_out));
  return 0;
}

int RunSynth(const SynthArgs& args) {
  if (!args.board.empty()) return RunSynthBoard(args);
  if (args.mocap.empty()) throw Error("synth: --mocap is required (or --board for checkerboard images)");
  if (args.truth.empty()) throw Error("synth: --truth is required with --mocap");
  MocapOptions mocap_options;
  mocap_options.mm_per_unit = args.mocap_scale;
  mocap_options.mapping_file = args.mapping;
  mocap_options.target_fps = args.fps;
  MocapClip clip = LoadBvhClip(args.mocap, mocap_options);
  if (clip.poses.empty()) throw Error(args.mocap + ": no frames");
  if (args.skip_frames > 0) {
    if (static_cast<size_t>(args.skip_frames) >= clip.poses.size())
      throw Error("--skip-frames " + std::to_string(args.skip_frames) + ": " + args.mocap + " has only " +
                  std::to_string(clip.poses.size()) + " frames at " + std::to_string(static_cast<int>(args.fps)) + " fps");
    clip.poses.erase(clip.poses.begin(), clip.poses.begin() + args.skip_frames);
  }
  if (args.frames > 0 && static_cast<size_t>(args.frames) < clip.poses.size()) clip.poses.resize(args.frames);
  if (!args.pause.empty()) {
    const auto [at, frames] = ParsePair("--pause", args.pause);
    if (at != std::floor(at) || frames != std::floor(frames))
      throw Error("--pause '" + args.pause + "': expected whole frames FRAME,N");
    InsertPause(clip.poses, static_cast<long>(at), static_cast<long>(frames));
    LogInfo("pause: the person stands still from frame " + std::to_string(static_cast<long>(at)) + " for " +
            std::to_string(static_cast<long>(frames)) + " frames, then walks on");
  }
  // Out of view: frames [away_from, away_to) show the empty scene; the walk goes on unseen.
  long away_from = -1, away_to = -1;
  if (!args.away.empty()) {
    const auto [at, frames] = ParsePair("--away", args.away);
    if (at != std::floor(at) || frames != std::floor(frames) || at < 0 || frames < 1 ||
        at + frames > static_cast<double>(clip.poses.size()))
      throw Error("--away '" + args.away + "': expected whole frames FRAME,N with N >= 1 inside the walk's " +
                  std::to_string(clip.poses.size()) + " frames");
    away_from = static_cast<long>(at);
    away_to = away_from + static_cast<long>(frames);
    LogInfo("away: the person is out of view in frames " + std::to_string(away_from) + "-" +
            std::to_string(away_to - 1) + " and walks back in where the walk has gone on to");
  }
  Lighting lighting;
  lighting.drift = args.light_drift;
  if (!args.light_step.empty()) {
    const auto [at, gain] = ParsePair("--light-step", args.light_step);
    if (at < 0 || at != std::floor(at) || gain <= 0 || gain > 4)
      throw Error("--light-step '" + args.light_step + "': expected FRAME,GAIN with a whole FRAME >= 0 and 0 < GAIN <= 4");
    lighting.step_frame = static_cast<long>(at);
    lighting.step_gain = gain;
  }

  double stature = clip.stature_mm;
  if (args.stature_mm > 0) {
    if (args.stature_mm < kMinStatureMm || args.stature_mm > kMaxStatureMm)
      throw Error("--stature-mm " + std::to_string(args.stature_mm) + ": expected an adult stature in " +
                  std::to_string(static_cast<int>(kMinStatureMm)) + ".." + std::to_string(static_cast<int>(kMaxStatureMm)) +
                  " mm");
    const double scale = args.stature_mm / clip.stature_mm;
    for (Pose& pose : clip.poses) pose *= scale;
    stature = args.stature_mm;
  }
  std::optional<ImageProjection> parallel_landmarks;
  if (!args.landmarks_parallel.empty()) {
    const auto view = ParallelViewFromName(args.landmarks_parallel);
    if (!view) throw Error("--landmarks-parallel: expected side or front, got '" + args.landmarks_parallel + "'");
    if (args.landmarks2d.empty()) throw Error("--landmarks-parallel needs --landmarks2d FILE");
    if (args.origin_px.size() != 2) throw Error("--origin-px: expected two numbers U,V");
    parallel_landmarks = ImageProjection::Parallel(*view, args.px_per_mm, {args.origin_px[0], args.origin_px[1]});
    TurnToWalkAlongX(clip.poses);
  }

  Camera camera;
  if (!args.camera.empty()) {
    camera = LoadCamera(args.camera);
    LogInfo("camera: " + args.camera + " (" + std::to_string(camera.width) + "x" + std::to_string(camera.height) + ")");
  } else {
    const cv::Size size = ParseSize(args.size);
    const render::ViewPlacement placement =
        render::PlaceViewCamera(render::ParseViewAngle(args.view.empty() ? "side" : args.view), clip.poses, size.width,
                                size.height, stature);
    camera = placement.camera;
    if (!std::isnan(args.camera_height_mm) || !std::isnan(args.pitch_deg) || !std::isnan(args.roll_deg) ||
        !std::isnan(args.hfov_deg) || !std::isnan(args.camera_distance_mm)) {
      camera = AdjustViewCamera(placement, args);
      const calib::CameraAttitude a = calib::AttitudeOf(camera);
      char line[256];
      std::snprintf(line, sizeof line, "camera: %.0f mm high, pitch %.1f deg, roll %.1f deg, f = %.0f px (%.1f deg "
                    "horizontally)", a.height_mm, a.pitch_deg, a.roll_deg, camera.fx,
                    calib::HfovFromFocal(camera.fx, camera.width));
      LogInfo(line);
    }
    char line[256];
    std::snprintf(line, sizeof line, "camera: %s view, %.2f m from the walk's centre, f = %.0f px, figure %.0f %% of the "
                  "image height there", args.view.empty() ? "side" : args.view.c_str(), placement.distance_mm / 1000,
                  camera.fx, 100 * placement.figure_fraction);
    LogInfo(line);
    if (placement.figure_fraction < 0.59)
      LogInfo("note: the walk is too long for a 60 % figure in this view; the figure is smaller so that every frame "
              "stays in view (--frames renders part of the walk)");
  }
  const cv::Size size(camera.width, camera.height);

  render::ShadingOptions shading;
  shading.shadow = args.shadow;
  shading.texture = args.texture;
  shading.texture_seed = args.seed;
  shading.supersampling = args.antialias;
  const render::Clothes clothes = ParseClothes(args.clothes);
  shading.colours = render::ClothesColours(clothes, args.seed);
  render::BodyShape shape;
  shape.stature_mm = stature;
  if (args.body == "varied") DressVariedBody(args.seed, stature, clothes, shading);
  else if (args.body != "cones") throw Error("--body '" + args.body + "': expected cones or varied");
  render::ShadedRenderer renderer(camera, shape, shading);
  std::optional<Occluder> occluder;
  if (!args.occluder.empty()) {
    occluder = MakeOccluder(ParseOccluder(args.occluder), camera, clip.poses);
    LogInfo("occluder: a " + args.occluder + " between the camera and the walk's middle, " +
            std::to_string(cv::countNonZero(occluder->mask)) + " pixels");
  }
  // The second person: its walk turned to cross the first one's middle, its own outfit.
  std::vector<std::optional<Pose>> second_poses;
  std::unique_ptr<render::ShadedRenderer> second_renderer;
  if (!args.second_person.empty()) {
    MocapClip second = LoadBvhClip(args.second_person, mocap_options);
    if (args.stature_mm > 0)
      for (Pose& pose : second.poses) pose *= args.stature_mm / clip.stature_mm;
    const double start = std::isnan(args.second_start)
                             ? static_cast<double>(clip.poses.size() / 2) - static_cast<double>(second.poses.size() / 2)
                             : args.second_start;
    second_poses = SecondWalker(second.poses, clip.poses, camera, args.second_depth_mm, std::lround(start));
    render::ShadingOptions second_shading = shading;
    second_shading.colours = render::ClothesColours(render::Clothes::Everyday, args.seed + 7);
    second_shading.texture_seed = args.seed + 7;
    render::BodyShape second_shape;
    second_shape.stature_mm = args.stature_mm > 0 ? args.stature_mm : second.stature_mm;
    second_renderer = std::make_unique<render::ShadedRenderer>(camera, second_shape, second_shading);
    const auto first_in = std::find_if(second_poses.begin(), second_poses.end(), [](const auto& p) { return p.has_value(); });
    const auto last_in = std::find_if(second_poses.rbegin(), second_poses.rend(), [](const auto& p) { return p.has_value(); });
    if (first_in == second_poses.end()) throw Error("--second-start: the second person's walk falls outside the video");
    LogInfo("second person: " + args.second_person + ", " + std::to_string(static_cast<long>(args.second_depth_mm)) +
            " mm " + (args.second_depth_mm >= 0 ? "behind" : "in front of") + " the first, frames " +
            std::to_string(first_in - second_poses.begin()) + "-" +
            std::to_string(static_cast<long>(second_poses.size()) - 1 - (last_in - second_poses.rbegin())));
  }
  if (!args.floor.empty() && !args.background.empty())
    throw Error("--floor sets the procedural background's floor: it cannot be used with --background");
  Background background(args.background, size, camera, args.seed, args.floor);

  if (!args.masks.empty()) fs::create_directories(args.masks);
  if (!args.png_frames.empty()) fs::create_directories(args.png_frames);
  VideoWriter video(args.out, args.fps, size);
  TrackCsvWriter truth(args.truth);
  std::optional<LandmarksCsvWriter> landmarks;
  if (!args.landmarks2d.empty()) landmarks.emplace(args.landmarks2d);
  std::unique_ptr<VideoWriter> background_video;
  if (!args.background_out.empty() && IsVideoPath(args.background_out))
    background_video = std::make_unique<VideoWriter>(args.background_out, args.fps, size);

  LogInfo("motion: " + args.mocap + " (" + clip.convention + ", " + std::to_string(clip.poses.size()) + " frames at " +
          std::to_string(static_cast<int>(std::lround(args.fps))) + " fps, stature " +
          std::to_string(static_cast<int>(std::lround(stature))) + " mm); background: " + background.Description());

  render::ShadedLayers layers, second_layers;
  cv::Mat frame, clean_first, noise, empty_scene, composed, visible;
  const long total = static_cast<long>(clip.poses.size());
  std::vector<long> hidden_frames;  // frames where the occluder or the second person hides part of the first
  Progress progress("synth", static_cast<long>(clip.poses.size()));
  InterruptGuard guard;
  for (size_t k = 0; k < clip.poses.size() && !Interrupted(); ++k) {
    const long index = static_cast<long>(k);
    const Pose& pose = clip.poses[k];
    const cv::Mat& scene = background.Next();
    const double gain = lighting.Gain(index, total);
    if (k == 0 || background_video) {
      // The empty scene as filmed: the occluder stands in it, under the same light.
      scene.copyTo(empty_scene);
      if (occluder) DrawOccluder(*occluder, empty_scene);
      ApplyGain(gain, empty_scene);
      if (k == 0) clean_first = empty_scene.clone();
    }
    if (background_video) {
      AddNoise(empty_scene, args.noise, args.seed ^ 0x5bd1e995u, index, noise);
      background_video->Write(empty_scene);
    }
    const double darkness = args.shadow ? args.shadow_darkness : 0;
    const bool away = index >= away_from && index < away_to;
    renderer.Render(pose, layers);
    if (away) {  // nothing of the person, not even the shadow
      layers.colour.setTo(0);
      layers.coverage.setTo(0);
      if (!layers.shadow.empty()) layers.shadow.setTo(0);
    }
    const bool second = second_renderer && second_poses[k].has_value();
    if (second) {
      second_renderer->Render(*second_poses[k], second_layers);
      const bool behind = args.second_depth_mm >= 0;
      render::ShadedRenderer::Composite(scene, behind ? second_layers : layers, darkness, composed);
      render::ShadedRenderer::Composite(composed, behind ? layers : second_layers, darkness, frame);
    } else {
      render::ShadedRenderer::Composite(scene, layers, darkness, frame);
    }
    if (occluder) DrawOccluder(*occluder, frame);
    ApplyGain(gain, frame);
    // The first person's visible pixels: the occluder and a second person in front hide some.
    visible = layers.Mask();
    if (occluder || second) {
      const int full = cv::countNonZero(visible);
      if (occluder) visible.setTo(0, occluder->mask);
      if (second && args.second_depth_mm < 0) visible.setTo(0, second_layers.Mask());
      if (cv::countNonZero(visible) < full) hidden_frames.push_back(index);
    }
    AddNoise(frame, args.noise, args.seed, index, noise);
    video.Write(frame);
    if (!args.png_frames.empty()) WritePng(fs::path(args.png_frames) / FramePngName(index), frame);
    if (!args.masks.empty()) WritePng(fs::path(args.masks) / FramePngName(index), visible);

    TrackRow row;
    row.frame = index;
    row.time_s = index / args.fps;
    row.status = away ? TrackStatus::NoPerson : TrackStatus::Ok;
    if (!away) row.pose = pose;
    truth.Write(row);
    if (landmarks && away) {
      landmarks->Write(LandmarkRow{.frame = index});  // nothing seen
    } else if (landmarks) {
      LandmarkRow lm;
      lm.frame = index;
      if (parallel_landmarks)
        parallel_landmarks->ProjectPose(pose, lm.uv);
      else
        for (int j = 0; j < kNumJoints; ++j) lm.uv.col(j) = camera.Project(pose.col(j));
      landmarks->Write(lm);
    }
    progress.Update(index + 1);
  }
  progress.Finish();
  if (occluder || second_renderer) LogInfo("the first person is partly hidden in frames " + DescribeRanges(hidden_frames));
  video.Close();
  truth.Close();
  if (landmarks) landmarks->Close();
  if (background_video) background_video->Close();
  if (!args.camera_out.empty()) SaveCamera(camera, args.camera_out);
  if (!args.background_out.empty() && !background_video && !clean_first.empty())
    WritePng(args.background_out, clean_first);
  const bool interrupted = Interrupted();
  if (interrupted) LogWarning("synth: interrupted; every finished frame is kept");
  LogInfo("wrote " + video.FinalPath() + ", " + args.truth + (args.masks.empty() ? "" : ", masks in " + args.masks));
  return interrupted ? kInterruptedExit : 0;
}

}  // namespace

Command RegisterSynth(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cli = app.add_subcommand(
      "synth", "Render a shaded figure (cones and sphere, or --body varied) driven by a BVH walk over a background: video, truth CSV, "
               "2D landmarks, masks, camera and clean background (the test-data generator)");
  auto* mocap = cli->add_option("--mocap", args->mocap, "BVH walk (CMU, Bandai Namco, Mixamo, LAFAN1 or --mapping)")
                    ->check(CLI::ExistingFile);
  auto* board = cli->add_option("--board", args->board,
                                "Instead of a walk: checkerboard images of a known camera (inner corners WxH, e.g. 9x6) "
                                "into the --out folder, for `hdtrack calibrate --images`; --camera-out writes the camera")
                    ->excludes(mocap);
  cli->add_option("--square", args->square_mm, "With --board: the square size, mm")->capture_default_str()->check(CLI::PositiveNumber);
  cli->add_option("--images", args->images, "With --board: how many images (views of the board)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cli->add_option("--mapping", args->mapping, "Joint-name mapping file for other BVH conventions")
      ->check(CLI::ExistingFile);
  cli->add_option("--mocap-scale", args->mocap_scale, "Millimetres per BVH unit (default: detected from stature)")
      ->check(CLI::PositiveNumber);
  auto* camera = cli->add_option("--camera", args->camera, "camera.yml to film with (its image size is used)")
                     ->check(CLI::ExistingFile);
  cli->add_option("--view", args->view, "Place a camera: side, front or oblique:DEG (default side)")->excludes(camera);
  for (auto [name, value, what] : {std::tuple{"--camera-height", &args->camera_height_mm, "mm above the floor"},
                                   std::tuple{"--pitch", &args->pitch_deg, "degrees down"},
                                   std::tuple{"--roll", &args->roll_deg, "degrees (right side down)"},
                                   std::tuple{"--hfov", &args->hfov_deg, "degrees, horizontal field of view"},
                                   std::tuple{"--camera-distance", &args->camera_distance_mm,
                                              "horizontal distance from the walk's centre, mm"}})
    cli->add_option(name, *value, std::string("With --view: the camera's ") + what +
                                      " (a pitched camera stands where it looks at the walk's centre)")
        ->excludes(camera);
  cli->add_option("--size", args->size, "Image size WIDTHxHEIGHT with --view")->capture_default_str();
  cli->add_option("--fps", args->fps, "Frames per second (the motion is resampled)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 240.0));
  cli->add_option("--frames", args->frames, "Render only the first N frames (0 = all)")->check(CLI::NonNegativeNumber);
  cli->add_option("--skip-frames", args->skip_frames, "Start N frames into the motion (after resampling to --fps)")
      ->check(CLI::NonNegativeNumber);
  cli->add_option("--stature-mm", args->stature_mm, "Scale the motion uniformly to this stature");
  cli->add_option("--background", args->background,
                  "Empty scene: an image, a video, or a colour (#RRGGBB, R,G,B, or a name); default procedural");
  cli->add_option("--noise", args->noise, "Gaussian sensor noise, sigma in grey levels")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  cli->add_option("--texture", args->texture, "Surface texture contrast on the figure (0 = flat colours)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cli->add_option("--clothes", args->clothes,
                  "What the figure wears: everyday (shirt, trousers, shoes and skin, left and right alike; the "
                  "outfit drawn by --seed), dark (black top and trousers), parts (each part its own colour, "
                  "left blue, right red), symmetric (part colours, left and right limbs alike) or plain (one colour)")
      ->capture_default_str()
      ->check(CLI::IsMember({"everyday", "dark", "parts", "symmetric", "plain"}));
  cli->add_option("--body", args->body,
                  "The figure's body: cones (the tracker's own cones and sphere) or varied (smooth superquadric "
                  "limbs and trunk, hands, shoes, hair, wide trousers or a skirt, a build drawn by --seed: a "
                  "person the tracker's model does not have; the joints are the same)")
      ->capture_default_str()
      ->check(CLI::IsMember({"cones", "varied"}));
  cli->add_option("--floor", args->floor,
                  "Procedural floor: dark or light grey with a fine grain (default: today's blue-grey floor)")
      ->check(CLI::IsMember({"dark", "light"}));
  cli->add_flag("--shadow", args->shadow, "Cast a shadow on the ground z = 0");
  cli->add_option("--occluder", args->occluder,
                  "A static box in front of the walk's middle, part of the empty scene (and of --background-out): "
                  "pillar (300 x 300 mm, 2.5 m high) or table (1.4 m x 0.7 m, 0.75 m high: it hides the legs); "
                  "--masks then hold the person's visible pixels")
      ->check(CLI::IsMember({"pillar", "table"}));
  cli->add_option("--light-step", args->light_step,
                  "FRAME,GAIN: from FRAME on, every pixel (scene and person) times GAIN, e.g. 150,0.7")
      ->type_name("FRAME,GAIN");
  cli->add_option("--light-drift", args->light_drift,
                  "Slow lighting change: the gain on every pixel goes linearly from 1 at the first frame to this at the last")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 4.0));
  cli->add_option("--second-person", args->second_person,
                  "BVH walk of a second person, turned to walk the other way through the middle of the first walk "
                  "(its own outfit; not in the truth; --masks hold the first person's visible pixels)")
      ->check(CLI::ExistingFile);
  cli->add_option("--second-depth", args->second_depth_mm,
                  "With --second-person: mm further from the camera than the first walk (negative: in front of it)")
      ->capture_default_str();
  cli->add_option("--second-start", args->second_start,
                  "With --second-person: the frame its walk starts (default: the two walks' middles meet)");
  cli->add_option("--pause", args->pause,
                  "FRAME,N: the person stands still in frame FRAME's pose for N more frames, then walks on")
      ->type_name("FRAME,N");
  cli->add_option("--away", args->away,
                  "FRAME,N: the person is out of view for N frames from FRAME (the empty scene; the truth says "
                  "no_person) and comes back where the walk has gone on to")
      ->type_name("FRAME,N");
  cli->add_option("--shadow-darkness", args->shadow_darkness, "Share of light the shadow removes")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cli->add_option("--antialias", args->antialias, "Supersampling per pixel side (1 = no anti-aliasing)")
      ->capture_default_str()
      ->check(CLI::Range(1, 4));
  cli->add_option("--seed", args->seed, "Seed of the background, outfit, texture, noise and the varied body's build")->capture_default_str();
  cli->add_option("--out", args->out, "Output video (.mp4; .avi for MJPG); with --board, a folder")->required();
  cli->add_option("--truth", args->truth, "Truth CSV (SPEC section 4 columns); required with --mocap")->excludes(board);
  cli->add_option("--landmarks2d", args->landmarks2d, "2D landmarks CSV (pixels)");
  cli->add_option("--landmarks-parallel", args->landmarks_parallel,
                  "Write --landmarks2d in a parallel side|front view (paper section 4.1) instead of the camera's; "
                  "the motion is first turned to walk along +x (truth and video too)")
      ->check(CLI::IsMember({"side", "front"}));
  cli->add_option("--px-per-mm", args->px_per_mm, "With --landmarks-parallel: the view's scale")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cli->add_option("--origin-px", args->origin_px, "With --landmarks-parallel: pixel of the world origin, U,V")
      ->expected(2)
      ->delimiter(',')
      ->capture_default_str();
  cli->add_option("--masks", args->masks, "Folder for per-frame masks 000000.png, ... (255 = person)");
  cli->add_option("--png-frames", args->png_frames, "Folder for the frames as lossless PNGs as well");
  cli->add_option("--camera-out", args->camera_out, "Write the camera used (camera.yml)");
  cli->add_option("--background-out", args->background_out,
                  "Write the clean background: a PNG (first background frame, no noise) or, with a video extension, "
                  "the empty scene as video with its own sensor noise");
  return {cli, [args] { return RunSynth(*args); }};
}

}  // namespace hdtrack::app
