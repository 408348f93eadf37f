#pragma once
// Triangle meshes of the cone-and-sphere body: for shaded video frames and for the
// finely tessellated reference that the flat scoring outlines are tested against.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hdtrack/render/body_model.h"

namespace hdtrack::render {

inline constexpr int kHeadPiece = kNumCones;  // piece index of the head sphere in meshes

struct MeshVertex {
  Eigen::Vector3f position;  // world mm
  Eigen::Vector3f normal;    // unit, outward
  Eigen::Vector3f local;     // mm in the piece's own frame (moves with it): where surface texture is looked up
  int piece = 0;             // BodyPiece index, or kHeadPiece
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

}  // namespace hdtrack::render
