#include "hdtrack/render/shaded.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "gl.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/render/mesh.h"

namespace hdtrack::render {
namespace {

// Camera-frame position -> clip coordinates for a canvas whose window coordinates are
// x = ax X/Z + bx, y = ay Y/Z + by (y down, as in outline.h), depth from a standard
// perspective z so that depth interpolates linearly on screen.
constexpr const char* kShadedVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 local;
layout(location = 3) in int piece;
uniform mat3 rotation;
uniform vec3 translation;
uniform vec4 intrinsics;   // ax, bx, ay, by
uniform vec2 canvas;       // canvas size in window pixels
uniform vec2 depth_ab;     // clip z = a Z + b
uniform vec3 light;        // world, towards the light
uniform bool flatten;      // shadow pass: project onto z = 0 along the light
out vec3 world_normal;
out vec3 texture_point;
flat out int piece_index;
void main() {
  vec3 p = position;
  if (flatten) p = p - (p.z / light.z) * light;
  vec3 c = rotation * p + translation;
  float x = intrinsics.x * c.x + intrinsics.y * c.z;
  float y = intrinsics.z * c.y + intrinsics.w * c.z;
  gl_Position = vec4(2.0 * x / canvas.x - c.z, 2.0 * y / canvas.y - c.z, depth_ab.x * c.z + depth_ab.y, c.z);
  world_normal = normal;
  texture_point = local + vec3(float(piece) * 1000.0);
  piece_index = piece;
}
)";

// Lambert with ambient; texture = two octaves of 3D value noise on the piece's own frame.
constexpr const char* kShadedFragmentShader = R"(#version 330 core
in vec3 world_normal;
in vec3 texture_point;
flat in int piece_index;
uniform vec3 light;
uniform vec3 colours[19];  // kNumMeshPieces
uniform float ambient;
uniform float texture_amount;
uniform uint seed;
out vec4 colour;
uint Hash(ivec3 p) {
  uint h = seed * 747796405u + 2891336453u;
  h ^= uint(p.x) * 1597334677u; h = (h ^ (h >> 16)) * 2246822519u;
  h ^= uint(p.y) * 3812015801u; h = (h ^ (h >> 13)) * 3266489917u;
  h ^= uint(p.z) * 2654435761u; h ^= h >> 16;
  return h;
}
float Lattice(ivec3 p) { return float(Hash(p) & 65535u) / 65535.0; }
float ValueNoise(vec3 x) {
  ivec3 i = ivec3(floor(x));
  vec3 f = x - floor(x);
  f = f * f * (3.0 - 2.0 * f);
  float a = mix(Lattice(i), Lattice(i + ivec3(1, 0, 0)), f.x);
  float b = mix(Lattice(i + ivec3(0, 1, 0)), Lattice(i + ivec3(1, 1, 0)), f.x);
  float c = mix(Lattice(i + ivec3(0, 0, 1)), Lattice(i + ivec3(1, 0, 1)), f.x);
  float d = mix(Lattice(i + ivec3(0, 1, 1)), Lattice(i + ivec3(1, 1, 1)), f.x);
  return mix(mix(a, b, f.y), mix(c, d, f.y), f.z);
}
void main() {
  vec3 n = normalize(world_normal);
  float lit = ambient + (1.0 - ambient) * max(dot(n, light), 0.0);
  float grain = 0.65 * ValueNoise(texture_point / 30.0) + 0.35 * ValueNoise(texture_point / 8.0);
  float shade = lit * (1.0 + texture_amount * 2.0 * (grain - 0.5));
  colour = vec4(clamp(colours[piece_index] * shade, 0.0, 1.0), 1.0);
}
)";

constexpr const char* kShadowFragmentShader = R"(#version 330 core
out float coverage;
void main() { coverage = 1.0; }
)";

constexpr double kNearMm = 10, kFarMm = 1e6;

static_assert(kNumMeshPieces == 19, "the fragment shader's colours[] holds kNumMeshPieces colours");
static_assert(sizeof(MeshVertex) == 40, "MeshVertex must be tightly packed for the vertex buffer");

// Default light: from above, from behind the camera and from its right.
Eigen::Vector3d DefaultLight(const Camera& camera) {
  const Eigen::Vector3d forward = camera.rotation.row(2).transpose(), right = camera.rotation.row(0).transpose();
  Eigen::Vector3d f(forward.x(), forward.y(), 0), r(right.x(), right.y(), 0);
  if (f.norm() < 1e-6) f = Eigen::Vector3d::UnitX();
  if (r.norm() < 1e-6) r = Eigen::Vector3d::UnitY();
  return (-0.5 * f.normalized() + 0.35 * r.normalized() + 0.8 * Eigen::Vector3d::UnitZ()).normalized();
}

}  // namespace

struct ShadedRenderer::Impl {
  gl::Context context;  // first: outlives the GL objects
  Camera camera;
  BodyShape shape;
  ShadingOptions options;
  Eigen::Vector3d light;
  int ss = 1;         // output supersampling (anti-aliasing)
  int canvas_ss = 1;  // canvas supersampling: ss, or 2 ss under distortion (finer nearest-sample remap)
  // Canvas: the undistorted pinhole image that is rendered (the camera image itself
  // without distortion), in camera pixels: origin offset and size.
  double canvas_u0 = 0, canvas_v0 = 0;
  int canvas_width = 0, canvas_height = 0;
  cv::Mat map_x, map_y;  // distortion: supersampled output pixel -> supersampled canvas pixel
  gl::Framebuffer colour_fb, shadow_fb;
  GLuint shaded_program = 0, shadow_program = 0, vao = 0, vbo = 0, ibo = 0;
  BodyGeometry body;
  BodyMesh mesh;
  cv::Mat canvas_bgra, canvas_shadow, out_bgra, out_shadow, small_bgra;

  Impl(const Camera& cam, const BodyShape& body_shape, const ShadingOptions& opts)
      : camera(cam), shape(body_shape), options(opts) {
    if (camera.width <= 0 || camera.height <= 0) throw Error("ShadedRenderer: the camera has no image size");
    ss = std::clamp(options.supersampling, 1, 4);
    light = options.light_direction.norm() > 0 ? options.light_direction.normalized() : DefaultLight(camera);
    if (options.shadow && light.z() < 0.05)
      throw Error("ShadedRenderer: the light must come from above the ground to cast a shadow (light z > 0.05)");
    SetUpCanvas();
    colour_fb.Create(canvas_width * canvas_ss, canvas_height * canvas_ss, GL_RGBA8, /*with_depth=*/true);
    if (options.shadow) shadow_fb.Create(canvas_width * canvas_ss, canvas_height * canvas_ss, GL_R8, false);
    shaded_program = gl::BuildProgram(kShadedVertexShader, kShadedFragmentShader);
    shadow_program = gl::BuildProgram(kShadedVertexShader, kShadowFragmentShader);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glGenBuffers(1, &ibo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    const GLsizei stride = sizeof(MeshVertex);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(12));
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(24));
    glVertexAttribIPointer(3, 1, GL_INT, stride, reinterpret_cast<void*>(36));
    for (int i = 0; i < 4; ++i) glEnableVertexAttribArray(i);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    for (GLuint program : {shaded_program, shadow_program}) SetUniforms(program);
    gl::CheckError("shaded renderer set-up");
  }

  ~Impl() {
    context.MakeCurrent();
    glDeleteBuffers(1, &vbo);
    glDeleteBuffers(1, &ibo);
    glDeleteVertexArrays(1, &vao);
    glDeleteProgram(shaded_program);
    glDeleteProgram(shadow_program);
    colour_fb.Destroy();
    shadow_fb.Destroy();
  }

  // Without distortion the canvas is the image. With it, the canvas covers the
  // undistorted position of every (supersampled) output pixel, it is rendered twice
  // as finely, and each output sample takes the nearest canvas sample (bilinear
  // interpolation would round thin limbs' ends and shrink them); the maps are built
  // once here.
  void SetUpCanvas() {
    canvas_width = camera.width;
    canvas_height = camera.height;
    canvas_ss = ss;
    if (!camera.HasDistortion()) return;
    canvas_ss = 2 * ss;
    const int w = camera.width * ss, h = camera.height * ss;
    cv::Mat ux(h, w, CV_32F), uy(h, w, CV_32F);
    double min_u = 1e18, min_v = 1e18, max_u = -1e18, max_v = -1e18;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const Eigen::Vector2d n = camera.Undistort({(i + 0.5) / ss - 0.5, (j + 0.5) / ss - 0.5});
        const double u = camera.fx * n.x() + camera.cx, v = camera.fy * n.y() + camera.cy;
        ux.at<float>(j, i) = static_cast<float>(u);
        uy.at<float>(j, i) = static_cast<float>(v);
        min_u = std::min(min_u, u), max_u = std::max(max_u, u);
        min_v = std::min(min_v, v), max_v = std::max(max_v, v);
      }
    if (!std::isfinite(min_u + max_u + min_v + max_v) || max_u - min_u > 4.0 * camera.width ||
        max_v - min_v > 4.0 * camera.height)
      throw Error("ShadedRenderer: the lens distortion is too strong to render (undistorted image over 4x the frame)");
    canvas_u0 = std::floor(min_u) - 2;
    canvas_v0 = std::floor(min_v) - 2;
    canvas_width = static_cast<int>(std::ceil(max_u - canvas_u0)) + 3;
    canvas_height = static_cast<int>(std::ceil(max_v - canvas_v0)) + 3;
    // Canvas pixel of camera-undistorted (u, v): ((u - u0) + 0.5) canvas_ss - 0.5.
    map_x = (ux - canvas_u0 + 0.5) * canvas_ss - 0.5;
    map_y = (uy - canvas_v0 + 0.5) * canvas_ss - 0.5;
  }

  void SetUniforms(GLuint program) {
    glUseProgram(program);
    Eigen::Matrix3f r = camera.rotation.cast<float>();
    glUniformMatrix3fv(glGetUniformLocation(program, "rotation"), 1, GL_FALSE, r.data());  // column-major
    const Eigen::Vector3f t = camera.translation.cast<float>();
    glUniform3f(glGetUniformLocation(program, "translation"), t.x(), t.y(), t.z());
    const double cx = camera.cx - canvas_u0, cy = camera.cy - canvas_v0;
    const double k = canvas_ss;
    glUniform4f(glGetUniformLocation(program, "intrinsics"), static_cast<float>(camera.fx * k),
                static_cast<float>((cx + 0.5) * k), static_cast<float>(camera.fy * k), static_cast<float>((cy + 0.5) * k));
    glUniform2f(glGetUniformLocation(program, "canvas"), static_cast<float>(canvas_width * k),
                static_cast<float>(canvas_height * k));
    const double a = (kFarMm + kNearMm) / (kFarMm - kNearMm), b = -2 * kFarMm * kNearMm / (kFarMm - kNearMm);
    glUniform2f(glGetUniformLocation(program, "depth_ab"), static_cast<float>(a), static_cast<float>(b));
    glUniform3f(glGetUniformLocation(program, "light"), static_cast<float>(light.x()), static_cast<float>(light.y()),
                static_cast<float>(light.z()));
    glUniform1i(glGetUniformLocation(program, "flatten"), program == shadow_program);
    if (program != shaded_program) return;
    std::array<float, 3 * kNumMeshPieces> colours{};
    for (int piece = 0; piece < kNumMeshPieces; ++piece) {
      const cv::Vec3b bgr = piece == kHairPiece ? options.hair_colour : options.colours[piece];
      colours[3 * piece + 0] = bgr[2] / 255.0f;
      colours[3 * piece + 1] = bgr[1] / 255.0f;
      colours[3 * piece + 2] = bgr[0] / 255.0f;
    }
    glUniform3fv(glGetUniformLocation(program, "colours"), kNumMeshPieces, colours.data());
    glUniform1f(glGetUniformLocation(program, "ambient"), static_cast<float>(options.ambient));
    glUniform1f(glGetUniformLocation(program, "texture_amount"), static_cast<float>(options.texture));
    glUniform1ui(glGetUniformLocation(program, "seed"), options.texture_seed);
  }

  void Draw(const Pose& pose) {
    context.MakeCurrent();
    mesh.Clear();
    if (options.surface) {
      options.surface(pose, mesh);
    } else {
      BuildBody(pose, shape, body);
      TessellateBody(body, options.around, options.rings, mesh);
    }
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(MeshVertex)),
                 mesh.vertices.data(), GL_STREAM_DRAW);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(uint32_t)),
                 mesh.indices.data(), GL_STREAM_DRAW);
    const GLsizei count = static_cast<GLsizei>(mesh.indices.size());
    const int w = canvas_width * canvas_ss, h = canvas_height * canvas_ss;
    glViewport(0, 0, w, h);
    glDisable(GL_CULL_FACE);

    glBindFramebuffer(GL_FRAMEBUFFER, colour_fb.fbo);
    glEnable(GL_DEPTH_TEST);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(shaded_program);
    glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
    canvas_bgra.create(h, w, CV_8UC4);
    glReadPixels(0, 0, w, h, GL_BGRA, GL_UNSIGNED_BYTE, canvas_bgra.data);

    if (options.shadow) {
      glBindFramebuffer(GL_FRAMEBUFFER, shadow_fb.fbo);
      glDisable(GL_DEPTH_TEST);
      glClear(GL_COLOR_BUFFER_BIT);
      glUseProgram(shadow_program);
      glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
      canvas_shadow.create(h, w, CV_8UC1);
      glReadPixels(0, 0, w, h, GL_RED, GL_UNSIGNED_BYTE, canvas_shadow.data);
    }
    gl::CheckError("shaded frame");
  }

  // Supersampled canvas -> output: remap through the distortion, then area-average.
  void Resolve(const cv::Mat& canvas, cv::Mat& remapped, cv::Mat& out) {
    const cv::Mat* source = &canvas;
    if (!map_x.empty()) {
      cv::remap(canvas, remapped, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar::all(0));
      source = &remapped;
    }
    if (ss == 1) source->copyTo(out);
    else cv::resize(*source, out, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  }

  void Render(const Pose& pose, ShadedLayers& layers) {
    Draw(pose);
    Resolve(canvas_bgra, out_bgra, small_bgra);
    layers.colour.create(camera.height, camera.width, CV_8UC3);
    layers.coverage.create(camera.height, camera.width, CV_8UC1);
    cv::Mat parts[] = {layers.colour, layers.coverage};
    const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
    cv::mixChannels(&small_bgra, 1, parts, 2, from_to, 4);
    if (options.shadow) Resolve(canvas_shadow, out_shadow, layers.shadow);
    else layers.shadow.release();
  }
};

ShadedRenderer::ShadedRenderer(const Camera& camera, const BodyShape& shape, const ShadingOptions& options)
    : impl_(std::make_unique<Impl>(camera, shape, options)) {}

ShadedRenderer::~ShadedRenderer() = default;

void ShadedRenderer::Render(const Pose& pose, ShadedLayers& layers) { impl_->Render(pose, layers); }

const Eigen::Vector3d& ShadedRenderer::LightDirection() const { return impl_->light; }

void ShadedRenderer::Composite(const cv::Mat& background, const ShadedLayers& layers, double shadow_darkness,
                               cv::Mat& frame) {
  if (background.type() != CV_8UC3 || background.size() != layers.coverage.size())
    throw Error("ShadedRenderer::Composite: the background must be a CV_8UC3 image of the frame size");
  frame.create(background.size(), CV_8UC3);
  const bool shadow = !layers.shadow.empty() && shadow_darkness > 0;
  for (int r = 0; r < frame.rows; ++r) {
    const cv::Vec3b* bg = background.ptr<cv::Vec3b>(r);
    const cv::Vec3b* fg = layers.colour.ptr<cv::Vec3b>(r);
    const uint8_t* cover = layers.coverage.ptr<uint8_t>(r);
    const uint8_t* shade = shadow ? layers.shadow.ptr<uint8_t>(r) : nullptr;
    cv::Vec3b* out = frame.ptr<cv::Vec3b>(r);
    for (int c = 0; c < frame.cols; ++c) {
      const float light = shade ? 1.0f - static_cast<float>(shadow_darkness) * shade[c] / 255.0f : 1.0f;
      const float keep = light * (1.0f - cover[c] / 255.0f);
      for (int k = 0; k < 3; ++k)
        out[c][k] = cv::saturate_cast<uint8_t>(bg[c][k] * keep + fg[c][k]);
    }
  }
}

}  // namespace hdtrack::render
