#pragma once
// Calibration accuracy measures as Willson's cal_eval.c defines them, for any
// hdtrack::Camera (Tsai or OpenCV lens model):
//  - distorted image-plane error: |Project(world) - measured| in pixels;
//  - undistorted image-plane error: the same after removing the lens distortion
//    from both, in pixels (fx, fy scale the normalised coordinates);
//  - object-space error: distance (mm) between the world point and the ray back-projected
//    from the measured pixel;
//  - normalised calibration error (Weng, Cohen & Herniou, PAMI 1992): the back-projection
//    error at the point's depth zc divided by the footprint of a pixel there,
//      NCE = mean_i sqrt( ((x^_i - x_i)^2 + (y^_i - y_i)^2) / (zc_i^2 (fx^-2 + fy^-2) / 12) ),
//    ~1 when the calibration is as good as the pixel quantisation allows.
#include <cstddef>
#include <vector>

#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/core/body/camera.h"

namespace hdtrack::calib {

struct ErrorStats {
  double mean = 0, stddev = 0, max = 0, rms = 0, sse = 0;
  std::size_t count = 0;

  void Add(double error);
  void Merge(const ErrorStats& other);
  // stddev as Willson computes it: sqrt((sse - sum^2 / n) / (n - 1)).
  void Finish();

 private:
  double sum_ = 0;
};

struct CalibrationErrors {
  ErrorStats distorted_px, undistorted_px, object_mm;
  ErrorStats normalised;  // per-point Weng terms; normalised.mean is the NCE
};

CalibrationErrors MeasureErrors(const Camera& camera, const std::vector<PointPair>& points);
// Several views, one camera (same intrinsics, its own pose) per view; statistics over all points.
CalibrationErrors MeasureErrors(const std::vector<Camera>& cameras, const std::vector<View>& views);

}  // namespace hdtrack::calib
