#pragma once
// Draws flat outline polygons with OSMesa into an R8 framebuffer laid out as a grid
// of equal tiles (one body per tile) and reads the whole framebuffer back in one
// glReadPixels. Must be created and used on the thread whose gl::Context is current.
#include <cstdint>
#include <span>
#include <vector>

#include "gl.h"
#include "hdtrack/render/outline.h"

namespace hdtrack::render {

class PolygonRendererGl {
 public:
  PolygonRendererGl(int tile_width, int tile_height, int tiles_x, int tiles_y);
  ~PolygonRendererGl();
  PolygonRendererGl(const PolygonRendererGl&) = delete;
  PolygonRendererGl& operator=(const PolygonRendererGl&) = delete;

  int Tiles() const { return tiles_x_ * tiles_y_; }
  // Draws bodies[i] (target coordinates of one tile) into tile i and reads back.
  // `star_fans`: triangulate from each polygon's centroid (needed when distortion
  // makes polygons merely star-shaped) instead of from its first vertex.
  // `labelled`: a pixel holds the part (1..5) of the polygon drawn last over it, the
  // polygons sorted far to near by the depth of their piece's centre (a painter's
  // order, not per-pixel depth; outlines from OutlineProjector::Project carry parts
  // and depths), instead of 255.
  void Draw(std::span<const Outlines* const> bodies, bool star_fans, bool labelled = false);
  // Row r of tile i (0 or 255 per pixel, or 0 / part when labelled), valid after Draw.
  const uint8_t* TileRow(int tile, int row) const {
    const int tx = tile % tiles_x_, ty = tile / tiles_x_;
    return pixels_.data() + static_cast<size_t>(ty * tile_height_ + row) * fb_.width + tx * tile_width_;
  }
  int RowStride() const { return fb_.width; }

 private:
  void AppendTriangles(const Outlines& body, bool star_fans, bool labelled);
  static constexpr int kVertexFloats = 3;  // x, y, value

  int tile_width_, tile_height_, tiles_x_, tiles_y_;
  gl::Framebuffer fb_;
  GLuint program_ = 0, vao_ = 0, vbo_ = 0;
  GLint extent_location_ = -1;
  int extent_ = 64;  // power of two >= the tile size
  std::vector<float> vertices_;        // x, y, value per vertex, GL_TRIANGLES
  std::vector<int> order_;             // polygons in drawing order
  std::vector<int> tile_first_, tile_count_;
  std::vector<uint8_t> pixels_;
};

}  // namespace hdtrack::render
