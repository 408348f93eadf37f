#include "hdtrack/render/palette.h"

namespace hdtrack::render {
namespace {

cv::Vec3b Rgb(int r, int g, int b) {
  return {static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r)};
}

// Shirts, trousers, shoes and skin tones as people wear them; mid-grey, dark and pale
// trousers, so that some outfits are hard on some floors.
const Outfit kEverydayOutfits[] = {
    {Rgb(150, 150, 155), Rgb(175, 160, 120), Rgb(230, 230, 230), Rgb(190, 140, 110)},  // grey tee, khakis
    {Rgb(235, 235, 230), Rgb(60, 80, 120), Rgb(90, 60, 40), Rgb(225, 190, 165)},       // white shirt, jeans
    {Rgb(40, 50, 90), Rgb(100, 100, 105), Rgb(30, 30, 30), Rgb(120, 85, 65)},          // navy shirt, grey trousers
    {Rgb(170, 40, 45), Rgb(35, 35, 40), Rgb(220, 220, 220), Rgb(230, 195, 170)},       // red top, black trousers
    {Rgb(70, 110, 70), Rgb(200, 185, 155), Rgb(100, 70, 45), Rgb(200, 150, 120)},      // green shirt, beige chinos
    {Rgb(160, 190, 220), Rgb(40, 50, 75), Rgb(25, 25, 25), Rgb(110, 75, 55)},          // light blue shirt, dark jeans
};
constexpr int kNumEverydayOutfits = sizeof kEverydayOutfits / sizeof kEverydayOutfits[0];

// Black top and trousers, dark shoes (the real sidewalk clip's walker).
const Outfit kDarkOutfit{Rgb(32, 30, 30), Rgb(26, 26, 28), Rgb(20, 20, 20), Rgb(215, 170, 145)};

}  // namespace

PieceColours PieceColoursOfParts(const PartColours& parts) {
  PieceColours c;
  for (int piece = 0; piece < kNumCones; ++piece)
    c[piece] = parts[static_cast<int>(BodyPiecePart(static_cast<BodyPiece>(piece)))];
  c[kHeadPiece] = parts[static_cast<int>(Part::TorsoHead)];
  return c;
}

PieceColours PieceColoursOfOutfit(const Outfit& outfit) {
  PieceColours c;
  auto set = [&c](std::initializer_list<BodyPiece> pieces, const cv::Vec3b& colour) {
    for (BodyPiece piece : pieces) c[static_cast<int>(piece)] = colour;
  };
  using P = BodyPiece;
  set({P::Chest, P::Abdomen, P::ShoulderGirdle, P::LUpperArm, P::RUpperArm}, outfit.shirt);
  set({P::HipGirdle, P::LThigh, P::RThigh, P::LShank, P::RShank}, outfit.trousers);
  set({P::LFoot, P::RFoot}, outfit.shoes);
  set({P::LForearm, P::RForearm, P::LHand, P::RHand, P::Neck}, outfit.skin);
  c[kHeadPiece] = outfit.skin;
  return c;
}

int NumEverydayOutfits() { return kNumEverydayOutfits; }

Outfit EverydayOutfit(unsigned seed) { return kEverydayOutfits[seed % kNumEverydayOutfits]; }

PieceColours ClothesColours(Clothes clothes, unsigned seed) {
  PartColours parts = DefaultPartColours();
  switch (clothes) {
    case Clothes::Everyday:
      return PieceColoursOfOutfit(EverydayOutfit(seed));
    case Clothes::Dark:
      return PieceColoursOfOutfit(kDarkOutfit);
    case Clothes::Parts:
      break;
    case Clothes::Symmetric:
      parts[static_cast<int>(Part::RightLeg)] = parts[static_cast<int>(Part::LeftLeg)];
      parts[static_cast<int>(Part::RightArm)] = parts[static_cast<int>(Part::LeftArm)];
      break;
    case Clothes::Plain:
      for (cv::Vec3b& colour : parts) colour = parts[static_cast<int>(Part::TorsoHead)];
      break;
  }
  return PieceColoursOfParts(parts);
}

}  // namespace hdtrack::render
