#pragma once
// The person's 3D origin from the blob (paper section 5), and a ground-plane variant.
//
// Paper: the origin's image column is the blob's centre of gravity, its image row lies 5/12
// of the bounding-box height below the box top (a ratio "that could be learnt for an
// individual"), and its depth follows from the known stature S, the box height H in pixels
// and the focal length f: Z = f S / H. The pixel is back-projected to that depth.
//
// Ground: the feet (bottom-centre of the box, under the centre of gravity) are back-projected
// onto the ground plane z = 0, and the origin placed straight above them at a fixed share of
// the stature (the pelvis, about 0.53 S). It needs no upright-fronto-parallel assumption for
// depth and stays right when the camera looks down, but needs the feet in view. Its check:
// the height at which the ray through the box top passes above the feet (apparent stature).
//
// Fused: the two by inverse variance, each variance the square of how many millimetres the
// cue moves per pixel of its measurement. The ground cue is well conditioned when the camera
// looks down steeply; the paper's when the figure is large in the image; a distant, level,
// long-focus camera makes the ground cue the worse of the two and the fusion follows that.
#include <optional>

#include <Eigen/Core>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/segmentation/blob.h"

namespace hdtrack::seg {

struct OriginCueOptions {
  double vertical_ratio = 5.0 / 12.0;  // paper: origin row = box top + ratio * box height
  // Ground: origin height above the ground / stature (the pelvis, i.e. the hip midpoint).
  double origin_height_ratio = kPelvisHeightPerStature;
  double min_box_height_px = 8;        // smaller boxes give no cue
  int border_margin_px = 1;            // a box this close to the image edge is cut off there
};

struct OriginCue {
  Eigen::Vector3d paper_origin_mm = Eigen::Vector3d::Zero();   // world mm, paper section 5
  Eigen::Vector3d ground_origin_mm = Eigen::Vector3d::Zero();  // world mm; = paper's when !ground_valid
  // The one to use: the two fused by inverse variance (each cue's variance is its squared
  // mm-per-pixel sensitivity below); the ground cue alone when the head is cut off by the
  // image edge, the paper's alone when the ground cue is invalid or the feet are cut off.
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d feet_mm = Eigen::Vector3d::Zero();           // on z = 0 (when ground_valid)
  Eigen::Vector2d paper_origin_px = Eigen::Vector2d::Zero();   // image point of the paper's origin
  Eigen::Vector2d feet_px = Eigen::Vector2d::Zero();           // bottom edge of the box, under the centroid
  double box_height_px = 0;
  double paper_depth_mm = 0;        // camera-frame depth Z = f_y S / H
  double apparent_stature_mm = 0;   // height of the box-top ray above the feet (NaN when !ground_valid)
  double paper_mm_per_px = 0;       // how far the paper origin moves per pixel of box height
  double ground_mm_per_px = 0;      // how far the feet move per pixel of box bottom (inf when invalid)
  bool ground_valid = false;        // the feet ray meets the ground in front of the camera
  bool feet_in_view = true;         // the box does not touch the bottom image edge
  bool head_in_view = true;         // ... nor the top edge
};

// Empty when the box is smaller than options.min_box_height_px or the stature is not positive.
std::optional<OriginCue> EstimateOrigin(const Blob& blob, const Camera& camera, double stature_mm,
                                        const OriginCueOptions& options = {});

}  // namespace hdtrack::seg
