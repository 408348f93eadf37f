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

// What the figure wears in synthetic video (`synth --clothes`):
//   Parts:     DefaultPartColours, every part its own colour;
//   Symmetric: left and right limbs alike (trousers, sleeves), as most clothes are;
//   Plain:     one colour all over (only shading and texture inside the figure).
enum class Clothes { Parts, Symmetric, Plain };

inline PartColours ClothesColours(Clothes clothes) {
  PartColours c = DefaultPartColours();
  if (clothes == Clothes::Symmetric) {
    c[static_cast<int>(Part::RightLeg)] = c[static_cast<int>(Part::LeftLeg)];
    c[static_cast<int>(Part::RightArm)] = c[static_cast<int>(Part::LeftArm)];
  } else if (clothes == Clothes::Plain) {
    for (cv::Vec3b& colour : c) colour = c[static_cast<int>(Part::TorsoHead)];
  }
  return c;
}

}  // namespace hdtrack::render
