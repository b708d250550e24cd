#include "gl_scene.hpp"
#include "gl_functions.hpp"

#include "vbic/io/mesh_orientation.hpp"

#include <GL/glext.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace vbic::render::detail {


namespace {

template <typename F>
void load(GlGetProc get_proc, const char* name, F& out) {
  out = reinterpret_cast<F>(get_proc(name));
  if (out == nullptr) throw std::runtime_error(std::string("OpenGL: entry point ") + name + " is not available");
}

bool has_extension(decltype(&::glGetString) get_string, const char* name) {
  const auto* all = reinterpret_cast<const char*>(get_string(GL_EXTENSIONS));
  if (all == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(all, name); p != nullptr; p = std::strstr(p + n, name)) {
    const bool starts = p == all || p[-1] == ' ';
    const bool ends = p[n] == ' ' || p[n] == '\0';
    if (starts && ends) return true;
  }
  return false;
}


// The fixed-function pipeline's two-sided Lambert shading with colour material, per vertex as
// there, and an anisotropic texture filter of our own: llvmpipe's (GL_EXT_texture_filter_
// anisotropic) costs twice a plain view at any setting and was seen to stall for minutes on
// some views, so the footprint is instead split along its major axis into at most
// `max_probes` trilinear probes, each with the gradients of its share (the usual method of
// hardware filters, here with a hard bound).
constexpr const char* kVertexShader = R"(#version 130
out vec2 uv;
out vec3 shade_front;
out vec3 shade_back;
void main() {
  gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;
  vec3 n = normalize(gl_NormalMatrix * gl_Normal);
  vec3 l = normalize(gl_LightSource[0].position.xyz);  // directional: towards the light, eye frame
  vec3 ambient = gl_LightSource[0].ambient.rgb, diffuse = gl_LightSource[0].diffuse.rgb;
  shade_front = clamp(gl_Color.rgb * (ambient + diffuse * max(dot(n, l), 0.0)), 0.0, 1.0);
  shade_back = clamp(gl_Color.rgb * (ambient + diffuse * max(dot(-n, l), 0.0)), 0.0, 1.0);
  uv = gl_MultiTexCoord0.xy;
}
)";
constexpr const char* kFragmentShader = R"(#version 130
in vec2 uv;
in vec3 shade_front;
in vec3 shade_back;
uniform sampler2D texture_rgb;
uniform bool textured;
uniform vec2 texture_size;
uniform float max_probes;
void main() {
  vec3 colour = vec3(1.0);
  if (textured) {
    vec2 dx = dFdx(uv), dy = dFdy(uv);
    float lx = length(dx * texture_size), ly = length(dy * texture_size);
    float major = max(lx, ly), minor = min(lx, ly);
    // Probes: the footprint's aspect ratio, bounded; 1 where it is degenerate or not finite.
    float n = (major < 1e30 && minor > 1e-6 * major) ? clamp(ceil(major / minor), 1.0, max_probes) : 1.0;
    vec2 axis = lx >= ly ? dx : dy;
    vec2 gx = lx >= ly ? dx / n : dx;
    vec2 gy = lx >= ly ? dy : dy / n;
    vec3 sum = vec3(0.0);
    int probes = int(n);
    for (int i = 0; i < probes; ++i) {
      sum += textureGrad(texture_rgb, uv + ((float(i) + 0.5) / n - 0.5) * axis, gx, gy).rgb;
    }
    colour = sum / n;
  }
  gl_FragColor = vec4(colour * (gl_FrontFacing ? shade_front : shade_back), 1.0);
}
)";


}  // namespace

Eigen::Matrix4d projection_matrix(const geometry::PinholeIntrinsics& K, const ClipRange& clip) {
  const double W = K.width, H = K.height, n = clip.near_m, f = clip.far_m;
  Eigen::Matrix4d P;
  P << 2.0 * K.fx / W, 0.0, 1.0 - 2.0 * (K.cx + 0.5) / W, 0.0,  //
      0.0, 2.0 * K.fy / H, 2.0 * (K.cy + 0.5) / H - 1.0, 0.0,    //
      0.0, 0.0, -(f + n) / (f - n), -2.0 * f * n / (f - n),      //
      0.0, 0.0, -1.0, 0.0;
  return P;
}

bool is_closed_surface(const io::TriangleMesh& mesh) {
  // Welded (io/mesh_orientation.hpp): uv seams and poles duplicate the vertices of a closed
  // surface. Welding errs towards "open", which merely keeps culling off, or closes a crack
  // narrower than a micrometre per metre, which no pixel sees through.
  const std::vector<int> weld = io::weld_by_position(mesh);
  // Directed edges a→b: each must occur once and its reverse once.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(3 * mesh.triangles.size());
  const auto edge = [](int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); };
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const int w[3] = {weld[static_cast<std::size_t>(t[0])], weld[static_cast<std::size_t>(t[1])],
                      weld[static_cast<std::size_t>(t[2])]};
    if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;
    for (int k = 0; k < 3; ++k) {
      if (++directed[edge(w[k], w[(k + 1) % 3])] > 1) return false;
    }
  }
  if (directed.empty()) return false;
  for (const auto& entry : directed) {
    const std::uint64_t e = entry.first;
    const auto a = static_cast<int>(e >> 32), b = static_cast<int>(e & 0xffffffffu);
    if (directed.find(edge(b, a)) == directed.end()) return false;
  }
  return true;
}

double metric_depth(double z_b, const ClipRange& clip) {
  if (z_b >= 1.0) return 0.0;
  const double n = clip.near_m, f = clip.far_m;
  // 2fn / (f + n − (2 z_b − 1)(f − n)), simplified; no cancellation for z_b ∈ [0, 1).
  return f * n / (f - z_b * (f - n));
}

GlScene::GlScene(GlGetProc get_proc, const RendererParams& params)
    : gl_(std::make_unique<Functions>()),
      mipmaps_(params.mipmaps),
      cull_all_(params.cull_back_faces),
      cull_closed_(params.cull_closed_meshes),
      skip_clusters_(params.skip_hidden_clusters),
      background_rgb_(params.background_rgb),
      light_(params.light) {
#define VBIC_GL_LOAD(name) load(get_proc, "gl" #name, gl_->name);
  VBIC_GL_1_1_FUNCTIONS(VBIC_GL_LOAD)
#undef VBIC_GL_LOAD
  load(get_proc, "glMultiDrawElements", gl_->MultiDrawElements);
  load(get_proc, "glGenBuffers", gl_->GenBuffers);
  load(get_proc, "glBindBuffer", gl_->BindBuffer);
  load(get_proc, "glBufferData", gl_->BufferData);
  load(get_proc, "glDeleteBuffers", gl_->DeleteBuffers);
  load(get_proc, "glGenerateMipmap", gl_->GenerateMipmap);
  load(get_proc, "glGenFramebuffers", gl_->GenFramebuffers);
  load(get_proc, "glDeleteFramebuffers", gl_->DeleteFramebuffers);
  load(get_proc, "glBindFramebuffer", gl_->BindFramebuffer);
  load(get_proc, "glCheckFramebufferStatus", gl_->CheckFramebufferStatus);
  load(get_proc, "glGenRenderbuffers", gl_->GenRenderbuffers);
  load(get_proc, "glDeleteRenderbuffers", gl_->DeleteRenderbuffers);
  load(get_proc, "glBindRenderbuffer", gl_->BindRenderbuffer);
  load(get_proc, "glRenderbufferStorage", gl_->RenderbufferStorage);
  load(get_proc, "glFramebufferRenderbuffer", gl_->FramebufferRenderbuffer);
  pack_invert_ = has_extension(gl_->GetString, "GL_MESA_pack_invert");
  if (params.max_anisotropy > 1.0f && params.mipmaps) {
    load(get_proc, "glCreateShader", gl_->CreateShader);
    load(get_proc, "glShaderSource", gl_->ShaderSource);
    load(get_proc, "glCompileShader", gl_->CompileShader);
    load(get_proc, "glGetShaderiv", gl_->GetShaderiv);
    load(get_proc, "glGetShaderInfoLog", gl_->GetShaderInfoLog);
    load(get_proc, "glDeleteShader", gl_->DeleteShader);
    load(get_proc, "glCreateProgram", gl_->CreateProgram);
    load(get_proc, "glAttachShader", gl_->AttachShader);
    load(get_proc, "glLinkProgram", gl_->LinkProgram);
    load(get_proc, "glGetProgramiv", gl_->GetProgramiv);
    load(get_proc, "glGetProgramInfoLog", gl_->GetProgramInfoLog);
    load(get_proc, "glDeleteProgram", gl_->DeleteProgram);
    load(get_proc, "glUseProgram", gl_->UseProgram);
    load(get_proc, "glGetUniformLocation", gl_->GetUniformLocation);
    load(get_proc, "glUniform1i", gl_->Uniform1i);
    load(get_proc, "glUniform1f", gl_->Uniform1f);
    load(get_proc, "glUniform2f", gl_->Uniform2f);
    max_anisotropy_ = std::min(params.max_anisotropy, 16.0f);
    make_anisotropic_program();
  }

  gl_->Enable(GL_DEPTH_TEST);
  gl_->DepthFunc(GL_LESS);
  gl_->Disable(GL_DITHER);  // exact colours: markers and tests threshold them
  // Culling is switched per mesh in draw(); triangles are counter-clockwise seen from outside
  // (io::TriangleMesh).
  gl_->Disable(GL_CULL_FACE);
  gl_->CullFace(GL_BACK);
  gl_->FrontFace(GL_CCW);
  gl_->Enable(GL_LIGHTING);
  gl_->Enable(GL_LIGHT0);
  const GLfloat no_global_ambient[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  gl_->LightModelfv(GL_LIGHT_MODEL_AMBIENT, no_global_ambient);
  gl_->LightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  gl_->Enable(GL_COLOR_MATERIAL);
  gl_->ColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  gl_->ShadeModel(GL_SMOOTH);
  gl_->Hint(GL_PERSPECTIVE_CORRECTION_HINT, GL_NICEST);
  gl_->TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  gl_->PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
  if (pack_invert_) gl_->PixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
  gl_->EnableClientState(GL_VERTEX_ARRAY);
  gl_->EnableClientState(GL_NORMAL_ARRAY);
  gl_->EnableClientState(GL_TEXTURE_COORD_ARRAY);
  throw_on_gl_error("setting up the GL state");
}

GlScene::~GlScene() {
  for (const GpuMesh& m : meshes_) release(m);
  release_framebuffer();
  if (program_ != 0) gl_->DeleteProgram(program_);
}

void GlScene::make_anisotropic_program() {
  const auto compile = [this](GLenum kind, const char* source) {
    const GLuint shader = gl_->CreateShader(kind);
    gl_->ShaderSource(shader, 1, &source, nullptr);
    gl_->CompileShader(shader);
    GLint ok = GL_FALSE;
    gl_->GetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
      std::string log(4096, '\0');
      GLsizei length = 0;
      gl_->GetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), &length, log.data());
      gl_->DeleteShader(shader);
      throw std::runtime_error("OpenGL: the anisotropic filter's shader does not compile: " + log.substr(0, static_cast<std::size_t>(length)));
    }
    return shader;
  };
  const GLuint vertex = compile(GL_VERTEX_SHADER, kVertexShader);
  GLuint fragment = 0;
  try {
    fragment = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  } catch (...) {
    gl_->DeleteShader(vertex);
    throw;
  }
  program_ = gl_->CreateProgram();
  gl_->AttachShader(program_, vertex);
  gl_->AttachShader(program_, fragment);
  gl_->LinkProgram(program_);
  gl_->DeleteShader(vertex);  // flagged: freed with the program
  gl_->DeleteShader(fragment);
  GLint linked = GL_FALSE;
  gl_->GetProgramiv(program_, GL_LINK_STATUS, &linked);
  if (linked != GL_TRUE) {
    std::string log(4096, '\0');
    GLsizei length = 0;
    gl_->GetProgramInfoLog(program_, static_cast<GLsizei>(log.size()), &length, log.data());
    gl_->DeleteProgram(program_);
    program_ = 0;
    throw std::runtime_error("OpenGL: the anisotropic filter's program does not link: " + log.substr(0, static_cast<std::size_t>(length)));
  }
  uniform_texture_ = gl_->GetUniformLocation(program_, "texture_rgb");
  uniform_textured_ = gl_->GetUniformLocation(program_, "textured");
  uniform_texture_size_ = gl_->GetUniformLocation(program_, "texture_size");
  uniform_max_probes_ = gl_->GetUniformLocation(program_, "max_probes");
  gl_->UseProgram(program_);
  gl_->Uniform1i(uniform_texture_, 0);
  gl_->Uniform1f(uniform_max_probes_, max_anisotropy_);
  gl_->UseProgram(0);
  throw_on_gl_error("making the anisotropic filter's program");
}

void GlScene::release_framebuffer() {
  if (framebuffer_ != 0) gl_->DeleteFramebuffers(1, &framebuffer_);
  if (colour_buffer_ != 0) gl_->DeleteRenderbuffers(1, &colour_buffer_);
  if (depth_buffer_ != 0) gl_->DeleteRenderbuffers(1, &depth_buffer_);
  framebuffer_ = colour_buffer_ = depth_buffer_ = 0;
  fb_width_ = fb_height_ = 0;
}

// Our own framebuffer object, not the context's default one: OSMesa shares its default
// framebuffer between contexts of equal size, and surfaceless EGL has none.
void GlScene::ensure_framebuffer(int width, int height) {
  if (framebuffer_ != 0 && width == fb_width_ && height == fb_height_) return;
  GLint max_size = 0;
  gl_->GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (width > max_size || height > max_size) {
    throw std::runtime_error("OpenGL: image of " + std::to_string(width) + " x " + std::to_string(height) +
                             " exceeds GL_MAX_RENDERBUFFER_SIZE " + std::to_string(max_size));
  }
  release_framebuffer();
  gl_->GenFramebuffers(1, &framebuffer_);
  gl_->GenRenderbuffers(1, &colour_buffer_);
  gl_->GenRenderbuffers(1, &depth_buffer_);
  gl_->BindRenderbuffer(GL_RENDERBUFFER, colour_buffer_);
  gl_->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  // 32-bit float depth holds z_b as finely as a 24-bit buffer near 1 and is read back exactly.
  gl_->BindRenderbuffer(GL_RENDERBUFFER, depth_buffer_);
  gl_->RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
  gl_->BindRenderbuffer(GL_RENDERBUFFER, 0);
  gl_->BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  gl_->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_buffer_);
  gl_->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_buffer_);
  const GLenum status = gl_->CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    release_framebuffer();
    throw std::runtime_error("OpenGL: framebuffer of " + std::to_string(width) + " x " + std::to_string(height) +
                             " is incomplete (status " + std::to_string(status) + ")");
  }
  throw_on_gl_error("making the framebuffer");
  fb_width_ = width;
  fb_height_ = height;
}

void GlScene::draw(const geometry::PinholeIntrinsics& K, const geometry::Posed& X_WC, const ClipRange& clip) {
  ensure_framebuffer(K.width, K.height);
  gl_->BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  gl_->Viewport(0, 0, K.width, K.height);
  gl_->ClearColor(background_rgb_.x(), background_rgb_.y(), background_rgb_.z(), 1.0f);
  gl_->ClearDepth(1.0);
  gl_->Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl_->MatrixMode(GL_PROJECTION);
  gl_->LoadMatrixd(projection_matrix(K, clip).data());
  gl_->MatrixMode(GL_MODELVIEW);
  // GL's eye frame G has y up and z backward: X_GC = diag(1, −1, −1).
  const Eigen::Matrix4d X_GW = Eigen::Vector4d(1.0, -1.0, -1.0, 1.0).asDiagonal() * X_WC.inverse().matrix();
  gl_->LoadMatrixd(X_GW.data());
  // A directional light's GL position points towards the light, transformed by the modelview.
  const Eigen::Vector3f to_light = -light_.direction_W.normalized().cast<float>();
  const GLfloat position[4] = {to_light.x(), to_light.y(), to_light.z(), 0.0f};
  const GLfloat diffuse[4] = {light_.diffuse_rgb.x(), light_.diffuse_rgb.y(), light_.diffuse_rgb.z(), 1.0f};
  const GLfloat ambient[4] = {light_.ambient_rgb.x(), light_.ambient_rgb.y(), light_.ambient_rgb.z(), 1.0f};
  const GLfloat black[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  gl_->Lightfv(GL_LIGHT0, GL_POSITION, position);
  gl_->Lightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  gl_->Lightfv(GL_LIGHT0, GL_AMBIENT, ambient);
  gl_->Lightfv(GL_LIGHT0, GL_SPECULAR, black);

  // A closed mesh's back faces are hidden behind its front faces unless the camera is inside
  // it or the near plane cuts it open. Both need the camera within `reach` of the mesh's box:
  // the farthest a near-plane point is from the camera centre.
  const double reach = clip.near_m * std::hypot(1.0, std::max(K.cx + 0.5, K.width - 0.5 - K.cx) / K.fx,
                                                std::max(K.cy + 0.5, K.height - 0.5 - K.cy) / K.fy);
  bool culling = false;
  if (program_ != 0) gl_->UseProgram(program_);
  for (const GpuMesh& m : meshes_) {
    if (!m.visible) continue;
    bool cull = cull_all_;
    if (m.closed) {
      const Eigen::Vector3d p_TC = m.X_WT.inverse() * X_WC.translation();
      const Eigen::AlignedBox3d box(m.box_min_T.cast<double>(), m.box_max_T.cast<double>());
      cull = box.exteriorDistance(p_TC) > 1.01 * reach + 1e-6;  // margin for float vertices
    }
    if (cull != culling) {
      // Two-sided lighting sends every triangle through Mesa's per-primitive pipeline (to pick
      // the back colour); with back faces culled no triangle needs it, and the fast path is
      // ~10 % cheaper per view of a closed mesh, for the same image.
      if (cull) {
        gl_->Enable(GL_CULL_FACE);
      } else {
        gl_->Disable(GL_CULL_FACE);
      }
      gl_->LightModeli(GL_LIGHT_MODEL_TWO_SIDE, cull ? GL_FALSE : GL_TRUE);
      culling = cull;
    }
    const Eigen::Matrix4d X_GT = X_GW * m.X_WT.matrix();
    gl_->LoadMatrixd(X_GT.data());
    gl_->BindBuffer(GL_ARRAY_BUFFER, m.vertex_buffer);
    gl_->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.index_buffer);
    gl_->VertexPointer(3, GL_FLOAT, kStride, byte_offset(0));
    gl_->NormalPointer(GL_FLOAT, kStride, byte_offset(3 * sizeof(float)));
    gl_->TexCoordPointer(2, GL_FLOAT, kStride, byte_offset(6 * sizeof(float)));
    if (program_ != 0) {
      gl_->Uniform1i(uniform_textured_, m.texture != 0 ? 1 : 0);
      gl_->Uniform2f(uniform_texture_size_, static_cast<float>(m.texture_width), static_cast<float>(m.texture_height));
    }
    if (m.texture != 0) {
      gl_->Enable(GL_TEXTURE_2D);
      gl_->BindTexture(GL_TEXTURE_2D, m.texture);
      gl_->Color3f(1.0f, 1.0f, 1.0f);
    } else {
      gl_->Disable(GL_TEXTURE_2D);
      gl_->Color3f(m.diffuse_rgb.x(), m.diffuse_rgb.y(), m.diffuse_rgb.z());
    }
    draw_visible_clusters(m, K, X_WC, clip, cull);
  }
  gl_->BindBuffer(GL_ARRAY_BUFFER, 0);
  gl_->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
  if (program_ != 0) gl_->UseProgram(0);
  gl_->Disable(GL_CULL_FACE);
  gl_->LightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  throw_on_gl_error("drawing the scene");
}

void GlScene::draw_visible_clusters(const GpuMesh& m, const geometry::PinholeIntrinsics& K, const geometry::Posed& X_WC,
                                    const ClipRange& clip, bool back_faces_culled) {
  if (m.clusters.empty()) {
    gl_->DrawElements(GL_TRIANGLES, m.index_count, GL_UNSIGNED_INT, byte_offset(0));
    return;
  }
  const geometry::Posed X_CT = X_WC.inverse() * m.X_WT;
  const Eigen::Vector3d eye_T = X_CT.inverse().translation();
  const double scale_m = m.extent_m + m.X_WT.translation().norm() + X_WC.translation().norm();
  range_counts_.clear();
  range_offsets_.clear();
  int open_end = -1;  // one past the last triangle of the range being extended
  for (const TriangleCluster& c : m.clusters) {
    const bool hidden = outside_view(c, X_CT * c.centre_T, K, clip) || (back_faces_culled && faces_away(c, eye_T, scale_m));
    if (hidden) continue;
    if (c.first_triangle == open_end) {
      range_counts_.back() += 3 * c.triangle_count;
    } else {
      range_counts_.push_back(3 * c.triangle_count);
      range_offsets_.push_back(byte_offset(3 * sizeof(GLuint) * static_cast<std::size_t>(c.first_triangle)));
    }
    open_end = c.first_triangle + c.triangle_count;
  }
  if (range_counts_.size() == 1) {
    gl_->DrawElements(GL_TRIANGLES, range_counts_.front(), GL_UNSIGNED_INT, range_offsets_.front());
  } else if (!range_counts_.empty()) {
    gl_->MultiDrawElements(GL_TRIANGLES, range_counts_.data(), GL_UNSIGNED_INT, range_offsets_.data(),
                           static_cast<GLsizei>(range_counts_.size()));
  }
}

void GlScene::read_colour(int width, int height, io::RgbImage& out) {
  out.width = width;
  out.height = height;
  out.rgb.resize(3 * static_cast<std::size_t>(width) * height);
  gl_->ReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, out.rgb.data());
  throw_on_gl_error("reading the colour buffer");
  if (!pack_invert_) {  // GL returns rows bottom up
    const std::size_t row = 3 * static_cast<std::size_t>(width);
    for (int top = 0, bottom = height - 1; top < bottom; ++top, --bottom) {
      std::swap_ranges(out.rgb.begin() + static_cast<std::ptrdiff_t>(top * row),
                       out.rgb.begin() + static_cast<std::ptrdiff_t>((top + 1) * row),
                       out.rgb.begin() + static_cast<std::ptrdiff_t>(bottom * row));
    }
  }
}

void GlScene::read_depth(int width, int height, const ClipRange& clip, io::DepthImage& out) {
  const std::size_t count = static_cast<std::size_t>(width) * height;
  depth_scratch_.resize(count);
  gl_->ReadPixels(0, 0, width, height, GL_DEPTH_COMPONENT, GL_FLOAT, depth_scratch_.data());
  throw_on_gl_error("reading the depth buffer");
  out.width = width;
  out.height = height;
  out.depth_m.resize(count);
  const double f = clip.far_m, fn = clip.far_m * clip.near_m, f_minus_n = clip.far_m - clip.near_m;
  for (int r = 0; r < height; ++r) {
    const int v = pack_invert_ ? r : height - 1 - r;
    const float* src = depth_scratch_.data() + static_cast<std::size_t>(r) * width;
    float* dst = out.depth_m.data() + static_cast<std::size_t>(v) * width;
    // metric_depth() inlined so the loop vectorises (it was ~4 % of a 100 k-triangle view).
    for (int u = 0; u < width; ++u) {
      const double z_b = src[u];
      dst[u] = z_b >= 1.0 ? 0.0f : static_cast<float>(fn / (f - z_b * f_minus_n));  // the cleared 1.0 gives 0
    }
  }
}

std::string GlScene::driver_description() const {
  const auto str = [this](GLenum e) {
    const auto* s = reinterpret_cast<const char*>(gl_->GetString(e));
    return std::string(s != nullptr ? s : "?");
  };
  return str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
}

void GlScene::throw_on_gl_error(const char* during) const {
  const GLenum error = gl_->GetError();
  if (error == GL_NO_ERROR) return;
  const char* name = error == GL_INVALID_ENUM        ? "GL_INVALID_ENUM"
                     : error == GL_INVALID_VALUE     ? "GL_INVALID_VALUE"
                     : error == GL_INVALID_OPERATION ? "GL_INVALID_OPERATION"
                     : error == GL_OUT_OF_MEMORY     ? "GL_OUT_OF_MEMORY"
                                                     : "an OpenGL error";
  throw std::runtime_error(std::string("OpenGL: ") + name + " (" + std::to_string(error) + ") while " + during);
}

}  // namespace vbic::render::detail
