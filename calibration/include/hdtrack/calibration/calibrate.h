#pragma once
// What `hdtrack calibrate` does, as a library: boards from images, then Tsai's or
// Zhang's method over the views, per-view and overall errors, and leave-one-out
// (calibrate on all views but one, then reproject the held-out view after estimating
// only its pose).
#include <optional>
#include <string>
#include <vector>

#include "hdtrack/calibration/checkerboard.h"
#include "hdtrack/calibration/error_measures.h"
#include "hdtrack/calibration/tsai.h"
#include "hdtrack/calibration/zhang.h"

namespace hdtrack::calib {

enum class Method { kTsai, kZhang };
const char* MethodName(Method method);

struct CalibrationSetup {
  int width = 0, height = 0;  // image size
  TsaiIntrinsics sensor;      // Tsai: sensor values, starting centre and sx
  TsaiOptions tsai;
  bool willson = false;        // Tsai: Willson's v3.0b3 procedure (one view only)
  bool leave_one_out = false;
};

struct MethodReport {
  Method method = Method::kTsai;
  std::vector<Camera> cameras;  // per view: the shared intrinsics in that view's pose
  std::vector<CalibrationErrors> per_view;
  CalibrationErrors overall;
  std::optional<TsaiResult> tsai;
  std::optional<ZhangResult> zhang;
  std::vector<double> held_out_rms_px;  // leave-one-out, per view; empty when not run

  double HeldOutMeanPx() const;
};

MethodReport Calibrate(Method method, const std::vector<View>& views, const CalibrationSetup& setup);

struct BoardSet {
  std::vector<BoardDetection> detections;  // every image, in input order
  std::vector<View> views;                 // the boards found
  std::vector<std::size_t> view_image;     // index into detections of each view
  int width = 0, height = 0;
};

// Detects the board in every image. Boards in images whose size differs from the first
// image with a board are rejected with that reason. Throws hdtrack::Error listing every image and
// why when no image shows the board.
BoardSet DetectBoards(const std::vector<std::string>& images, BoardSize board, double square_mm);

// The view of the ground image: `ground` matched against the image paths, then file
// names; empty means the first view. Throws when it is not an image with a board.
std::size_t GroundView(const BoardSet& boards, const std::string& ground);

}  // namespace hdtrack::calib
