#pragma once
// Triangle meshes of the cone-and-sphere body: for shaded video frames and for the
// finely tessellated reference that the flat scoring outlines are tested against; and the
// superquadrics of synth's varied body (varied_body.h).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hdtrack/render/body_model.h"

namespace hdtrack::render {

inline constexpr int kHeadPiece = kNumCones;  // piece index of the head sphere in meshes
inline constexpr int kHairPiece = kHeadPiece + 1;  // the hair, drawn only on the varied body (varied_body.h)
inline constexpr int kNumMeshPieces = kHairPiece + 1;

struct MeshVertex {
  Eigen::Vector3f position;  // world mm
  Eigen::Vector3f normal;    // unit, outward
  Eigen::Vector3f local;     // mm in the piece's own frame (moves with it): where surface texture is looked up
  int piece = 0;             // BodyPiece index, kHeadPiece or kHairPiece
};

struct BodyMesh {
  std::vector<MeshVertex> vertices;
  std::vector<uint32_t> indices;  // triangles
  void Clear() { vertices.clear(); indices.clear(); }
};

// Closed meshes: each frustum with `around` segments around and `rings` along its
// lateral surface plus both flat caps; the head as a UV sphere with `around`
// segments of longitude and around / 2 of latitude. Appends to `mesh`.
void TessellateBody(const BodyGeometry& body, int around, int rings, BodyMesh& mesh);
void TessellateCone(const Cone& cone, int piece, int around, int rings, BodyMesh& mesh);
void TessellateSphere(const Sphere& sphere, int piece, int around, BodyMesh& mesh);

// A tapered superquadric (the varied body's pieces, varied_body.h): along its length axis from
// -half_length to +half_length, its section a superellipse whose half extents go linearly
// from `bottom` (at -half_length) to `top`. end_exponent 1 = ellipsoidal ends, towards 0 =
// flat ends (a rounded cylinder); section_exponent 1 = an elliptic section, < 1 = a rounded
// rectangle.
struct Superquadric {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: width, depth, length (orthonormal, world)
  double half_length = 0;
  Eigen::Vector2d bottom = Eigen::Vector2d::Zero(), top = Eigen::Vector2d::Zero();  // (width, depth) half extents
  double end_exponent = 1, section_exponent = 1;
};
// A closed grid of `around` segments around and around / 2 along; normals from the surface's
// tangents.
void TessellateSuperquadric(const Superquadric& shape, int piece, int around, BodyMesh& mesh);

}  // namespace hdtrack::render
