#include "lfd/gl/module_renderer.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include <Eigen/LU>

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

// The triangles the CPU replay made, already in display mm (lfd_module_position: shader_draws.cc).
constexpr const char* kVertexHead = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec4 colour;
out vec4 v_colour;
out float lfd_z;
)";
constexpr const char* kVertexMain = R"(
void main() {
  v_colour = colour;
  gl_Position = lfd_module_position(position);
}
)";

// Light that reaches the screen in this display copy only (the others are other passes).
constexpr const char* kFragmentHead = R"(#version 330 core
in vec4 v_colour;
in float lfd_z;
layout(location = 0) out vec4 out_colour;
layout(location = 1) out float out_z;
)";
constexpr const char* kFragmentMain = R"(
void main() {
  if (lfd_misses_screen()) discard;
  out_colour = v_colour;
  out_z = lfd_z;
}
)";

GLuint Compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw InputError(fmt::format("gl back end: shader does not compile: {}", log));
  }
  return s;
}

}  // namespace

EyeToDisplay MapEyeToDisplay(const EyeFrame& frame, const Display& display, std::optional<double> central_distance,
                             const std::optional<ClipDepthRange>& shader_depths) {
  const bool shaders = shader_depths && shader_depths->vertices > 0;
  LFD_REQUIRE(!frame.triangles.empty() || shaders, "gl back end: frame {} draws no triangles", frame.index);
  LFD_REQUIRE(!shaders || !shader_depths->all_w_one,
              "gl back end: frame {}: every vertex its shader programs draw has clip w = 1, an orthographic projection; it has no "
              "viewpoint to put the observer at, and lfd maps shader programs with a perspective projection (w = the distance in "
              "front of the eye)",
              frame.index);
  const Eigen::Matrix4d& p = frame.triangles.empty() ? Eigen::Matrix4d(Eigen::Matrix4d::Identity()) : frame.projection;
  const bool orthographic = !frame.triangles.empty() && std::abs(p(3, 2)) < 1e-9 && std::abs(p(3, 3) - 1) < 1e-9;
  const bool perspective = frame.triangles.empty() || (std::abs(p(3, 2) + 1) < 1e-9 && std::abs(p(3, 3)) < 1e-9);
  LFD_REQUIRE(perspective || orthographic, "gl back end: frame {}'s projection is neither a perspective frustum nor orthographic",
              frame.index);
  // x_ndc = (xs·x + xo·z) / −z, y_ndc likewise (glFrustum's matrix).
  const double xs = p(0, 0), xo = p(0, 2), ys = p(1, 1), yo = p(1, 2);
  double c = central_distance.value_or(0.0);
  if (!central_distance) {
    double near = 1e300, far = -1e300;  // distances in front of the eye, −z
    for (const EyeTriangle& t : frame.triangles) {
      for (const Eigen::Vector3d& v : t.eye) {
        near = std::min(near, -v.z());
        far = std::max(far, -v.z());
      }
    }
    if (shaders) {
      near = std::min(near, shader_depths->near_w);
      far = std::max(far, shader_depths->far_w);
    }
    c = 0.5 * (near + far);
  }
  LFD_REQUIRE(std::isfinite(c) && c > 0, "gl back end: frame {}: the central plane's distance {} is not in front of the eye", frame.index, c);
  // With the observer V at the program's eye, an eye point (x, y, z) at distance d = −z goes to
  //   P_x = V_x + a·(x + (xo/xs)·z) + V_x·z/c,  P_y likewise with yo/ys and V_y,  P_z = V_z + (V_z/c)·z,
  // so that V sees P where the program's image has it, the plane d = c on the screen (P_z = 0),
  // and the program's picture as large as fits the screen without distortion:
  // a = min(W/2·xs, H/2·ys)/c (its aspect kept).
  const Eigen::Vector3d v = display.observer();
  const double hw = display.screen_width_mm() / 2, hh = display.screen_height_mm() / 2;
  EyeToDisplay m;
  m.central_distance = c;
  // Shader programs: their picture's aspect is their viewport's (the screen's without one).
  const double aspect = frame.viewport[2] > 0 && frame.viewport[3] > 0 ? static_cast<double>(frame.viewport[2]) / frame.viewport[3] : hw / hh;
  m.clip_kx = std::min(hw, hh * aspect);
  m.clip_ky = std::min(hw / aspect, hh);
  if (frame.triangles.empty()) return m;
  if (orthographic) {
    // x_ndc = xs·x + xo (glOrtho): the view's box as an object on the display, its visible
    // width or height filling the screen (aspect kept), as deep as it is wide (mm per unit
    // alike on every axis), the plane at distance c on the screen.
    const double a = std::min(hw * p(0, 0), hh * p(1, 1));
    m.display_from_eye << a, 0, 0, a * p(0, 3) / p(0, 0),  //
        0, a, 0, a * p(1, 3) / p(1, 1),                     //
        0, 0, a, a * c;
    return m;
  }
  const double a = std::min(hw * xs, hh * ys) / c;
  m.display_from_eye << a, 0, a * xo / xs + v.x() / c, v.x(),  //
      0, a, a * yo / ys + v.y() / c, v.y(),                     //
      0, 0, v.z() / c, v.z();
  return m;
}

struct ModuleRenderer::Impl {
  const Display& display;
  EGLDisplay egl = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint program = 0, vao = 0, vbo = 0, fbo = 0, colour_rb = 0, z_rb = 0, depth_rb = 0;
  GLsizei count = 0;
  int width = 0, height = 0;
  Eigen::Vector4f clear{0, 0, 0, 0};
  std::unique_ptr<ShaderDraws> shader_draws;
  std::vector<std::string> skipped;
  explicit Impl(const Display& d) : display(d) {}
};

ModuleRenderer::ModuleRenderer(const Display& display) : impl_(std::make_unique<Impl>(display)) {
  Impl& m = *impl_;
  m.width = display.module(0).width();
  m.height = display.module(0).height();
  for (int i = 1; i < display.num_modules(); ++i) {
    LFD_REQUIRE(display.module(i).width() == m.width && display.module(i).height() == m.height,
                "gl back end: modules of different sizes ({}: {}×{}) are not supported yet", i, display.module(i).width(),
                display.module(i).height());
  }
  const auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  LFD_REQUIRE(get_platform_display, "gl back end: EGL has no eglGetPlatformDisplayEXT (install libegl-mesa0)");
  m.egl = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  LFD_REQUIRE(m.egl != EGL_NO_DISPLAY && eglInitialize(m.egl, &major, &minor),
              "gl back end: no surfaceless EGL display (Mesa's EGL_MESA_platform_surfaceless; install libegl-mesa0)");
  LFD_REQUIRE(eglBindAPI(EGL_OPENGL_API), "gl back end: EGL cannot bind OpenGL");
  const EGLint config_attributes[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  eglChooseConfig(m.egl, config_attributes, &config, 1, &configs);
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  m.context = eglCreateContext(m.egl, configs > 0 ? config : EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, context_attributes);
  LFD_REQUIRE(m.context != EGL_NO_CONTEXT, "gl back end: no OpenGL 3.3 core context (EGL error {:#x})", eglGetError());
  LFD_REQUIRE(eglMakeCurrent(m.egl, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context), "gl back end: cannot make the context current");

  const std::string vertex_shader = std::string(kVertexHead) + kModuleProjectionGlsl + kVertexMain;
  const std::string fragment_shader = std::string(kFragmentHead) + kScreenTestGlsl + kFragmentMain;
  const GLuint vs = Compile(GL_VERTEX_SHADER, vertex_shader.c_str()), fs = Compile(GL_FRAGMENT_SHADER, fragment_shader.c_str());
  m.program = glCreateProgram();
  glAttachShader(m.program, vs);
  glAttachShader(m.program, fs);
  glLinkProgram(m.program);
  GLint linked = 0;
  glGetProgramiv(m.program, GL_LINK_STATUS, &linked);
  if (!linked) {
    char log[2048] = {0};
    glGetProgramInfoLog(m.program, sizeof log, nullptr, log);
    throw InputError(fmt::format("gl back end: the module shaders do not link ({}); expected GLSL 3.30 on {}", log,
                                 reinterpret_cast<const char*>(glGetString(GL_RENDERER))));
  }
  glDeleteShader(vs);
  glDeleteShader(fs);
  glGenVertexArrays(1, &m.vao);
  glGenBuffers(1, &m.vbo);
  glGenFramebuffers(1, &m.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  const auto renderbuffer = [&](GLenum format, GLenum attachment) {
    GLuint rb = 0;
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, format, m.width, m.height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
    return rb;
  };
  m.colour_rb = renderbuffer(GL_RGBA8, GL_COLOR_ATTACHMENT0);
  m.z_rb = renderbuffer(GL_R32F, GL_COLOR_ATTACHMENT1);
  m.depth_rb = renderbuffer(GL_DEPTH_COMPONENT32F, GL_DEPTH_ATTACHMENT);
  const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, buffers);
  LFD_REQUIRE(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE, "gl back end: the module framebuffer is incomplete");
  m.shader_draws = std::make_unique<ShaderDraws>();
}

EyeToDisplay ModuleRenderer::SetFrame(const EyeFrame& frame, std::optional<double> central_distance) {
  Impl& m = *impl_;
  m.shader_draws->SetFrame(frame);
  std::optional<ClipDepthRange> depths;
  if (!m.shader_draws->empty()) depths = m.shader_draws->Measure();
  const EyeToDisplay mapping = MapEyeToDisplay(frame, m.display, central_distance ? central_distance : frame.central_distance, depths);
  m.shader_draws->SetMapping(mapping.central_distance, mapping.clip_kx, mapping.clip_ky);
  SetTriangles(frame.triangles, mapping, frame.clear_colour);
  m.skipped = frame.skipped;
  return mapping;
}

const std::vector<std::string>& ModuleRenderer::skipped() const { return impl_->skipped; }

ModuleRenderer::~ModuleRenderer() {
  Impl& m = *impl_;
  if (m.egl == EGL_NO_DISPLAY) return;
  if (m.context != EGL_NO_CONTEXT) {
    glDeleteFramebuffers(1, &m.fbo);
    const GLuint rbs[] = {m.colour_rb, m.z_rb, m.depth_rb};
    glDeleteRenderbuffers(3, rbs);
    glDeleteBuffers(1, &m.vbo);
    glDeleteVertexArrays(1, &m.vao);
    glDeleteProgram(m.program);
    m.shader_draws.reset();
    eglMakeCurrent(m.egl, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(m.egl, m.context);
  }
  eglTerminate(m.egl);
}

std::string ModuleRenderer::renderer() const { return reinterpret_cast<const char*>(glGetString(GL_RENDERER)); }

void ModuleRenderer::SetTriangles(const std::vector<EyeTriangle>& triangles, const EyeToDisplay& mapping,
                                  const Eigen::Vector4f& clear_colour) {
  Impl& m = *impl_;
  std::vector<float> data;
  data.reserve(triangles.size() * 3 * 7);
  for (const EyeTriangle& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = mapping.Apply(t.eye[static_cast<size_t>(k)]);
      const Eigen::Vector4f& c = t.colour[static_cast<size_t>(k)];
      data.insert(data.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), c.x(), c.y(), c.z(), c.w()});
    }
  }
  glBindVertexArray(m.vao);
  glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  m.count = static_cast<GLsizei>(triangles.size() * 3);
  m.clear = clear_colour;
}

ModuleRender ModuleRenderer::Render(int module) {
  Impl& m = *impl_;
  const Display& d = m.display;
  const ModuleProjection& mp = d.module(module);
  const Eigen::Vector3d v = d.observer();
  const double w = d.screen_width_mm(), eta = d.eta();
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glViewport(0, 0, m.width, m.height);
  const float clear_colour[] = {m.clear.x(), m.clear.y(), m.clear.z(), 1.0f};
  const float nan_z[] = {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0};
  glClearBufferfv(GL_COLOR, 0, clear_colour);
  glClearBufferfv(GL_COLOR, 1, nan_z);
  glClear(GL_DEPTH_BUFFER_BIT);
  ModulePass pass;
  pass.observer = v.cast<float>();
  pass.pixel_from_display.setZero();
  pass.pixel_from_display.topRows<3>() = mp.pixel_from_display().cast<float>();
  pass.pixel_from_display(3, 3) = 1;
  Eigen::Matrix3d pixel_from_screen;  // the module's projection of the plane z = 0 (its x, y and constant columns)
  pixel_from_screen << mp.pixel_from_display().col(0), mp.pixel_from_display().col(1), mp.pixel_from_display().col(3);
  pass.screen_from_pixel = pixel_from_screen.inverse().cast<float>();
  pass.size = Eigen::Vector2f(static_cast<float>(m.width), static_cast<float>(m.height));
  pass.half_screen = Eigen::Vector2f(static_cast<float>(w / 2), static_cast<float>(d.screen_height_mm() / 2));
  const bool shader_draws = !m.shader_draws->empty();
  const int max_fold = d.mirrors() ? kMaxMirrorFolds : 0;
  for (int fold = -max_fold; fold <= max_fold; ++fold) {
    // The module (mirrored for this copy) as the emitter E; O_x = (1−η)V_x + η(E_x + (S_x − E_x)k).
    const Eigen::Vector3d e(FoldX(mp.centre().x(), fold, w), mp.centre().y(), mp.centre().z());
    const double k = (v.z() - e.z()) / (0.0 - e.z());
    pass.alpha = static_cast<float>((1 - eta) * v.x() + eta * e.x() * (1 - k));
    pass.beta = static_cast<float>(eta * k);
    // UnfoldX: x + fold·W (even folds) or fold·W − x (odd).
    pass.fold_sign = fold % 2 == 0 ? 1.0f : -1.0f;
    pass.fold_offset = static_cast<float>(fold * w);
    pass.odd_fold = fold % 2 != 0;
    // The CPU replay's triangles: always depth-tested.
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glUseProgram(m.program);
    SetModulePassUniforms(m.program, pass);
    glBindVertexArray(m.vao);
    if (m.count > 0) glDrawArrays(GL_TRIANGLES, 0, m.count);
    if (shader_draws) m.shader_draws->Draw(pass, &m.skipped);
  }
  ModuleRender out;
  cv::Mat rgba(m.height, m.width, CV_8UC4);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, m.width, m.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat z(m.height, m.width, CV_32F);
  glReadBuffer(GL_COLOR_ATTACHMENT1);
  glReadPixels(0, 0, m.width, m.height, GL_RED, GL_FLOAT, z.data);
  cv::flip(rgba, rgba, 0);  // GL's rows are bottom-up
  cv::flip(z, out.depth, 0);
  out.colour = cv::Mat(m.height, m.width, CV_8UC3);
  const int from_to[] = {0, 2, 1, 1, 2, 0};
  cv::mixChannels(&rgba, 1, &out.colour, 1, from_to, 3);
  return out;
}

}  // namespace lfd
