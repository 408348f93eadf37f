#include "hdtrack/calibration/error_measures.h"

#include <algorithm>
#include <cmath>

namespace hdtrack::calib {

void ErrorStats::Add(double error) {
  ++count;
  sum_ += error;
  sse += error * error;
  max = std::max(max, error);
}

void ErrorStats::Merge(const ErrorStats& other) {
  count += other.count;
  sum_ += other.sum_;
  sse += other.sse;
  max = std::max(max, other.max);
}

void ErrorStats::Finish() {
  if (count == 0) return;
  const double n = static_cast<double>(count);
  mean = sum_ / n;
  rms = std::sqrt(sse / n);
  stddev = count > 1 ? std::sqrt(std::max(0.0, (sse - sum_ * sum_ / n) / (n - 1))) : 0;
}

namespace {

void Accumulate(const Camera& camera, const std::vector<PointPair>& points, CalibrationErrors* e) {
  for (const PointPair& p : points) {
    e->distorted_px.Add((camera.Project(p.world) - p.image).norm());

    const Eigen::Vector3d c = camera.ToCamera(p.world);
    const Eigen::Vector2d measured = camera.Undistort(p.image);  // normalised, undistorted
    const Eigen::Vector2d predicted(c.x() / c.z(), c.y() / c.z());
    const Eigen::Vector2d d = predicted - measured;
    e->undistorted_px.Add(std::hypot(camera.fx * d.x(), camera.fy * d.y()));

    // Closest approach of the measured line of sight (through (x, y, 1)) to the point.
    const Eigen::Vector3d ray(measured.x(), measured.y(), 1);
    const double t = c.dot(ray) / ray.squaredNorm();
    e->object_mm.Add((c - t * ray).norm());

    // Weng: back-project to the point's depth, compare, normalise by the pixel footprint.
    const Eigen::Vector2d estimate = c.z() * measured;
    const double squared = (estimate - c.head<2>()).squaredNorm() /
                           (c.z() * c.z() * (1 / (camera.fx * camera.fx) + 1 / (camera.fy * camera.fy)) / 12);
    e->normalised.Add(std::sqrt(squared));
  }
}

void FinishAll(CalibrationErrors* e) {
  e->distorted_px.Finish();
  e->undistorted_px.Finish();
  e->object_mm.Finish();
  e->normalised.Finish();
}

}  // namespace

CalibrationErrors MeasureErrors(const Camera& camera, const std::vector<PointPair>& points) {
  CalibrationErrors e;
  Accumulate(camera, points, &e);
  FinishAll(&e);
  return e;
}

CalibrationErrors MeasureErrors(const std::vector<Camera>& cameras, const std::vector<View>& views) {
  CalibrationErrors e;
  for (std::size_t i = 0; i < views.size() && i < cameras.size(); ++i) Accumulate(cameras[i], views[i].points, &e);
  FinishAll(&e);
  return e;
}

}  // namespace hdtrack::calib
