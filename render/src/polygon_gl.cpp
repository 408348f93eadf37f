#include "polygon_gl.h"

#include <algorithm>
#include <cmath>

namespace hdtrack::render {
namespace {

// Target coordinates (pixels, y down; window y = target y, so rows come back from
// glReadPixels top row first) -> normalised device coordinates. Each tile is drawn
// with a viewport of 2 x `extent` pixels centred on the tile's corner, `extent` a
// power of two: x_ndc = x / extent and x_window = x_ndc * extent + corner are then
// exact in float for coordinates on llvmpipe's 1/256-pixel grid, so a body rasterises
// identically in every tile (the scissor box keeps it inside its tile).
constexpr const char* kPolygonVertexShader = R"(#version 330 core
layout(location = 0) in vec2 position;
layout(location = 1) in float value;
uniform float inverse_extent;
flat out float pixel_value;
void main() {
  gl_Position = vec4(position * inverse_extent, 0.0, 1.0);
  pixel_value = value;
}
)";

// Vertices are snapped to the rasteriser's 1/256-pixel grid on the CPU (see above).
float Snap(float x) { return std::nearbyint(x * 256.0f) * (1.0f / 256.0f); }
constexpr const char* kPolygonFragmentShader = R"(#version 330 core
flat in float pixel_value;
out float coverage;
void main() { coverage = pixel_value; }
)";

}  // namespace

PolygonRendererGl::PolygonRendererGl(int tile_width, int tile_height, int tiles_x, int tiles_y)
    : tile_width_(tile_width), tile_height_(tile_height), tiles_x_(tiles_x), tiles_y_(tiles_y) {
  fb_.Create(tile_width * tiles_x, tile_height * tiles_y, GL_R8, /*with_depth=*/false);
  program_ = gl::BuildProgram(kPolygonVertexShader, kPolygonFragmentShader);
  extent_location_ = glGetUniformLocation(program_, "inverse_extent");
  while (extent_ < std::max(tile_width, tile_height)) extent_ *= 2;
  glGenVertexArrays(1, &vao_);
  glBindVertexArray(vao_);
  glGenBuffers(1, &vbo_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, kVertexFloats * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, kVertexFloats * sizeof(float),
                        reinterpret_cast<const void*>(2 * sizeof(float)));
  glEnableVertexAttribArray(1);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_SCISSOR_TEST);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glClearColor(0, 0, 0, 0);
  pixels_.resize(static_cast<size_t>(fb_.width) * fb_.height);
  vertices_.reserve(3 << 16);
  order_.reserve(64);
  tile_first_.resize(Tiles());
  tile_count_.resize(Tiles());
  gl::CheckError("silhouette renderer set-up");
}

PolygonRendererGl::~PolygonRendererGl() {
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
  fb_.Destroy();
}

void PolygonRendererGl::AppendTriangles(const Outlines& body, bool star_fans, bool labelled) {
  // Labelled: each polygon's value is its part (byte = Part), drawn far to near so that
  // the nearer part covers the farther (GL writes a draw's triangles in order).
  const int polygons = body.Count();
  labelled = labelled && static_cast<int>(body.parts.size()) == polygons &&
             static_cast<int>(body.depths.size()) == polygons;
  order_.resize(polygons);
  for (int p = 0; p < polygons; ++p) order_[p] = p;
  if (labelled)
    std::sort(order_.begin(), order_.end(), [&](int a, int b) { return body.depths[a] > body.depths[b]; });
  for (int p : order_) {
    const float value = labelled ? static_cast<float>(body.parts[p]) / 255.0f : 1.0f;
    const Eigen::Vector2f* pts = body.points.data() + body.Begin(p);
    const int n = body.End(p) - body.Begin(p);
    if (n < 3) continue;
    Eigen::Vector2f pivot = pts[0];  // snapped below
    int first = 1, last = n - 1;  // triangles (pivot, pts[i], pts[i + 1])
    if (star_fans && n > 3) {
      pivot = Eigen::Vector2f::Zero();
      for (int i = 0; i < n; ++i) pivot += pts[i];
      pivot /= static_cast<float>(n);
      first = 0;
      last = n;
    }
    for (int i = first; i < last; ++i) {
      const Eigen::Vector2f& a = pts[i];
      const Eigen::Vector2f& b = pts[(i + 1) % n];
      vertices_.insert(vertices_.end(), {Snap(pivot.x()), Snap(pivot.y()), value, Snap(a.x()), Snap(a.y()), value,
                                         Snap(b.x()), Snap(b.y()), value});
    }
  }
}

void PolygonRendererGl::Draw(std::span<const Outlines* const> bodies, bool star_fans, bool labelled) {
  vertices_.clear();
  const int count = std::min<int>(static_cast<int>(bodies.size()), Tiles());
  for (int i = 0; i < count; ++i) {
    tile_first_[i] = static_cast<int>(vertices_.size() / kVertexFloats);
    AppendTriangles(*bodies[i], star_fans, labelled);
    tile_count_[i] = static_cast<int>(vertices_.size() / kVertexFloats) - tile_first_[i];
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fb_.fbo);
  glUseProgram(program_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices_.size() * sizeof(float)), vertices_.data(),
               GL_STREAM_DRAW);
  glUniform1f(extent_location_, 1.0f / extent_);
  // Tiles fill the framebuffer from its first row of tiles: clear and read back only
  // the rows in use (a part-filled framebuffer for small batches).
  const int used_rows = std::min(fb_.height, (count + tiles_x_ - 1) / tiles_x_ * tile_height_);
  glViewport(0, 0, fb_.width, fb_.height);
  glScissor(0, 0, fb_.width, used_rows);
  glClear(GL_COLOR_BUFFER_BIT);
  for (int i = 0; i < count; ++i) {
    if (tile_count_[i] == 0) continue;
    const int x = (i % tiles_x_) * tile_width_, y = (i / tiles_x_) * tile_height_;
    glViewport(x - extent_, y - extent_, 2 * extent_, 2 * extent_);
    glScissor(x, y, tile_width_, tile_height_);
    glDrawArrays(GL_TRIANGLES, tile_first_[i], tile_count_[i]);
  }
  glReadPixels(0, 0, fb_.width, used_rows, GL_RED, GL_UNSIGNED_BYTE, pixels_.data());
}

}  // namespace hdtrack::render
