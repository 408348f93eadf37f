#include "gl.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "hdtrack/core/util/error.h"

namespace hdtrack::render::gl {

void PrepareEnvironment() {
  static std::once_flag environment_once;
  std::call_once(environment_once, [] { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); });
}

namespace {

bool EnvironmentTurnsRasteriserThreadsOff() {
  const char* threads = std::getenv("LP_NUM_THREADS");
  return threads == nullptr || std::string(threads) == "0";
}

// llvmpipe reads LP_NUM_THREADS once, when the process's first context creates its
// screen: -1 = no context yet, else whether the threads were off then.
std::atomic<int> g_threads_off_at_first_context{-1};

}  // namespace

bool RasteriserThreadsOff() {
  PrepareEnvironment();
  const int recorded = g_threads_off_at_first_context.load();
  return recorded >= 0 ? recorded == 1 : EnvironmentTurnsRasteriserThreadsOff();
}

Context::Context() {
  PrepareEnvironment();
  int no_context_yet = -1;
  g_threads_off_at_first_context.compare_exchange_strong(no_context_yet, EnvironmentTurnsRasteriserThreadsOff() ? 1 : 0);
  const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  context_ = OSMesaCreateContextAttribs(attributes, nullptr);
  if (!context_) throw Error("OSMesa: cannot create a GL 3.3 core-profile context (is libosmesa6 installed?)");
  MakeCurrent();
}

Context::~Context() {
  if (!context_) return;
  // Unbind first, so no later context created at the same address is taken for current.
  if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(context_);
}

void Context::MakeCurrent() {
  if (OSMesaGetCurrentContext() == context_) return;
  if (!OSMesaMakeCurrent(context_, dummy_buffer_, GL_UNSIGNED_BYTE, 4, 4))
    throw Error("OSMesa: cannot make the context current");
}

namespace {

GLuint CompileShader(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw Error(std::string("OSMesa: shader does not compile: ") + log);
  }
  return shader;
}

}  // namespace

GLuint BuildProgram(const char* vertex_source, const char* fragment_source) {
  const GLuint vs = CompileShader(GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, fragment_source);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw Error(std::string("OSMesa: shader program does not link: ") + log);
  }
  return program;
}

void Framebuffer::Create(int w, int h, GLenum colour_format, bool with_depth, int samples) {
  width = w;
  height = h;
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glGenRenderbuffers(1, &colour);
  glBindRenderbuffer(GL_RENDERBUFFER, colour);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, colour_format, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
  if (with_depth) {
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  }
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("OSMesa: framebuffer " + std::to_string(w) + "x" + std::to_string(h) + " is incomplete");
  CheckError("framebuffer creation");
}

void Framebuffer::Destroy() {
  if (depth) glDeleteRenderbuffers(1, &depth);
  if (colour) glDeleteRenderbuffers(1, &colour);
  if (fbo) glDeleteFramebuffers(1, &fbo);
  fbo = colour = depth = 0;
}

void CheckError(const char* what) {
  const GLenum error = glGetError();
  if (error == GL_NO_ERROR) return;
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", error);
  throw Error(std::string("OSMesa: GL error ") + code + " in " + what);
}

}  // namespace hdtrack::render::gl
