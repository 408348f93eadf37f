#include "hdtrack/calibration/calibrate.h"

#include <filesystem>
#include <numeric>

#include "hdtrack/core/util/error.h"

namespace hdtrack::calib {
namespace {

double ViewRms(const Camera& camera, const View& view) { return MeasureErrors(camera, view.points).distorted_px.rms; }

std::vector<View> AllBut(const std::vector<View>& views, std::size_t held_out) {
  std::vector<View> rest;
  for (std::size_t i = 0; i < views.size(); ++i)
    if (i != held_out) rest.push_back(views[i]);
  return rest;
}

double HeldOutRms(Method method, const std::vector<View>& views, std::size_t held_out, const CalibrationSetup& setup) {
  const std::vector<View> rest = AllBut(views, held_out);
  const View& view = views[held_out];
  if (method == Method::kZhang) {
    ZhangResult z = CalibrateZhang(rest, setup.width, setup.height);
    z.poses = {EstimateZhangPose(view, z)};
    return ViewRms(z.CameraForView(0, setup.width, setup.height), view);
  }
  TsaiResult t = CalibrateTsai(rest, setup.sensor, setup.tsai);
  t.poses = {EstimateTsaiPose(view, t.intrinsics, setup.tsai.objective)};
  return ViewRms(t.CameraForView(0, setup.width, setup.height), view);
}

}  // namespace

const char* MethodName(Method method) { return method == Method::kTsai ? "tsai" : "zhang"; }

double MethodReport::HeldOutMeanPx() const {
  if (held_out_rms_px.empty()) return -1;
  return std::accumulate(held_out_rms_px.begin(), held_out_rms_px.end(), 0.0) / held_out_rms_px.size();
}

MethodReport Calibrate(Method method, const std::vector<View>& views, const CalibrationSetup& setup) {
  if (setup.width <= 0 || setup.height <= 0) throw Error("calibration: the image size is unknown");
  MethodReport report;
  report.method = method;
  if (method == Method::kZhang) {
    report.zhang = CalibrateZhang(views, setup.width, setup.height);
    for (std::size_t i = 0; i < views.size(); ++i)
      report.cameras.push_back(report.zhang->CameraForView(i, setup.width, setup.height));
  } else {
    if (setup.willson && views.size() != 1) throw Error("Willson's procedure calibrates from exactly one view");
    report.tsai = setup.willson ? CalibrateTsaiWillson(views[0], setup.sensor) : CalibrateTsai(views, setup.sensor, setup.tsai);
    for (std::size_t i = 0; i < views.size(); ++i)
      report.cameras.push_back(report.tsai->CameraForView(i, setup.width, setup.height));
  }
  for (std::size_t i = 0; i < views.size(); ++i) report.per_view.push_back(MeasureErrors(report.cameras[i], views[i].points));
  report.overall = MeasureErrors(report.cameras, views);
  for (Camera& c : report.cameras) c.reprojection_rms_px = report.overall.distorted_px.rms;
  if (setup.leave_one_out) {
    if (views.size() < 3) throw Error("leave-one-out needs at least 3 views, found " + std::to_string(views.size()));
    for (std::size_t i = 0; i < views.size(); ++i) report.held_out_rms_px.push_back(HeldOutRms(method, views, i, setup));
  }
  return report;
}

BoardSet DetectBoards(const std::vector<std::string>& images, BoardSize board, double square_mm) {
  if (images.empty()) throw Error("no images given");
  if (!(square_mm > 0)) throw Error("the square size must be positive (mm)");
  BoardSet set;
  for (const std::string& path : images) {
    BoardDetection d = DetectCheckerboard(path, board);
    if (d.found && set.width == 0) {  // the first image with a board sets the size
      set.width = d.width;
      set.height = d.height;
    }
    if (d.found && (d.width != set.width || d.height != set.height)) {
      d.found = false;
      d.reason = "image size " + std::to_string(d.width) + "x" + std::to_string(d.height) + " differs from " +
                 std::to_string(set.width) + "x" + std::to_string(set.height);
    }
    if (d.found) {
      set.views.push_back(BoardView(d, board, square_mm));
      set.view_image.push_back(set.detections.size());
    }
    set.detections.push_back(std::move(d));
  }
  if (set.views.empty()) {
    std::string message = "no checkerboard with " + std::to_string(board.columns) + "x" + std::to_string(board.rows) +
                          " inner corners in any of the " + std::to_string(images.size()) + " images:";
    for (const BoardDetection& d : set.detections) message += "\n  " + d.path + ": " + d.reason;
    throw Error(message);
  }
  return set;
}

std::size_t GroundView(const BoardSet& boards, const std::string& ground) {
  if (ground.empty()) return 0;
  for (int by_name = 0; by_name < 2; ++by_name)
    for (std::size_t i = 0; i < boards.detections.size(); ++i) {
      const std::string& path = boards.detections[i].path;
      const bool match = by_name ? std::filesystem::path(path).filename() == std::filesystem::path(ground).filename()
                                 : path == ground;
      if (!match) continue;
      for (std::size_t v = 0; v < boards.view_image.size(); ++v)
        if (boards.view_image[v] == i) return v;
      throw Error("GroundView(ground) " + ground + ": no board in that image (" + boards.detections[i].reason + ")");
    }
  throw Error("GroundView(ground) " + ground + ": not one of the boards' images");
}

}  // namespace hdtrack::calib
