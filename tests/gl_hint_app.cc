// A small fixed-function GLX program of ours (docs/gl.md "Hints"): two squares, 20 and 40
// units in front of its eye; under `lfd gl run` it finds GLX_LFD_display_hints and says the
// model's centre is 25 units away. `gl_hint_app FRAMES [ortho]` draws that many frames (with
// glFrustum, or glOrtho over ±10 units) and exits.
#include <GL/gl.h>
#include <GL/glx.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "tests/gl_test_window.h"

#include "src/lfd/gl/lfd_gl_ext.h"

namespace {

void Square(double z, float r, float g, float b) {
  glColor3f(r, g, b);
  glBegin(GL_QUADS);
  glVertex3f(-3, -3, static_cast<float>(z));
  glVertex3f(3, -3, static_cast<float>(z));
  glVertex3f(3, 3, static_cast<float>(z));
  glVertex3f(-3, 3, static_cast<float>(z));
  glEnd();
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 3;
  const bool ortho = argc > 2 && std::strcmp(argv[2], "ortho") == 0;
  const GlTestWindow window(160, 160);
  if (!window.ok("gl_hint_app")) return 2;
  Display* dpy = window.display();
  const char* extensions = glXQueryExtensionsString(dpy, DefaultScreen(dpy));
  const bool hints = extensions && std::strstr(extensions, "GLX_LFD_display_hints");
  std::printf("GLX_LFD_display_hints: %s\n", hints ? "yes" : "no");
  if (hints) {
    const auto central = reinterpret_cast<PFNGLLFDCENTRALDISTANCELFDPROC>(
        glXGetProcAddressARB(reinterpret_cast<const GLubyte*>("glLfdCentralDistanceLFD")));
    if (central) central(25.0);
  }
  glViewport(0, 0, 160, 160);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  if (ortho) {
    glOrtho(-10, 10, -10, 10, 1, 100);
  } else {
    glFrustum(-1, 1, -1, 1, 5, 100);
  }
  glMatrixMode(GL_MODELVIEW);
  glEnable(GL_DEPTH_TEST);
  for (int i = 0; i < frames; ++i) {
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glLoadIdentity();
    Square(-20, 1, 0, 0);
    Square(-40, 0, 0, 1);
    window.Swap();
  }
  return 0;
}
