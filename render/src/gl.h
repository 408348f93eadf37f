#pragma once
// OSMesa (Mesa's llvmpipe, no display, no GPU) GL 3.3 core-profile contexts and
// the few GL helpers the renderers share. Private to hdtrack_render.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

namespace hdtrack::render::gl {

// Sets LP_NUM_THREADS=0 unless the user set it (once per process, before any context).
void PrepareEnvironment();
// Whether llvmpipe runs without its own rasteriser threads in this process
// (LP_NUM_THREADS unset or 0 when the first context was made, or now if none was).
bool RasteriserThreadsOff();

// One context per thread that renders. Before the process's first context it sets
// LP_NUM_THREADS=0 (unless the user set it): llvmpipe's own rasteriser threads cost
// more than they give on small targets, and each scoring worker has its own context.
class Context {
 public:
  Context();
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  // Makes this context current on the calling thread (cheap when it already is).
  void MakeCurrent();

 private:
  OSMesaContext context_ = nullptr;
  unsigned char dummy_buffer_[4 * 4 * 4] = {};  // OSMesa needs a colour buffer; rendering goes to FBOs
};

// Compiles and links a program from GLSL 330 core vertex and fragment sources; throws on errors.
GLuint BuildProgram(const char* vertex_source, const char* fragment_source);

// A framebuffer object with one colour renderbuffer (and optionally depth).
struct Framebuffer {
  GLuint fbo = 0, colour = 0, depth = 0;
  int width = 0, height = 0;
  void Create(int width, int height, GLenum colour_format, bool with_depth, int samples = 0);
  void Destroy();
};

// Throws hdtrack::Error naming `what` when GL reported an error.
void CheckError(const char* what);

}  // namespace hdtrack::render::gl
