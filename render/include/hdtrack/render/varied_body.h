#pragma once
// A body unlike the tracker's own, for synthetic video (`hdtrack synth --body varied`): smooth
// tapered superquadrics (rounded boxes and ellipsoids) for the limbs, trunk, hips, shoulders,
// head and neck, flat hands, shoes, hair, and wide trousers or a skirt, with a per-person
// build drawn from a seed (heavier or leaner, wider hips or shoulders). The scorer's cones and
// sphere cannot reproduce this surface exactly, so accuracy figures on it test a person the
// model does not have. The joints are the pose's: only the surface differs.
#include <string>

#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/render/mesh.h"
#include "hdtrack/render/palette.h"

namespace hdtrack::render {

enum class LegWear { Trousers, WideTrousers, Skirt };
enum class Hair { Short, Long };

// Multipliers on an average adult's flesh around the same joints (1 = average).
struct PersonBuild {
  double girth = 1;      // every limb's and the trunk's width and depth: < 1 leaner, > 1 heavier
  double belly = 0;      // extra depth of the abdomen, 0..1 (of 0.03 stature)
  double shoulders = 1;  // width of the chest and shoulders
  double hips = 1;       // width of the hips and seat
  LegWear legwear = LegWear::Trousers;
  Hair hair = Hair::Short;
};

// Ranges the seed draws from: adult builds from lean to heavy (checked against anthropometric
// breadths in the tests, see tests/render/test_varied_body.cpp).
inline constexpr double kMinGirth = 0.88, kMaxGirth = 1.25;
inline constexpr double kMinShoulders = 0.92, kMaxShoulders = 1.12;
inline constexpr double kMinHips = 0.92, kMaxHips = 1.18;

PersonBuild DrawPersonBuild(unsigned seed);
std::string DescribeBuild(const PersonBuild& build);  // one line, for logs

// The varied body's surface on a world pose (mm) for a person of this stature; appends
// closed meshes to `mesh`, piece indices as in palette.h plus kHairPiece. `around` segments
// around each piece, `around` / 2 along it.
void TessellateVariedBody(const Pose& pose, double stature_mm, const PersonBuild& build, int around, BodyMesh& mesh);

// The outfit's colours on the varied body: under a skirt the legs are bare (skin: the head's
// colour) when the clothes are an outfit (`outfit`; part colours stay as they are).
PieceColours DressForBuild(PieceColours colours, const PersonBuild& build, bool outfit);
// A natural hair colour drawn by the seed (black, browns, blond, grey).
cv::Vec3b HairColour(unsigned seed);

}  // namespace hdtrack::render
