// hdtrack_annotate: hand annotation of joints in video frames, and a track judged against them.
//   grid  --video V --frame N --out P [--crop X,Y,W,H] [--zoom Z] [--step S]
//         the frame (or a crop of it, enlarged) with a pixel grid labelled in frame coordinates,
//         to read joint positions off with an image viewer
//   check --video V --annotations CSV --frame N --out P [--crop ...] [--zoom Z] [--track T --camera C]
//         the annotations drawn back onto the frame (and the track's joints projected beside them)
//   sheet --video V --frames N1,N2,... --out P [--crop X,Y,W,H] [--columns C] [--tile-width W]
//         a contact sheet: the given frames side by side, each labelled with its number
//   eval  --annotations CSV --track T --camera C [--masks DIR --frames A:B] [--json OUT]
//         the 2D error in % of the figure height, legs, mask coverage (annotation_eval.h)
// The annotation CSV is the 2D landmarks CSV of SPEC section 4 (tests/data/README.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "annotation_eval.h"
#include "hdtrack/core/util/error.h"

namespace hdtrack::annotate {
namespace {

struct View {
  cv::Rect crop;  // in frame pixels; empty: the whole frame
  double zoom = 1;
  int step = 10;  // grid spacing in frame pixels (labels every 5 steps)
};

cv::Mat ReadFrame(const std::string& path, long frame) {
  cv::VideoCapture video(path);
  if (!video.isOpened()) throw Error(path + ": cannot open the video");
  // Sequential decoding: seeking in H.264 is not frame-exact with every backend.
  for (long i = 0; i < frame; ++i)
    if (!video.grab()) throw Error(path + ": the video ends before frame " + std::to_string(frame));
  cv::Mat image;
  if (!video.read(image)) throw Error(path + ": the video ends before frame " + std::to_string(frame));
  return image;
}

cv::Rect ParseCrop(const std::string& text, const cv::Size& frame_size) {
  if (text.empty()) return {0, 0, frame_size.width, frame_size.height};
  cv::Rect rect;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d", &rect.x, &rect.y, &rect.width, &rect.height) != 4 ||
      rect.width <= 0 || rect.height <= 0)
    throw Error("--crop " + text + ": expected X,Y,W,H in frame pixels");
  return rect & cv::Rect(0, 0, frame_size.width, frame_size.height);
}

cv::Point2d ToView(const View& view, const Eigen::Vector2d& uv) {
  return {(uv.x() - view.crop.x + 0.5) * view.zoom, (uv.y() - view.crop.y + 0.5) * view.zoom};
}

cv::Mat Enlarge(const cv::Mat& frame, const View& view) {
  cv::Mat out;
  cv::resize(frame(view.crop), out, cv::Size(), view.zoom, view.zoom, cv::INTER_NEAREST);
  return out;
}

// Grid lines every `step` frame pixels, stronger and labelled every 5 steps.
void DrawGrid(cv::Mat& image, const View& view) {
  const auto line = [&](cv::Point a, cv::Point b, bool major) {
    cv::line(image, a, b, major ? cv::Scalar(0, 255, 255) : cv::Scalar(0, 160, 0), 1);
  };
  const auto label = [&](const std::string& text, cv::Point at) {
    cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 3);
    cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 255, 255), 1);
  };
  const int first_u = (view.crop.x + view.step - 1) / view.step * view.step;
  for (int u = first_u; u < view.crop.x + view.crop.width; u += view.step) {
    const int x = static_cast<int>((u - view.crop.x) * view.zoom);
    const bool major = u % (5 * view.step) == 0;
    line({x, 0}, {x, image.rows - 1}, major);
    if (major) label(std::to_string(u), {x + 2, 10}), label(std::to_string(u), {x + 2, image.rows - 4});
  }
  const int first_v = (view.crop.y + view.step - 1) / view.step * view.step;
  for (int v = first_v; v < view.crop.y + view.crop.height; v += view.step) {
    const int y = static_cast<int>((v - view.crop.y) * view.zoom);
    const bool major = v % (5 * view.step) == 0;
    line({0, y}, {image.cols - 1, y}, major);
    if (major) label(std::to_string(v), {2, y - 2}), label(std::to_string(v), {image.cols - 30, y - 2});
  }
}

cv::Scalar SideColour(int joint, bool track) {
  const std::string_view name = JointName(joint);
  if (track) return name[0] == 'l' && name[1] == '_' ? cv::Scalar(255, 0, 255) : cv::Scalar(180, 0, 90);
  if (name.substr(0, 2) == "l_") return cv::Scalar(255, 200, 0);  // the person's left: light blue
  if (name.substr(0, 2) == "r_") return cv::Scalar(0, 120, 255);  // right: orange
  return cv::Scalar(0, 255, 0);
}

std::string ShortName(int joint) {
  const std::string name(JointName(joint));
  if (name.size() > 2 && name[1] == '_') return std::string(1, name[0]) + char(std::toupper(name[2])) + name.substr(3, 1);
  return name.substr(0, 2);
}

void DrawFigure(cv::Mat& image, const View& view, const Landmarks2d& uv, bool track) {
  for (const Bone& bone : Bones()) {
    if (std::isnan(uv(0, bone.parent)) || std::isnan(uv(0, bone.child))) continue;
    cv::line(image, ToView(view, uv.col(bone.parent)), ToView(view, uv.col(bone.child)), SideColour(bone.child, track),
             1, cv::LINE_AA);
  }
  for (int j = 0; j < kNumJoints; ++j) {
    if (std::isnan(uv(0, j))) continue;
    const cv::Point2d at = ToView(view, uv.col(j));
    cv::circle(image, at, 3, SideColour(j, track), track ? 1 : -1, cv::LINE_AA);
    if (!track) cv::putText(image, ShortName(j), at + cv::Point2d(5, -3), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                            SideColour(j, track), 1, cv::LINE_AA);
  }
}

const LandmarkRow& FindAnnotation(const std::vector<LandmarkRow>& rows, long frame, const std::string& path) {
  for (const auto& row : rows)
    if (row.frame == frame) return row;
  throw Error(path + ": no annotation for frame " + std::to_string(frame));
}

void Write(const std::string& path, const cv::Mat& image) {
  if (!cv::imwrite(path, image)) throw Error(path + ": cannot write the image");
  std::cout << path << "\n";
}

struct Args {
  std::string video, out, crop, annotations, track, camera, masks, frames, json;
  long frame = 0;
  double zoom = 1;
  int step = 10;
  std::vector<long> sheet_frames;
  int columns = 4, tile_width = 480;
};

View MakeView(const Args& args, const cv::Size& frame_size) {
  return {ParseCrop(args.crop, frame_size), args.zoom, args.step};
}

void RunGrid(const Args& args) {
  const cv::Mat frame = ReadFrame(args.video, args.frame);
  const View view = MakeView(args, frame.size());
  cv::Mat image = Enlarge(frame, view);
  DrawGrid(image, view);
  Write(args.out, image);
}

void RunCheck(const Args& args) {
  const cv::Mat frame = ReadFrame(args.video, args.frame);
  const View view = MakeView(args, frame.size());
  cv::Mat image = Enlarge(frame, view);
  if (!args.track.empty()) {
    if (args.camera.empty()) throw Error("check --track needs --camera (the camera the track used)");
    const Camera camera = LoadCamera(args.camera);
    for (const auto& row : ReadTrackCsv(args.track)) {
      if (row.frame != args.frame || !row.pose) continue;
      Landmarks2d uv;
      for (int j = 0; j < kNumJoints; ++j) uv.col(j) = camera.Project(row.pose->col(j));
      DrawFigure(image, view, uv, true);
    }
  }
  DrawFigure(image, view, FindAnnotation(ReadLandmarksCsv(args.annotations), args.frame, args.annotations).uv, false);
  Write(args.out, image);
}

// Frames read in one pass, scaled to tiles of one width, laid out in rows of `columns`.
void RunSheet(const Args& args) {
  std::vector<long> wanted = args.sheet_frames;
  std::sort(wanted.begin(), wanted.end());
  if (wanted.empty()) throw Error("sheet: --frames lists no frame");
  cv::VideoCapture video(args.video);
  if (!video.isOpened()) throw Error(args.video + ": cannot open the video");
  std::vector<cv::Mat> tiles;
  cv::Mat frame;
  for (long index = 0; tiles.size() < wanted.size() && video.read(frame); ++index) {
    if (index != wanted[tiles.size()]) continue;
    const cv::Mat part = frame(ParseCrop(args.crop, frame.size()));
    cv::Mat tile;
    cv::resize(part, tile, cv::Size(), double(args.tile_width) / part.cols, double(args.tile_width) / part.cols,
               cv::INTER_AREA);
    cv::putText(tile, "frame " + std::to_string(index), {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3);
    cv::putText(tile, "frame " + std::to_string(index), {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1);
    tiles.push_back(tile);
  }
  if (tiles.size() < wanted.size())
    throw Error(args.video + ": the video ends before frame " + std::to_string(wanted[tiles.size()]));
  const int columns = std::max(1, args.columns), rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * tiles[0].rows, columns * tiles[0].cols, CV_8UC3, cv::Scalar(40, 40, 40));
  for (size_t i = 0; i < tiles.size(); ++i)
    tiles[i].copyTo(sheet(cv::Rect(int(i % columns) * tiles[0].cols, int(i / columns) * tiles[0].rows, tiles[0].cols,
                                   tiles[0].rows)));
  Write(args.out, sheet);
}

void RunEval(const Args& args) {
  const auto annotations = ReadLandmarksCsv(args.annotations);
  const AnnotationErrors errors = CompareWithAnnotations(annotations, ReadTrackCsv(args.track), LoadCamera(args.camera));
  std::optional<SegmentationCoverage> coverage;
  if (!args.masks.empty()) {
    long first = 0, last = -1;
    if (std::sscanf(args.frames.c_str(), "%ld:%ld", &first, &last) != 2 || last < first)
      throw Error("--frames " + args.frames + ": expected A:B, the frames the person is in (with --masks)");
    coverage = MeasureSegmentation(annotations, args.masks, first, last);
  }
  std::cout << Summary(errors, coverage);
  if (!args.json.empty()) {
    std::ofstream(args.json) << Json(errors, coverage) << "\n";
    std::cout << "figures: " << args.json << "\n";
  }
}

}  // namespace
}  // namespace hdtrack::annotate

int main(int argc, char** argv) {
  using namespace hdtrack::annotate;
  CLI::App cli{"Hand annotation of joints in video frames (tests/data/README.md), and a track judged against them"};
  cli.require_subcommand(1);
  Args args;
  const auto add_view = [&](CLI::App* sub) {
    sub->add_option("--video", args.video, "The video")->required()->check(CLI::ExistingFile);
    sub->add_option("--frame", args.frame, "Frame number, from 0")->required();
    sub->add_option("--out", args.out, "PNG to write")->required();
    sub->add_option("--crop", args.crop, "X,Y,W,H: the part of the frame to show (frame pixels)");
    sub->add_option("--zoom", args.zoom, "Enlargement (nearest neighbour)")->capture_default_str();
    sub->add_option("--step", args.step, "Grid spacing, frame pixels")->capture_default_str();
  };
  auto* grid = cli.add_subcommand("grid", "A frame with a labelled pixel grid");
  add_view(grid);
  auto* check = cli.add_subcommand("check", "Annotations (and optionally a track) drawn onto the frame");
  add_view(check);
  check->add_option("--annotations", args.annotations, "Annotation CSV")->required()->check(CLI::ExistingFile);
  check->add_option("--track", args.track, "track.csv whose joints to draw as well")->check(CLI::ExistingFile);
  check->add_option("--camera", args.camera, "camera.yml the track used")->check(CLI::ExistingFile);
  auto* sheet = cli.add_subcommand("sheet", "A contact sheet of some frames of a video");
  sheet->add_option("--video", args.video, "The video")->required()->check(CLI::ExistingFile);
  sheet->add_option("--frames", args.sheet_frames, "Frame numbers, comma-separated")->required()->delimiter(',');
  sheet->add_option("--out", args.out, "PNG to write")->required();
  sheet->add_option("--crop", args.crop, "X,Y,W,H: the part of each frame to show (frame pixels)");
  sheet->add_option("--columns", args.columns, "Tiles per row")->capture_default_str();
  sheet->add_option("--tile-width", args.tile_width, "Width of a tile in pixels")->capture_default_str();
  auto* eval = cli.add_subcommand("eval", "2D error of a track against the annotations, and mask coverage");
  eval->add_option("--annotations", args.annotations, "Annotation CSV")->required()->check(CLI::ExistingFile);
  eval->add_option("--track", args.track, "track.csv")->required()->check(CLI::ExistingFile);
  eval->add_option("--camera", args.camera, "camera.yml the track used")->required()->check(CLI::ExistingFile);
  eval->add_option("--masks", args.masks, "hdtrack segment --out DIR: joints in the mask, whole-person frames")
      ->check(CLI::ExistingDirectory);
  eval->add_option("--frames", args.frames, "A:B, the frames the person is in (with --masks)");
  eval->add_option("--json", args.json, "Write the figures as JSON");
  CLI11_PARSE(cli, argc, argv);
  try {
    if (grid->parsed()) RunGrid(args);
    if (check->parsed()) RunCheck(args);
    if (sheet->parsed()) RunSheet(args);
    if (eval->parsed()) RunEval(args);
  } catch (const std::exception& e) {
    std::cerr << "hdtrack_annotate: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
