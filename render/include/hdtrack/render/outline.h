#pragma once
// Exact projected outlines of the cone-and-sphere body, computed on the CPU.
//
// A frustum is the convex hull of its two end discs, so its perspective image is
// the convex hull of two ellipses: an arc of each projected end circle joined by
// the images of the two silhouette generators (the lines where the view ray grazes
// the lateral surface). A sphere's image is bounded by the image of its circle of
// tangency. Both curves are sampled on the 3D circles themselves, so every vertex
// lies exactly on the true outline (distortion included: each vertex goes through
// Camera::Distort); only the chords between vertices approximate it, within
// `tolerance_px` (the sagitta bound) of the true curve. With lens distortion the
// generator images are curved too, so they are subdivided as well.
//
// Coordinates are those of a W x H target image: target pixel (i, j) covers
// [i, i+1] x [j, j+1], y down, pixel centres at half-integers (OpenGL window
// convention with rows read top-down). A camera pixel (u, v) (OpenCV convention,
// centre of pixel 0 at 0) maps to ((u + 0.5) W / width, (v + 0.5) H / height):
// the footprint that area-averaging the full-resolution image down to W x H uses.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/render/body_model.h"

namespace hdtrack::render {

// Closed polygons (one per visible cone or sphere), reused between calls.
struct Outlines {
  std::vector<Eigen::Vector2f> points;
  std::vector<int> starts;  // polygon i is points[starts[i] .. starts[i + 1]) (or .. points.size())
  // Filled by OutlineProjector::Project (empty after AddCone / AddSphere alone): polygon
  // i's body part (Part as an integer, 1..5) and the camera depth of its piece's centre (mm),
  // for drawing parts front over back (PolygonRendererGl's labelled mode).
  std::vector<uint8_t> parts;
  std::vector<float> depths;
  void Clear() {
    points.clear();
    starts.clear();
    parts.clear();
    depths.clear();
  }
  int Count() const { return static_cast<int>(starts.size()); }
  int Begin(int i) const { return starts[i]; }
  int End(int i) const { return i + 1 < Count() ? starts[i + 1] : static_cast<int>(points.size()); }
};

class OutlineProjector {
 public:
  // Pieces that reach closer than this to the camera plane (mm), or have non-finite
  // coordinates, are not drawn.
  static constexpr double kNearMm = 10;

  OutlineProjector(const Camera& camera, int target_width, int target_height, double tolerance_px = 0.1);

  // Appends one convex polygon per cone and one for the head sphere (pieces in front
  // of the camera only). Without distortion the polygons are exactly convex; with
  // distortion they are star-shaped about their centroid. No allocation once `out` is warm.
  void Project(const BodyGeometry& body, Outlines& out) const;
  void AddCone(const Cone& cone, Outlines& out) const;
  void AddSphere(const Sphere& sphere, Outlines& out) const;

  int TargetWidth() const { return width_; }
  int TargetHeight() const { return height_; }
  double TolerancePx() const { return tolerance_px_; }
  bool Distorted() const { return distorted_; }

  // Camera-frame point (mm) -> target coordinates.
  Eigen::Vector2f ToTarget(const Eigen::Vector3d& camera_point) const;

 private:
  int SamplesPerCircle(double radius_mm, double depth_mm) const;
  // Appends points centre + radius (cos t u + sin t v) for `segments` + 1 angles
  // from t0 over `extent` (signed).
  void AddArc(const Eigen::Vector3d& centre, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double radius,
              double t0, double extent, int segments, Outlines& out) const;
  // Interior points of the straight 3D segment a -> b, so that its curved image
  // under distortion stays within tolerance (nothing without distortion).
  void AddLineInterior(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Outlines& out) const;

  Camera camera_;
  int width_, height_;
  double tolerance_px_;
  bool distorted_;
  double scale_x_, scale_y_;      // target pixels per camera pixel
  double focal_target_px_;        // largest focal length in target pixels
  double ax_, bx_, ay_, by_;      // pinhole: x = ax * X/Z + bx, y = ay * Y/Z + by
};

}  // namespace hdtrack::render
