#pragma once
// The GL entry points GlScene calls, fetched from the context (private to src/render), and the
// vertex layout its buffers share.
#include "gl_scene.hpp"

#include <GL/glext.h>

#include <cstddef>

namespace vbic::render::detail {

// Every entry point is fetched from the context rather than linked, so that this code runs on any
// loader: OSMesa's and EGL's libraries both export the GL 1.1 functions, and a process linking
// both must not let the linker pick one library's glClear for the other's context.
#define VBIC_GL_1_1_FUNCTIONS(X) \
  X(BindTexture)\
  X(Clear)\
  X(ClearColor)\
  X(ClearDepth)\
  X(Color3f)\
  X(ColorMaterial)\
  X(CullFace)\
  X(DeleteTextures)\
  X(DepthFunc)\
  X(Disable)\
  X(DrawElements)\
  X(Enable)\
  X(EnableClientState)\
  X(FrontFace)\
  X(GenTextures)\
  X(GetError)\
  X(GetIntegerv)\
  X(GetString)\
  X(Hint)\
  X(LightModelfv)\
  X(LightModeli)\
  X(Lightfv)\
  X(LoadMatrixd)\
  X(MatrixMode)\
  X(NormalPointer)\
  X(PixelStorei)\
  X(ReadPixels)\
  X(ShadeModel)\
  X(TexCoordPointer)\
  X(TexEnvi)\
  X(TexImage2D)\
  X(TexParameteri)\
  X(VertexPointer)\
  X(Viewport)

struct GlScene::Functions {
#define VBIC_GL_DECLARE(name) decltype(&::gl##name) name = nullptr;
  VBIC_GL_1_1_FUNCTIONS(VBIC_GL_DECLARE)
#undef VBIC_GL_DECLARE
  PFNGLMULTIDRAWELEMENTSPROC MultiDrawElements = nullptr;
  PFNGLGENBUFFERSPROC GenBuffers = nullptr;
  PFNGLBINDBUFFERPROC BindBuffer = nullptr;
  PFNGLBUFFERDATAPROC BufferData = nullptr;
  PFNGLDELETEBUFFERSPROC DeleteBuffers = nullptr;
  PFNGLGENERATEMIPMAPPROC GenerateMipmap = nullptr;
  PFNGLGENFRAMEBUFFERSPROC GenFramebuffers = nullptr;
  PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers = nullptr;
  PFNGLBINDFRAMEBUFFERPROC BindFramebuffer = nullptr;
  PFNGLCHECKFRAMEBUFFERSTATUSPROC CheckFramebufferStatus = nullptr;
  PFNGLGENRENDERBUFFERSPROC GenRenderbuffers = nullptr;
  PFNGLDELETERENDERBUFFERSPROC DeleteRenderbuffers = nullptr;
  PFNGLBINDRENDERBUFFERPROC BindRenderbuffer = nullptr;
  PFNGLRENDERBUFFERSTORAGEPROC RenderbufferStorage = nullptr;
  PFNGLFRAMEBUFFERRENDERBUFFERPROC FramebufferRenderbuffer = nullptr;
  // GLSL, for the anisotropic filter
  PFNGLCREATESHADERPROC CreateShader = nullptr;
  PFNGLSHADERSOURCEPROC ShaderSource = nullptr;
  PFNGLCOMPILESHADERPROC CompileShader = nullptr;
  PFNGLGETSHADERIVPROC GetShaderiv = nullptr;
  PFNGLGETSHADERINFOLOGPROC GetShaderInfoLog = nullptr;
  PFNGLDELETESHADERPROC DeleteShader = nullptr;
  PFNGLCREATEPROGRAMPROC CreateProgram = nullptr;
  PFNGLATTACHSHADERPROC AttachShader = nullptr;
  PFNGLLINKPROGRAMPROC LinkProgram = nullptr;
  PFNGLGETPROGRAMIVPROC GetProgramiv = nullptr;
  PFNGLGETPROGRAMINFOLOGPROC GetProgramInfoLog = nullptr;
  PFNGLDELETEPROGRAMPROC DeleteProgram = nullptr;
  PFNGLUSEPROGRAMPROC UseProgram = nullptr;
  PFNGLGETUNIFORMLOCATIONPROC GetUniformLocation = nullptr;
  PFNGLUNIFORM1IPROC Uniform1i = nullptr;
  PFNGLUNIFORM1FPROC Uniform1f = nullptr;
  PFNGLUNIFORM2FPROC Uniform2f = nullptr;
};

// Interleaved vertex: position (3), normal (3), texture coordinate (2) floats.
constexpr int kFloatsPerVertex = 8;
constexpr GLsizei kStride = kFloatsPerVertex * sizeof(float);

inline const void* byte_offset(std::size_t bytes) { return reinterpret_cast<const void*>(bytes); }

}  // namespace vbic::render::detail
