#pragma once
// A render node's window (docs/cluster.md "Presentation"): one window spanning the node's
// module outputs side by side — the way a cluster node drives its projectors, each projector
// one part of a wide desktop — or full screen on a chosen monitor. GLFW for the window,
// OpenGL textures for the images (uploaded per frame with glTexSubImage2D, drawn 1:1 with
// nearest sampling, so what the window shows is exactly the module pixels). Runs under any X
// server, Xvfb included (the tests).

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/cluster/presenter.h"

namespace lfd {

struct WindowOptions {
  int monitor = -1;            // ≥ 0: full screen on that monitor (glfwGetMonitors order); −1: a window
  bool vsync = false;          // wait for the monitor's refresh at each swap
  std::string title = "lfd node";
  bool read_back = false;      // keep each frame's framebuffer for ReadBack (tests; costs a copy)
};

class WindowPresenter : public Presenter {
 public:
  // InputError when there is no display to open a window on, or the monitor does not exist.
  explicit WindowPresenter(const WindowOptions& options = {});
  ~WindowPresenter() override;
  WindowPresenter(const WindowPresenter&) = delete;
  WindowPresenter& operator=(const WindowPresenter&) = delete;
  // The window is made at the first frame, as wide as the modules side by side.
  void Present(const FrameMessage& frame, int first_module, const std::vector<cv::Mat>& modules) override;
  // What the window showed for the last frame (BGR, top row first; needs read_back): tests
  // check it against the modules.
  cv::Mat ReadBack() const;
  bool closed() const;  // the user closed the window (the node goes on, presenting nowhere)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Whether a window can be opened here (an X display is set and answers).
bool WindowsAvailable();

}  // namespace lfd
