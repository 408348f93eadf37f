#pragma once
// Colours of the figure (BGR, 8-bit). Overlays colour each body part (left limbs cool,
// right limbs warm); synthetic video colours each drawn piece by what it wears.
#include <array>
#include <opencv2/core.hpp>

#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/render/mesh.h"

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

// One colour per drawn piece: the BodyPiece cones, then the head sphere (kHeadPiece).
using PieceColours = std::array<cv::Vec3b, kNumCones + 1>;

// Every piece in its part's colour (the head in TorsoHead's).
PieceColours PieceColoursOfParts(const PartColours& parts);

// What a person wears, left and right alike.
struct Outfit {
  cv::Vec3b shirt, trousers, shoes, skin;
};
// Shirt: chest, abdomen, shoulders, upper arms; trousers: hips, thighs, shanks;
// shoes: feet; skin: forearms, hands, neck, head.
PieceColours PieceColoursOfOutfit(const Outfit& outfit);

// The few everyday outfits `synth --clothes everyday` draws from; Everyday(seed) picks one.
int NumEverydayOutfits();
Outfit EverydayOutfit(unsigned seed);

// What the figure wears in synthetic video (`synth --clothes`):
//   Everyday:  an everyday outfit drawn by the seed (shirt, trousers, shoes, skin; left and right alike);
//   Parts:     DefaultPartColours, every part its own colour (for diagnosis);
//   Symmetric: the part colours with left and right limbs alike;
//   Plain:     one colour all over (only shading and texture inside the figure);
//   Dark:      black top and trousers, dark shoes (a dark figure for dark floors).
enum class Clothes { Everyday, Parts, Symmetric, Plain, Dark };

PieceColours ClothesColours(Clothes clothes, unsigned seed);

}  // namespace hdtrack::render
