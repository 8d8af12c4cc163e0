// The process's one OSMesa context and the OpenGL entry points the renderer uses. Entry points
// are fetched with OSMesaGetProcAddress, so a libGL loaded into the same process (GLX dispatch,
// no context) can never capture the calls.
#pragma once

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <string>

namespace shoal::sim::gl {

#define SHOAL_GL_FUNCTIONS(X)                                                                    \
  X(glGetString) X(glGetError) X(glEnable) X(glDisable) X(glViewport) X(glScissor)              \
  X(glClearColor) X(glClearDepth) X(glClear) X(glDepthFunc) X(glPixelStorei) X(glReadPixels)    \
  X(glFinish) X(glDrawArrays) X(glDrawElements) X(glCreateShader) X(glShaderSource)             \
  X(glCompileShader) X(glGetShaderiv) X(glGetShaderInfoLog) X(glDeleteShader)                   \
  X(glCreateProgram) X(glAttachShader) X(glLinkProgram) X(glGetProgramiv)                       \
  X(glGetProgramInfoLog) X(glDeleteProgram) X(glUseProgram) X(glGetUniformLocation)             \
  X(glUniform1i) X(glUniform1f) X(glUniform2f) X(glUniform3f) X(glUniform1fv) X(glUniform4fv)    \
  X(glCullFace)                                                                                 \
  X(glUniformMatrix4fv) X(glGenVertexArrays) X(glBindVertexArray) X(glDeleteVertexArrays)       \
  X(glGenBuffers) X(glBindBuffer) X(glBufferData) X(glBufferSubData) X(glDeleteBuffers)         \
  X(glEnableVertexAttribArray) X(glVertexAttribPointer) X(glGenFramebuffers)                    \
  X(glBindFramebuffer) X(glFramebufferRenderbuffer) X(glCheckFramebufferStatus)                 \
  X(glDeleteFramebuffers) X(glGenRenderbuffers) X(glBindRenderbuffer)                           \
  X(glRenderbufferStorage) X(glDeleteRenderbuffers)

struct Api {
#define SHOAL_GL_DECLARE(name) decltype(&::name) name = nullptr;
  SHOAL_GL_FUNCTIONS(SHOAL_GL_DECLARE)
#undef SHOAL_GL_DECLARE
};

// The calling thread's context, created and made current on the thread's first call (OpenGL 3.3
// core; the process's first logs GL_RENDERER to stderr). Each thread has its own: GL objects
// made on one thread do not exist on another. A thread's context is destroyed when the thread
// ends. Throws std::runtime_error when OSMesa cannot.
const Api& context();
// Identifies the calling thread's context (nullptr before its first context()).
const void* current_context_id();
// GL_RENDERER and GL_VERSION of the process's first context ("" before it exists).
std::string renderer_string();
// Throws std::runtime_error naming `what` when OpenGL reports an error.
void check(const Api& g, const char* what);

}  // namespace shoal::sim::gl
