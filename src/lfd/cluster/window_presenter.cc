#include "lfd/cluster/window_presenter.h"

#include <cstdlib>

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>

#include <opencv2/core.hpp>

#include "lfd/util/error.h"
#include "lfd/util/log.h"

namespace lfd {
namespace {

// GLFW is one per process, initialised on first use and left to the process's exit (closing
// the X connection is the exit's; glfwTerminate would unload the GL driver before
// LeakSanitizer's report, hiding whose its one-off allocations are).
bool InitGlfw() {
  static const bool ok = [] {
    glfwSetErrorCallback([](int code, const char* text) { spdlog::debug("glfw error {}: {}", code, text); });
    return glfwInit() == GLFW_TRUE;
  }();
  return ok;
}

#ifndef GL_BGR
#define GL_BGR 0x80E0
#endif

}  // namespace

bool WindowsAvailable() {
  const char* display = std::getenv("DISPLAY");
  return display != nullptr && *display != '\0' && InitGlfw();
}

struct WindowPresenter::Impl {
  WindowOptions options;
  GLFWwindow* window = nullptr;
  std::vector<GLuint> textures;
  std::vector<cv::Size> sizes;
  int width = 0, height = 0;  // framebuffer
  cv::Mat last;               // the last frame's framebuffer (read_back)

  void Create(const std::vector<cv::Mat>& modules) {
    int total_w = 0, max_h = 0;
    for (const cv::Mat& m : modules) {
      total_w += m.cols;
      max_h = std::max(max_h, m.rows);
      sizes.push_back(m.size());
    }
    GLFWmonitor* monitor = nullptr;
    if (options.monitor >= 0) {
      int count = 0;
      GLFWmonitor** monitors = glfwGetMonitors(&count);
      LFD_REQUIRE(options.monitor < count, "window: monitor {} asked for, this display has {}", options.monitor, count);
      monitor = monitors[options.monitor];
      const GLFWvidmode* mode = glfwGetVideoMode(monitor);
      total_w = mode->width;
      max_h = mode->height;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    window = glfwCreateWindow(total_w, max_h, options.title.c_str(), monitor, nullptr);
    LFD_REQUIRE(window != nullptr, "window: cannot open a {}×{} OpenGL 2.1 window", total_w, max_h);
    glfwMakeContextCurrent(window);
    glfwSwapInterval(options.vsync ? 1 : 0);
    glfwGetFramebufferSize(window, &width, &height);
    textures.resize(modules.size());
    glGenTextures(static_cast<GLsizei>(textures.size()), textures.data());
    for (size_t k = 0; k < modules.size(); ++k) {
      glBindTexture(GL_TEXTURE_2D, textures[k]);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, modules[k].cols, modules[k].rows, 0, GL_BGR, GL_UNSIGNED_BYTE, nullptr);
    }
  }
};

WindowPresenter::WindowPresenter(const WindowOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  LFD_REQUIRE(WindowsAvailable(), "window: no display to open a window on (DISPLAY is {}; under no X server, run "
                                  "through xvfb-run)", std::getenv("DISPLAY") ? std::getenv("DISPLAY") : "unset");
}

WindowPresenter::~WindowPresenter() {
  if (impl_->window) {
    glfwMakeContextCurrent(impl_->window);
    glDeleteTextures(static_cast<GLsizei>(impl_->textures.size()), impl_->textures.data());
    glfwDestroyWindow(impl_->window);
  }
}

bool WindowPresenter::closed() const { return impl_->window && glfwWindowShouldClose(impl_->window); }

void WindowPresenter::Present(const FrameMessage&, int, const std::vector<cv::Mat>& modules) {
  Impl& m = *impl_;
  if (!m.window) m.Create(modules);
  LFD_REQUIRE(modules.size() == m.sizes.size(), "window: {} module images, the window shows {}", modules.size(),
              m.sizes.size());
  glfwMakeContextCurrent(m.window);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  for (size_t k = 0; k < modules.size(); ++k) {
    const cv::Mat& im = modules[k];
    LFD_REQUIRE(im.type() == CV_8UC3 && im.size() == m.sizes[k], "window: module image {} is {}×{}, the window's is {}×{}",
                k, im.cols, im.rows, m.sizes[k].width, m.sizes[k].height);
    const cv::Mat cont = im.isContinuous() ? im : im.clone();
    glBindTexture(GL_TEXTURE_2D, m.textures[k]);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, im.cols, im.rows, GL_BGR, GL_UNSIGNED_BYTE, cont.data);
  }
  // Modules side by side across the framebuffer, each its share of the width, top row at the top.
  glViewport(0, 0, m.width, m.height);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, m.width, m.height, 0, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glEnable(GL_TEXTURE_2D);
  int total_w = 0;
  for (const cv::Size& s : m.sizes) total_w += s.width;
  const double sx = static_cast<double>(m.width) / total_w;
  double x = 0;
  for (size_t k = 0; k < modules.size(); ++k) {
    const double w = m.sizes[k].width * sx, h = std::min<double>(m.height, m.sizes[k].height * sx);
    glBindTexture(GL_TEXTURE_2D, m.textures[k]);
    glBegin(GL_QUADS);
    glTexCoord2d(0, 0), glVertex2d(x, 0);
    glTexCoord2d(1, 0), glVertex2d(x + w, 0);
    glTexCoord2d(1, 1), glVertex2d(x + w, h);
    glTexCoord2d(0, 1), glVertex2d(x, h);
    glEnd();
    x += w;
  }
  glDisable(GL_TEXTURE_2D);
  glFinish();
  if (m.options.read_back) {
    cv::Mat bottom_first(m.height, m.width, CV_8UC3);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, m.width, m.height, GL_BGR, GL_UNSIGNED_BYTE, bottom_first.data);
    cv::flip(bottom_first, m.last, 0);
  }
  glfwSwapBuffers(m.window);
  glfwPollEvents();
}

cv::Mat WindowPresenter::ReadBack() const {
  LFD_REQUIRE(impl_->options.read_back && !impl_->last.empty(), "window: no frame kept (read_back is off, or nothing presented)");
  return impl_->last;
}

}  // namespace lfd
