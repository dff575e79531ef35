// A fixed-function GLX program of ours for checking the back end's geometry (docs/gl.md
// "Against the ray tracer"): a 6 × 6 checkerboard, 12 units square, turned 35° about y and
// 30 units in front of its eye, each square cut into K × K quads (`gl_checker_app K FRAMES`).
// Unlit flat colours, so the ray tracer can draw the very same triangles.
#include <GL/gl.h>
#include <GL/glx.h>

#include <cstdio>
#include <algorithm>
#include <cstdlib>

#include "tests/gl_test_window.h"

int main(int argc, char** argv) {
  const int k = argc > 1 ? std::max(1, std::atoi(argv[1])) : 1;
  const int frames = argc > 2 ? std::atoi(argv[2]) : 100;
  const GlTestWindow window(160, 90);
  if (!window.ok("gl_checker_app")) return 2;
  glViewport(0, 0, 160, 90);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glFrustum(-16.0 / 9, 16.0 / 9, -1, 1, 5, 100);
  glMatrixMode(GL_MODELVIEW);
  glEnable(GL_DEPTH_TEST);
  glShadeModel(GL_FLAT);
  for (int f = 0; f < frames; ++f) {
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glLoadIdentity();
    glTranslatef(0, 0, -30);
    glRotatef(35, 0, 1, 0);
    glBegin(GL_QUADS);
    const double step = 2.0 / k;  // a square is 2 units
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        if ((i + j) % 2 == 0) glColor3f(0.95f, 0.85f, 0.2f);
        else glColor3f(0.15f, 0.3f, 0.8f);
        for (int a = 0; a < k; ++a) {
          for (int b = 0; b < k; ++b) {
            const float x0 = static_cast<float>(-6 + 2 * i + a * step), y0 = static_cast<float>(-6 + 2 * j + b * step);
            const float x1 = static_cast<float>(x0 + step), y1 = static_cast<float>(y0 + step);
            glVertex3f(x0, y0, 0);
            glVertex3f(x1, y0, 0);
            glVertex3f(x1, y1, 0);
            glVertex3f(x0, y1, 0);
          }
        }
      }
    }
    glEnd();
    window.Swap();
  }
  return 0;
}
