#pragma once
// Cameras placed to film a walk (`hdtrack synth --view side|front|oblique:DEG`).
//
// Placement rule. The walk stays where the motion capture put it (ground z = 0,
// heading kept). Walking direction d = the pelvis displacement from the first to the
// last frame in the ground plane (the middle frame's heading when the pelvis moves
// less than 0.3 stature). The camera is level (optical axis horizontal, no roll), at
// half the stature above the ground, and looks at the centre M of the bounding box of
// the pelvis track:
//   side         axis = d turned +90 degrees about z (walking along +x the camera sits
//                at -y and looks along +y, so the person moves to the right, as in
//                core/body/projection.h's parallel side view);
//   front        axis = -d (the person walks towards the camera);
//   oblique:DEG  axis rotated from side towards front by DEG (0 = side, 90 = front).
// The principal point is the image centre, square pixels, no distortion. The focal
// length f and the distance D of the camera from M keep the figure at `fraction`
// (60 %) of the image height at M: f = fraction * height * D / stature. D starts at the
// value that gives a 60 degree horizontal field of view and grows (f with it) until
// every frame's figure (joints, head top, feet) lies inside the image with a 3 %
// margin; when no distance achieves that (a long walk seen from the side), the
// fraction is lowered in 5 % steps until the whole walk fits.
#include <Eigen/Core>
#include <span>
#include <string>
#include <string_view>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack::render {

// "side" -> 0, "front" -> 90, "oblique:DEG" -> DEG (0..90); Error otherwise.
double ParseViewAngle(std::string_view view);

struct ViewPlacement {
  Camera camera;
  double figure_fraction = 0;       // figure height / image height at the walk's centre
  double distance_mm = 0;           // camera centre to M, horizontally
  Eigen::Vector2d walk_direction;   // unit, ground plane
  Eigen::Vector3d target;           // M (at half stature)
};

ViewPlacement PlaceViewCamera(double angle_deg, std::span<const Pose> poses, int width, int height, double stature_mm,
                              double fraction = 0.6);

}  // namespace hdtrack::render
