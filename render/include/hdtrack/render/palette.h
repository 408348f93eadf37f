#pragma once
// One colour per body part (BGR, 8-bit), shared by shaded frames and overlays so a
// part looks the same everywhere: left limbs cool, right limbs warm.
#include <array>
#include <opencv2/core.hpp>

#include "hdtrack/core/skeleton.h"

namespace hdtrack::render {

using PartColours = std::array<cv::Vec3b, kNumParts>;  // indexed by Part (Root unused for pieces)

inline PartColours DefaultPartColours() {
  PartColours c;
  c[static_cast<int>(Part::Root)] = {200, 200, 200};
  c[static_cast<int>(Part::LeftLeg)] = {170, 90, 40};     // blue
  c[static_cast<int>(Part::RightLeg)] = {40, 70, 190};    // red
  c[static_cast<int>(Part::LeftArm)] = {190, 160, 60};    // light blue
  c[static_cast<int>(Part::RightArm)] = {50, 140, 230};   // orange
  c[static_cast<int>(Part::TorsoHead)] = {90, 160, 110};  // green
  return c;
}

}  // namespace hdtrack::render
