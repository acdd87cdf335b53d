// The OSMesa context: the only file that includes osmesa.h.

// gl.h first: it asks GL/gl.h for the prototypes that name the function types
// clang-format off
#include "gl.h"
#include <GL/osmesa.h>
// clang-format on

#include <stdexcept>
#include <string>

namespace roadschool::render {

GlContext::GlContext() {
  // an OpenGL 3.3 core profile context (llvmpipe gives 4.5 core); no depth or
  // stencil on the placeholder buffer: framebuffer objects carry their own
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) {
    throw std::runtime_error(
        "OSMesa: cannot create an OpenGL 3.3 core profile context (is libosmesa6 installed?)");
  }
  context_ = ctx;
  if (!OSMesaMakeCurrent(ctx, placeholder_, GL_UNSIGNED_BYTE, 1, 1)) {
    OSMesaDestroyContext(ctx);
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
  // entry points through OSMesa, never through a linked libGL
  int missing = 0;
  std::string names;
#define ROADSCHOOL_GL_LOAD(name)                                                \
  gl_.name = reinterpret_cast<decltype(gl_.name)>(OSMesaGetProcAddress(#name)); \
  if (!gl_.name) {                                                              \
    ++missing;                                                                  \
    names += std::string(" ") + #name;                                          \
  }
  ROADSCHOOL_GL_FUNCTIONS(ROADSCHOOL_GL_LOAD)
#undef ROADSCHOOL_GL_LOAD
  if (missing) {
    OSMesaDestroyContext(ctx);
    throw std::runtime_error("OSMesa: missing OpenGL functions:" + names);
  }
}

GlContext::~GlContext() {
  if (context_) OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

void GlContext::MakeCurrent() {
  auto* ctx = static_cast<OSMesaContext>(context_);
  if (OSMesaGetCurrentContext() == ctx) return;
  if (!OSMesaMakeCurrent(ctx, placeholder_, GL_UNSIGNED_BYTE, 1, 1)) {
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
}

}  // namespace roadschool::render
