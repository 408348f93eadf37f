#pragma once
// Shaded frames of the cone-and-sphere figure (or another surface) for synthetic video (`hdtrack synth`),
// rendered off-screen by OSMesa from triangle meshes (mesh.h) with a depth buffer.
//
//  - Colour: one colour per piece (palette.h), Lambert lighting from one directional
//    light plus ambient, optional surface texture (3D value noise fixed to each piece,
//    so it moves with the body).
//  - Anti-aliasing: supersampling, `supersampling` x `supersampling` samples per pixel
//    area-averaged (1 = aliased). The figure mask is coverage >= 128 (at least half
//    of the pixel covered), the rule DownsampleMask uses for scoring.
//  - Cast shadow (optional): the body mesh flattened onto the ground z = 0 along the
//    light direction (P' = P - (P.z / L.z) L), drawn as a coverage layer that darkens
//    the background.
//  - Lens distortion: the scene is rendered through the undistorted pinhole on a
//    canvas covering every pixel's undistorted position, at twice the supersampling,
//    and each supersampled output sample takes the nearest canvas sample (cv::remap
//    INTER_NEAREST) before area-averaging: unbiased, each sample within a quarter of
//    a supersampled pixel (1/8 pixel at the default 2x2) of its exact position.
//    (Bilinear resampling was tried: it rounds thin limbs' ends and lost ~3 % of the area.)
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/render/body_model.h"
#include "hdtrack/render/palette.h"

namespace hdtrack::render {

struct ShadingOptions {
  PieceColours colours = PieceColoursOfParts(DefaultPartColours());
  cv::Vec3b hair_colour{30, 40, 60};  // BGR: the varied body's hair (kHairPiece)
  // The surface drawn for a pose: empty = the cone-and-sphere figure of the renderer's
  // BodyShape (the tracker's own); else this mesh, e.g. the varied body (varied_body.h).
  std::function<void(const Pose&, BodyMesh&)> surface;
  // World direction towards the light; zero = the default rule: from above (0.8),
  // from behind the camera (0.5) and from its right (0.35), normalised.
  Eigen::Vector3d light_direction = Eigen::Vector3d::Zero();
  double ambient = 0.35;        // brightness of surfaces facing away from the light
  double texture = 0.0;         // surface texture contrast, 0 = flat colours, 0.3 = strong
  unsigned texture_seed = 1;
  int supersampling = 2;        // anti-aliasing samples per pixel side (1 = none)
  int around = 48, rings = 6;   // mesh tessellation per cone
  bool shadow = false;
};

struct ShadedLayers {
  cv::Mat colour;    // CV_8UC3 BGR, premultiplied by coverage (black where nothing is drawn)
  cv::Mat coverage;  // CV_8U 0..255: share of each pixel covered by the figure
  cv::Mat shadow;    // CV_8U 0..255: share of each pixel in the cast shadow (empty without shadow)
  cv::Mat Mask() const { return coverage >= 128; }
};

class ShadedRenderer {
 public:
  ShadedRenderer(const Camera& camera, const BodyShape& shape, const ShadingOptions& options = {});
  ~ShadedRenderer();
  ShadedRenderer(const ShadedRenderer&) = delete;
  ShadedRenderer& operator=(const ShadedRenderer&) = delete;

  void Render(const Pose& pose, ShadedLayers& layers);
  const Eigen::Vector3d& LightDirection() const;

  // frame = background x (1 - shadow_darkness x shadow), then the figure over it:
  // frame = frame x (1 - coverage) + colour. background: CV_8UC3 of the layers' size.
  static void Composite(const cv::Mat& background, const ShadedLayers& layers, double shadow_darkness,
                        cv::Mat& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdtrack::render
