#pragma once
// OpenGL entry points of the render module, fetched from OSMesa with
// OSMesaGetProcAddress (the binary never links libGL). Private to src/render.

// prototypes only to name the function types (decltype); calls go through the table
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>

namespace roadschool::render {

// every GL function the module calls: X(name)
// clang-format off
#define ROADSCHOOL_GL_FUNCTIONS(X)                                                                  \
  X(glGetError) X(glEnable) X(glDisable) X(glViewport) X(glClear) X(glClearColor) X(glClearDepth)  \
  X(glBlendFunc) X(glDepthFunc) X(glDepthMask) X(glCullFace) X(glFrontFace) X(glPixelStorei)       \
  X(glReadPixels) X(glFinish)                                                                      \
  X(glGenBuffers) X(glBindBuffer) X(glBufferData) X(glBufferSubData)                               \
  X(glGenVertexArrays) X(glBindVertexArray) X(glVertexAttribPointer) X(glEnableVertexAttribArray)  \
  X(glVertexAttribDivisor)                                                                         \
  X(glCreateShader) X(glShaderSource) X(glCompileShader) X(glGetShaderiv) X(glGetShaderInfoLog)    \
  X(glDeleteShader) X(glCreateProgram) X(glAttachShader) X(glLinkProgram) X(glGetProgramiv)        \
  X(glGetProgramInfoLog) X(glUseProgram) X(glGetUniformLocation)                                   \
  X(glUniform1f) X(glUniform2f) X(glUniform3f) X(glUniform4f) X(glUniformMatrix4fv)                \
  X(glGenFramebuffers) X(glBindFramebuffer) X(glFramebufferRenderbuffer) X(glCheckFramebufferStatus) \
  X(glGenRenderbuffers) X(glBindRenderbuffer) X(glRenderbufferStorage)                             \
  X(glDrawArrays) X(glMultiDrawArrays) X(glDrawArraysInstancedBaseInstance)                        \
  X(glMultiDrawElements) X(glDrawElementsInstancedBaseInstance)                                    \
  X(glGenQueries) X(glBeginQuery) X(glEndQuery) X(glGetQueryObjectuiv)

// clang-format on

struct Gl {
#define ROADSCHOOL_GL_MEMBER(name) decltype(&::name) name = nullptr;
  ROADSCHOOL_GL_FUNCTIONS(ROADSCHOOL_GL_MEMBER)
#undef ROADSCHOOL_GL_MEMBER
};

/// An OSMesa context (OpenGL 3.3 core profile) with its entry points. Draws go
/// to framebuffer objects; the context's own buffer is a 1x1 placeholder.
class GlContext {
 public:
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// Makes this context current in the calling thread (a no-op if it is).
  void MakeCurrent();
  const Gl& gl() const { return gl_; }

 private:
  void* context_ = nullptr;  // OSMesaContext
  unsigned char placeholder_[16] = {};
  Gl gl_;
};

}  // namespace roadschool::render
