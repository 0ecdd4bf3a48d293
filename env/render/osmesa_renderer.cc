#include "env/render/osmesa_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "core/error.h"
#include "env/render/osmesa_shaders.h"
#include "env/scene_texture.h"

namespace budvln::env {

namespace {

constexpr int kGlMajor = 3;
constexpr int kGlMinor = 3;
// Far clipping plane (m): beyond any house, so only the near plane clips,
// as in the ray caster. A 32-bit float depth buffer keeps depth ordering
// exact to well under a millimetre at render.max_depth_m.
constexpr float kFarPlaneM = 1000.f;
constexpr float kMaxChannel = 255.f;

struct GlVertex {
  float pos[3];
  float normal[3];
  float rgb[3];
  int32_t texture;
  float light_front[4];
  float light_back[4];
  float shading_normal[3];  // foreign scenes' vertex normals (scene.h), else 0
  float uv[2];
  float color[3];
  float texel_density;
};

std::string ShaderLog(GLuint object, bool program) {
  GLint length = 0;
  if (program) {
    glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  } else {
    glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  }
  std::string log(static_cast<size_t>(length > 0 ? length : 1), '\0');
  if (program) {
    glGetProgramInfoLog(object, length, nullptr, log.data());
  } else {
    glGetShaderInfoLog(object, length, nullptr, log.data());
  }
  for (char& c : log) {
    if (c == '\n') c = ' ';
  }
  return log;
}

GLuint Compile(GLenum kind, const std::string& source) {
  const GLuint shader = glCreateShader(kind);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = ShaderLog(shader, false);
    glDeleteShader(shader);
    Fail("osmesa: {} shader does not compile: {}", kind == GL_VERTEX_SHADER ? "vertex" : "fragment",
         log);
  }
  return shader;
}

void CheckGl(const char* what) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) Fail("osmesa: {}: GL error 0x{:x}", what, static_cast<unsigned>(e));
}

void SetRasterThreads(int threads) {
  static std::once_flag once;
  std::call_once(once, [threads] {
    // Mesa reads it when the first context is made; overwrite = 0 lets a
    // user's LP_NUM_THREADS win.
    // Once, before the first context (call_once): the process's only setenv.
    setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 0);  // NOLINT(concurrency-mt-unsafe)
  });
}

}  // namespace

struct OsmesaRenderer::Gl {
  OSMesaContext context = nullptr;
  // OSMesa needs a default colour buffer to make a context current; views are
  // drawn into `fbo`, so a single pixel suffices.
  std::array<uint8_t, 4> dummy{};
  GLuint program = 0, vao = 0, vbo = 0, fbo = 0;
  std::array<GLuint, 3> renderbuffers{};  // colour, depth in metres, z-buffer
  GLsizei vertex_count = 0;
  GLint u_view_proj = -1, u_cam = -1, u_forward = -1, u_max_depth = -1;
  GLint u_has_image = -1, u_levels = -1, u_pixel_angle = -1;
  // The scene's images (scene.h), and the runs of vertices drawn with each:
  // triangles are uploaded grouped by image, in scene order within a group.
  std::vector<GLuint> textures;
  struct Draw {
    GLint first;
    GLsizei count;
    int image;  // -1: none
  };
  std::vector<Draw> draws;

  // Runs also when the renderer's constructor throws half way.
  ~Gl() {
    if (context == nullptr) return;
    if (OSMesaMakeCurrent(context, dummy.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      glDeleteFramebuffers(1, &fbo);  // zero names are ignored by GL
      glDeleteRenderbuffers(3, renderbuffers.data());
      glDeleteBuffers(1, &vbo);
      if (!textures.empty())
        glDeleteTextures(static_cast<GLsizei>(textures.size()), textures.data());
      glDeleteVertexArrays(1, &vao);
      glDeleteProgram(program);
    }
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context);
  }
};

OsmesaRenderer::OsmesaRenderer(const RenderConfig& config, std::shared_ptr<const RenderScene> scene)
    : Renderer(config, std::move(scene)),
      gl_(std::make_unique<Gl>()),
      owner_(std::this_thread::get_id()) {
  SetRasterThreads(this->config().osmesa_raster_threads);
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
                         kGlMajor,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         kGlMinor,
                         0};
  gl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (gl_->context == nullptr) {
    Fail("osmesa: cannot create a GL {}.{} core context", kGlMajor, kGlMinor);
  }
  MakeCurrent();

  // Program.
  const bool surface = render_scene().has_surface_attributes();
  const GLuint vs = Compile(GL_VERTEX_SHADER, OsmesaVertexShader(surface));
  const GLuint fs = Compile(GL_FRAGMENT_SHADER, OsmesaFragmentShader(surface));
  gl_->program = glCreateProgram();
  glAttachShader(gl_->program, vs);
  glAttachShader(gl_->program, fs);
  glLinkProgram(gl_->program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint linked = 0;
  glGetProgramiv(gl_->program, GL_LINK_STATUS, &linked);
  if (!linked) Fail("osmesa: shaders do not link: {}", ShaderLog(gl_->program, true));
  glUseProgram(gl_->program);
  gl_->u_view_proj = glGetUniformLocation(gl_->program, "u_view_proj");
  gl_->u_cam = glGetUniformLocation(gl_->program, "u_cam");
  gl_->u_forward = glGetUniformLocation(gl_->program, "u_forward");
  gl_->u_max_depth = glGetUniformLocation(gl_->program, "u_max_depth");
  glUniform1f(glGetUniformLocation(gl_->program, "u_ambient"),
              static_cast<float>(this->config().ambient));
  glUniform1f(glGetUniformLocation(gl_->program, "u_intensity"),
              static_cast<float>(this->config().light_intensity));
  glUniform1f(glGetUniformLocation(gl_->program, "u_falloff"),
              static_cast<float>(this->config().light_falloff));
  glUniform1f(gl_->u_max_depth, static_cast<float>(this->config().max_depth_m));
  glUniform1f(glGetUniformLocation(gl_->program, "u_eye_light"), lights().empty() ? 1.f : 0.f);
  glUniform1i(glGetUniformLocation(gl_->program, "u_image"), 0);  // texture unit 0
  gl_->u_has_image = glGetUniformLocation(gl_->program, "u_has_image");
  gl_->u_levels = glGetUniformLocation(gl_->program, "u_levels");
  gl_->u_pixel_angle = glGetUniformLocation(gl_->program, "u_pixel_angle");
  // One pixel's angle, as the ray caster computes it (camera.h).
  glUniform1f(gl_->u_pixel_angle,
              2.f * MakeCamera(Pose{}, this->config()).tan_half_hfov / static_cast<float>(width()));

  // Geometry: three vertices per triangle, so per-triangle values can be
  // flat; grouped by image (stable: generated scenes keep scene order).
  const Scene& s = render_scene().scene();
  const auto& tris = render_scene().triangles();
  const auto& image_triangles = render_scene().image_triangles();
  std::vector<uint32_t> order(tris.size());
  for (size_t t = 0; t < order.size(); ++t) order[t] = static_cast<uint32_t>(t);
  std::stable_sort(order.begin(), order.end(),
                   [&tris](uint32_t a, uint32_t b) { return tris[a].image < tris[b].image; });
  std::vector<GlVertex> vertices(3 * tris.size());
  for (size_t slot = 0; slot < order.size(); ++slot) {
    const size_t t = order[slot];
    const ShadeTriangle& st = tris[t];
    const int image = st.image;
    if (gl_->draws.empty() || gl_->draws.back().image != image) {
      gl_->draws.push_back({static_cast<GLint>(3 * slot), 0, image});
    }
    gl_->draws.back().count += 3;
    GlVertex proto{};
    for (int k = 0; k < 3; ++k) {
      proto.normal[k] = st.normal[k];
      proto.rgb[k] = st.rgb[k];
    }
    proto.texture = static_cast<int32_t>(st.texture);
    const auto set_light = [this](int room, float* out) {
      if (room < 0) return;
      const Vec3f& l = lights()[static_cast<size_t>(room)];
      out[0] = l[0];
      out[1] = l[1];
      out[2] = l[2];
      out[3] = 1.f;
    };
    set_light(st.room_front, proto.light_front);
    set_light(st.room_back, proto.light_back);
    proto.color[0] = proto.color[1] = proto.color[2] = 1.f;
    proto.texel_density = image_triangles.empty() ? 0.f : image_triangles[t].texel_density;
    for (int k = 0; k < 3; ++k) {
      GlVertex& v = vertices[3 * slot + k];
      v = proto;
      const uint32_t index = s.triangles[t][k];
      const Vec3f& p = s.vertices[index];
      v.pos[0] = p[0];
      v.pos[1] = p[1];
      v.pos[2] = p[2];
      for (int c = 0; c < 3; ++c) {
        if (!s.normals.empty()) v.shading_normal[c] = s.normals[index][c];
        if (!s.colors.empty()) v.color[c] = s.colors[index][c];
      }
      if (!s.uvs.empty()) {
        v.uv[0] = s.uvs[index][0];
        v.uv[1] = s.uvs[index][1];
      }
    }
  }
  gl_->vertex_count = static_cast<GLsizei>(vertices.size());
  glGenVertexArrays(1, &gl_->vao);
  glBindVertexArray(gl_->vao);
  glGenBuffers(1, &gl_->vbo);
  glBindBuffer(GL_ARRAY_BUFFER, gl_->vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(GlVertex)),
               vertices.data(), GL_STATIC_DRAW);
  const auto attrib = [](GLuint location, GLint size, size_t offset) {
    glEnableVertexAttribArray(location);
    // GL takes the attribute's byte offset in the bound buffer as a pointer.
    glVertexAttribPointer(location, size, GL_FLOAT, GL_FALSE, sizeof(GlVertex),
                          // NOLINTNEXTLINE(performance-no-int-to-ptr)
                          reinterpret_cast<const void*>(offset));
  };
  attrib(kAttrPosition, 3, offsetof(GlVertex, pos));
  attrib(kAttrNormal, 3, offsetof(GlVertex, normal));
  attrib(kAttrRgb, 3, offsetof(GlVertex, rgb));
  glEnableVertexAttribArray(kAttrTexture);
  glVertexAttribIPointer(kAttrTexture, 1, GL_INT, sizeof(GlVertex),
                         // NOLINTNEXTLINE(performance-no-int-to-ptr): GL's buffer offset
                         reinterpret_cast<const void*>(offsetof(GlVertex, texture)));
  attrib(kAttrLightFront, 4, offsetof(GlVertex, light_front));
  attrib(kAttrLightBack, 4, offsetof(GlVertex, light_back));
  attrib(kAttrShadingNormal, 3, offsetof(GlVertex, shading_normal));
  attrib(kAttrUv, 2, offsetof(GlVertex, uv));
  attrib(kAttrColor, 3, offsetof(GlVertex, color));
  attrib(kAttrTexelDensity, 1, offsetof(GlVertex, texel_density));
  CheckGl("uploading the scene");

  // Images, with the mip levels the scene made (scene_texture.h), so GL
  // filters the same pyramid the ray caster does (within llvmpipe's
  // filtering precision).
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  gl_->textures.resize(s.images.size());
  if (!s.images.empty()) {
    glGenTextures(static_cast<GLsizei>(s.images.size()), gl_->textures.data());
  }
  for (size_t i = 0; i < s.images.size(); ++i) {
    const TextureImage& image = s.images[i];
    glBindTexture(GL_TEXTURE_2D, gl_->textures[i]);
    for (size_t level = 0; level < image.levels.size(); ++level) {
      const MipLevel& l = image.levels[level];
      glTexImage2D(GL_TEXTURE_2D, static_cast<GLint>(level), GL_RGB8, l.width, l.height, 0, GL_RGB,
                   GL_UNSIGNED_BYTE, l.rgb.data());
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL,
                    static_cast<GLint>(image.levels.size() - 1));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GlOfWrap(image.wrap_u));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GlOfWrap(image.wrap_v));
  }
  CheckGl("uploading the scene's images");

  // Offscreen targets.
  glGenFramebuffers(1, &gl_->fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, gl_->fbo);
  glGenRenderbuffers(3, gl_->renderbuffers.data());
  const GLenum formats[3] = {GL_RGBA8, GL_R32F, GL_DEPTH_COMPONENT32F};
  const GLenum attachments[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_DEPTH_ATTACHMENT};
  for (int i = 0; i < 3; ++i) {
    glBindRenderbuffer(GL_RENDERBUFFER, gl_->renderbuffers[i]);
    glRenderbufferStorage(GL_RENDERBUFFER, formats[i], width(), height());
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachments[i], GL_RENDERBUFFER,
                              gl_->renderbuffers[i]);
  }
  const GLenum draw[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, draw);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    Fail("osmesa: the {}x{} offscreen framebuffer is incomplete", width(), height());
  }
  glViewport(0, 0, width(), height());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DITHER);
  glDisable(GL_BLEND);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  CheckGl("making the framebuffer");
}

OsmesaRenderer::~OsmesaRenderer() {
  BUDVLN_CHECK(std::this_thread::get_id() == owner_)
      << "an OsmesaRenderer must be destroyed on the thread that made it";
}

void OsmesaRenderer::MakeCurrent() {
  if (OSMesaGetCurrentContext() == gl_->context) return;
  if (!OSMesaMakeCurrent(gl_->context, gl_->dummy.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    Fail("osmesa: cannot make the context current");
  }
}

void OsmesaRenderer::DrawView(const Camera& cam, uint8_t* rgb, float* depth) {
  BUDVLN_CHECK(std::this_thread::get_id() == owner_)
      << "an OsmesaRenderer must be used on the thread that made it";
  MakeCurrent();
  // Clip coordinates (see camera.h): x = right.d / tan_h, y = -up.d / tan_v
  // (flipped: row 0 on top), w = forward.d, z maps [near, far] to [-1, 1];
  // d = p - origin. Column-major for glUniformMatrix4fv.
  const auto dot = [](const Vec3f& a, const Vec3f& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  const float n = cam.near_m;
  const float f = kFarPlaneM;
  const float za = (f + n) / (f - n);
  const float zb = -2.f * f * n / (f - n);
  const float sx = 1.f / cam.tan_half_hfov;
  const float sy = -1.f / cam.tan_half_vfov;
  const Vec3f& r = cam.right;
  const Vec3f& u = cam.up;
  const Vec3f& w = cam.forward;
  const Vec3f& o = cam.origin;
  const float rows[4][4] = {
      {sx * r[0], sx * r[1], sx * r[2], -sx * dot(r, o)},
      {sy * u[0], sy * u[1], sy * u[2], -sy * dot(u, o)},
      {za * w[0], za * w[1], za * w[2], -za * dot(w, o) + zb},
      {w[0], w[1], w[2], -dot(w, o)},
  };
  float m[16];
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) m[col * 4 + row] = rows[row][col];
  }
  glUniformMatrix4fv(gl_->u_view_proj, 1, GL_FALSE, m);
  glUniform3f(gl_->u_cam, o[0], o[1], o[2]);
  glUniform3f(gl_->u_forward, w[0], w[1], w[2]);

  const auto& bg = config().background_rgb;
  const float clear_rgb[4] = {static_cast<float>(bg[0]) / kMaxChannel,
                              static_cast<float>(bg[1]) / kMaxChannel,
                              static_cast<float>(bg[2]) / kMaxChannel, 1.f};
  const float clear_depth[4] = {cam.max_depth_m, 0.f, 0.f, 0.f};
  const float clear_z = 1.f;
  glClearBufferfv(GL_COLOR, 0, clear_rgb);
  glClearBufferfv(GL_COLOR, 1, clear_depth);
  glClearBufferfv(GL_DEPTH, 0, &clear_z);
  for (const Gl::Draw& d : gl_->draws) {
    if (d.image >= 0) {
      glActiveTexture(GL_TEXTURE0);
      glBindTexture(GL_TEXTURE_2D, gl_->textures[static_cast<size_t>(d.image)]);
      glUniform1f(gl_->u_levels,
                  static_cast<float>(render_scene().scene().images[d.image].levels.size()));
    }
    glUniform1f(gl_->u_has_image, d.image >= 0 ? 1.f : 0.f);
    glDrawArrays(GL_TRIANGLES, d.first, d.count);
  }
  if (rgb != nullptr) {
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, width(), height(), GL_RGB, GL_UNSIGNED_BYTE, rgb);
  }
  if (depth != nullptr) {
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, width(), height(), GL_RED, GL_FLOAT, depth);
  }
}

}  // namespace budvln::env
