#pragma once
// The window our GL test programs (gl_hint_app, gl_checker_app, gl_core_model_app) draw into:
// an X window with a double-buffered RGBA + depth GLX context — legacy, or OpenGL 3.3 core
// through glXCreateContextAttribsARB — current while it lives.
#include <GL/gl.h>
#include <GL/glx.h>
#include <GL/glxext.h>
#include <X11/Xlib.h>

#include <cstdio>

class GlTestWindow {
 public:
  GlTestWindow(int width, int height, bool core = false) {
    dpy_ = XOpenDisplay(nullptr);
    if (!dpy_) return;
    int attributes[] = {GLX_RGBA, GLX_DEPTH_SIZE, 16, GLX_DOUBLEBUFFER, None};
    const int fb_attributes[] = {GLX_RENDER_TYPE, GLX_RGBA_BIT, GLX_DRAWABLE_TYPE, GLX_WINDOW_BIT, GLX_DOUBLEBUFFER, True,
                                 GLX_DEPTH_SIZE, 16, GLX_RED_SIZE, 8, GLX_GREEN_SIZE, 8, GLX_BLUE_SIZE, 8, None};
    GLXFBConfig config = nullptr;
    XVisualInfo* visual = nullptr;
    if (core) {
      int n = 0;
      GLXFBConfig* configs = glXChooseFBConfig(dpy_, DefaultScreen(dpy_), fb_attributes, &n);
      if (!configs || n == 0) return;
      config = configs[0];
      XFree(configs);
      visual = glXGetVisualFromFBConfig(dpy_, config);
    } else {
      visual = glXChooseVisual(dpy_, DefaultScreen(dpy_), attributes);
    }
    if (!visual) return;
    XSetWindowAttributes wa{};
    wa.colormap = XCreateColormap(dpy_, RootWindow(dpy_, visual->screen), visual->visual, AllocNone);
    win_ = XCreateWindow(dpy_, RootWindow(dpy_, visual->screen), 0, 0, static_cast<unsigned>(width), static_cast<unsigned>(height), 0,
                         visual->depth, InputOutput, visual->visual, CWColormap, &wa);
    XMapWindow(dpy_, win_);
    if (core) {
      using CreateContext = GLXContext (*)(Display*, GLXFBConfig, GLXContext, Bool, const int*);
      const auto create = reinterpret_cast<CreateContext>(glXGetProcAddressARB(reinterpret_cast<const GLubyte*>("glXCreateContextAttribsARB")));
      const int context_attributes[] = {GLX_CONTEXT_MAJOR_VERSION_ARB, 3, GLX_CONTEXT_MINOR_VERSION_ARB, 3, GLX_CONTEXT_PROFILE_MASK_ARB,
                                        GLX_CONTEXT_CORE_PROFILE_BIT_ARB, None};
      if (create) ctx_ = create(dpy_, config, nullptr, True, context_attributes);
    } else {
      ctx_ = glXCreateContext(dpy_, visual, nullptr, True);
    }
    XFree(visual);
    glXMakeCurrent(dpy_, win_, ctx_);
  }
  ~GlTestWindow() {
    if (!dpy_) return;
    if (ctx_) {
      glXMakeCurrent(dpy_, None, nullptr);
      glXDestroyContext(dpy_, ctx_);
    }
    if (win_) XDestroyWindow(dpy_, win_);
    XCloseDisplay(dpy_);
  }
  GlTestWindow(const GlTestWindow&) = delete;
  GlTestWindow& operator=(const GlTestWindow&) = delete;

  // False (and said on stderr) when there is no X display or no GLX context.
  bool ok(const char* program) const {
    if (dpy_ && ctx_) return true;
    std::fprintf(stderr, "%s: %s\n", program, dpy_ ? "no GLX visual or context" : "no X display");
    return false;
  }
  Display* display() const { return dpy_; }
  void Swap() const { glXSwapBuffers(dpy_, win_); }

 private:
  Display* dpy_ = nullptr;
  Window win_ = 0;
  GLXContext ctx_ = nullptr;
};
