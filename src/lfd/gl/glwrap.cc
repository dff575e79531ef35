// liblfd_glwrap.so (docs/gl.md): preloaded into an unmodified OpenGL program by `lfd gl run`,
// it interposes the GL and GLX entry points the program calls — directly or through
// glXGetProcAddress(ARB) — forwards each to the real libGL (glvnd's, found with
// dlsym(RTLD_NEXT)), and records it into the command stream (gl_stream.h), one frame from
// swap to swap. The program draws its own window as before.
//
// Environment: LFD_GL_STREAM=FILE (where to write; unset: record nothing), LFD_GL_FRAMES=N
// (frames to record, then FILE is complete — written to FILE.partial and renamed); or
// LFD_GL_SOCKET=FD, a connected stream socket inherited from `lfd gl run --stream`: every frame
// is sent on it as it ends, until the other side closes it. Nothing here may crash the program:
// every failure disables recording and is reported once on stderr (a closed socket raises no
// SIGPIPE: sends use MSG_NOSIGNAL).

#include <dlfcn.h>
#include <sys/socket.h>
#include <sys/types.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <string>

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glx.h>

#include "lfd/gl/gl_stream.h"

#define LFD_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

using lfd::GlOp;

struct Recorder {
  bool active = false;
  std::string file, partial;
  long frames_wanted = 1, frames_done = 0;
  bool in_frame = false;
  FILE* out = nullptr;
  int socket = -1;
  lfd::GlStreamWriter writer;
  std::set<std::string> unsupported;
  std::mutex mutex;

  Recorder() {
    if (const char* fd = std::getenv("LFD_GL_SOCKET"); fd && *fd) {
      socket = static_cast<int>(std::strtol(fd, nullptr, 10));
      frames_wanted = -1;  // until the socket closes
      active = socket >= 0;
      return;
    }
    const char* f = std::getenv("LFD_GL_STREAM");
    if (!f || !*f) return;
    file = f;
    partial = file + ".partial";
    if (const char* n = std::getenv("LFD_GL_FRAMES")) frames_wanted = std::max(1L, std::strtol(n, nullptr, 10));
    out = std::fopen(partial.c_str(), "wb");
    if (!out) {
      std::fprintf(stderr, "lfd glwrap: cannot write %s; recording nothing\n", partial.c_str());
      return;
    }
    active = true;
  }

  void Fail(const char* why) {
    std::fprintf(stderr, "lfd glwrap: %s; recording stops, the program goes on\n", why);
    active = false;
    if (out) std::fclose(out);
    out = nullptr;
    if (!partial.empty()) std::remove(partial.c_str());
  }

  void EnsureFrame() {
    if (in_frame) return;
    writer.Add(GlOp::kFrameBegin, {static_cast<uint32_t>(frames_done)});
    in_frame = true;
  }

  void Flush() {
    const auto& b = writer.bytes();
    if (socket >= 0) {
      size_t sent = 0;
      while (sent < b.size()) {
        const ssize_t n = send(socket, b.data() + sent, b.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) {
          active = false;  // the other side is gone: the program goes on, unrecorded
          return;
        }
        sent += static_cast<size_t>(n);
      }
    } else if (std::fwrite(b.data(), 1, b.size(), out) != b.size() || std::fflush(out) != 0) {
      return Fail("writing the stream failed");
    }
    writer.Clear(false);
  }

  void Swap() {
    if (!active) return;
    EnsureFrame();
    writer.Add(GlOp::kFrameEnd);
    in_frame = false;
    Flush();
    if (!active) return;
    if (++frames_done >= frames_wanted && frames_wanted > 0) {
      std::fclose(out);
      out = nullptr;
      active = false;
      if (std::rename(partial.c_str(), file.c_str()) != 0) std::fprintf(stderr, "lfd glwrap: cannot rename %s\n", partial.c_str());
    }
  }
};

Recorder& R() {
  static Recorder r;
  return r;
}

// Records one call; never lets an exception (out of memory) reach the program.
template <typename F>
void Record(F&& add) {
  Recorder& r = R();
  if (!r.active) return;
  std::lock_guard<std::mutex> lock(r.mutex);
  try {
    r.EnsureFrame();
    add(r.writer);
  } catch (...) {
    r.Fail("recording a call failed (out of memory?)");
  }
}

void* RealProc(const char* name) {
  void* p = dlsym(RTLD_NEXT, name);
  if (p) return p;
  using GetProc = void (*(*)(const GLubyte*))();
  static auto get = reinterpret_cast<GetProc>(dlsym(RTLD_NEXT, "glXGetProcAddressARB"));
  return get ? reinterpret_cast<void*>(get(reinterpret_cast<const GLubyte*>(name))) : nullptr;
}

template <typename F>
F Real(const char* name) {
  return reinterpret_cast<F>(RealProc(name));
}

#define REAL(name) static const auto real = Real<decltype(&name)>(#name)

}  // namespace

// ---- frames ----
LFD_EXPORT void glXSwapBuffers(Display* dpy, GLXDrawable drawable) {
  REAL(glXSwapBuffers);
  {
    Recorder& r = R();
    std::lock_guard<std::mutex> lock(r.mutex);
    try {
      r.Swap();
    } catch (...) {
      r.Fail("ending a frame failed");
    }
  }
  if (real) real(dpy, drawable);
}

// ---- state ----
LFD_EXPORT void glViewport(GLint x, GLint y, GLsizei w, GLsizei h) {
  REAL(glViewport);
  Record([&](lfd::GlStreamWriter& s) {
    s.Add(GlOp::kViewport, {static_cast<uint32_t>(x), static_cast<uint32_t>(y), static_cast<uint32_t>(w), static_cast<uint32_t>(h)});
  });
  if (real) real(x, y, w, h);
}
LFD_EXPORT void glClearColor(GLfloat r, GLfloat g, GLfloat b, GLfloat a) {
  REAL(glClearColor);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kClearColor, {}, {r, g, b, a}); });
  if (real) real(r, g, b, a);
}
LFD_EXPORT void glClear(GLbitfield mask) {
  REAL(glClear);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kClear, {mask}); });
  if (real) real(mask);
}
LFD_EXPORT void glDrawBuffer(GLenum buffer) {
  REAL(glDrawBuffer);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDrawBuffer, {buffer}); });
  if (real) real(buffer);
}
LFD_EXPORT void glEnable(GLenum cap) {
  REAL(glEnable);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kEnable, {cap}); });
  if (real) real(cap);
}
LFD_EXPORT void glDisable(GLenum cap) {
  REAL(glDisable);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDisable, {cap}); });
  if (real) real(cap);
}
LFD_EXPORT void glShadeModel(GLenum mode) {
  REAL(glShadeModel);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kShadeModel, {mode}); });
  if (real) real(mode);
}
LFD_EXPORT void glLightfv(GLenum light, GLenum pname, const GLfloat* p) {
  REAL(glLightfv);
  // Vector parameters have four values, scalar ones (attenuation, cutoff, exponent) one.
  const bool four = pname == GL_AMBIENT || pname == GL_DIFFUSE || pname == GL_SPECULAR || pname == GL_POSITION;
  const bool three = pname == GL_SPOT_DIRECTION;
  Record([&](lfd::GlStreamWriter& s) {
    s.Add(GlOp::kLight, {light, pname}, {p[0], three || four ? p[1] : 0.0, three || four ? p[2] : 0.0, four ? p[3] : 0.0});
  });
  if (real) real(light, pname, p);
}
LFD_EXPORT void glLightf(GLenum light, GLenum pname, GLfloat v) {
  REAL(glLightf);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kLight, {light, pname}, {v, 0, 0, 0}); });
  if (real) real(light, pname, v);
}
LFD_EXPORT void glMaterialfv(GLenum face, GLenum pname, const GLfloat* p) {
  REAL(glMaterialfv);
  const bool one = pname == GL_SHININESS;
  Record([&](lfd::GlStreamWriter& s) {
    s.Add(GlOp::kMaterial, {face, pname}, {p[0], one ? 0.0 : p[1], one ? 0.0 : p[2], one ? 0.0 : p[3]});
  });
  if (real) real(face, pname, p);
}
LFD_EXPORT void glMaterialf(GLenum face, GLenum pname, GLfloat v) {
  REAL(glMaterialf);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kMaterial, {face, pname}, {v, 0, 0, 0}); });
  if (real) real(face, pname, v);
}

// ---- matrices ----
LFD_EXPORT void glMatrixMode(GLenum mode) {
  REAL(glMatrixMode);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kMatrixMode, {mode}); });
  if (real) real(mode);
}
LFD_EXPORT void glLoadIdentity() {
  REAL(glLoadIdentity);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kLoadIdentity); });
  if (real) real();
}
LFD_EXPORT void glPushMatrix() {
  REAL(glPushMatrix);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kPushMatrix); });
  if (real) real();
}
LFD_EXPORT void glPopMatrix() {
  REAL(glPopMatrix);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kPopMatrix); });
  if (real) real();
}
#define LFD_MATRIX16(fn, T, op)                                                                                    \
  LFD_EXPORT void fn(const T* m) {                                                                                 \
    REAL(fn);                                                                                                      \
    Record([&](lfd::GlStreamWriter& s) {                                                                           \
      s.Add(op, {}, {m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], m[12], m[13], m[14], m[15]}); \
    });                                                                                                            \
    if (real) real(m);                                                                                                       \
  }
LFD_MATRIX16(glLoadMatrixf, GLfloat, GlOp::kLoadMatrix)
LFD_MATRIX16(glLoadMatrixd, GLdouble, GlOp::kLoadMatrix)
LFD_MATRIX16(glMultMatrixf, GLfloat, GlOp::kMultMatrix)
LFD_MATRIX16(glMultMatrixd, GLdouble, GlOp::kMultMatrix)
#define LFD_VEC3(fn, T, op)                                                     \
  LFD_EXPORT void fn(T x, T y, T z) {                                           \
    REAL(fn);                                                                   \
    Record([&](lfd::GlStreamWriter& s) { s.Add(op, {}, {x, y, z}); });          \
    if (real) real(x, y, z);                                                              \
  }
LFD_VEC3(glTranslatef, GLfloat, GlOp::kTranslate)
LFD_VEC3(glTranslated, GLdouble, GlOp::kTranslate)
LFD_VEC3(glScalef, GLfloat, GlOp::kScale)
LFD_VEC3(glScaled, GLdouble, GlOp::kScale)
LFD_VEC3(glNormal3f, GLfloat, GlOp::kNormal)
LFD_VEC3(glNormal3d, GLdouble, GlOp::kNormal)
LFD_EXPORT void glRotatef(GLfloat a, GLfloat x, GLfloat y, GLfloat z) {
  REAL(glRotatef);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kRotate, {}, {a, x, y, z}); });
  if (real) real(a, x, y, z);
}
LFD_EXPORT void glRotated(GLdouble a, GLdouble x, GLdouble y, GLdouble z) {
  REAL(glRotated);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kRotate, {}, {a, x, y, z}); });
  if (real) real(a, x, y, z);
}
LFD_EXPORT void glFrustum(GLdouble l, GLdouble r, GLdouble b, GLdouble t, GLdouble n, GLdouble f) {
  REAL(glFrustum);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kFrustum, {}, {l, r, b, t, n, f}); });
  if (real) real(l, r, b, t, n, f);
}
LFD_EXPORT void glOrtho(GLdouble l, GLdouble r, GLdouble b, GLdouble t, GLdouble n, GLdouble f) {
  REAL(glOrtho);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kOrtho, {}, {l, r, b, t, n, f}); });
  if (real) real(l, r, b, t, n, f);
}

// ---- immediate mode ----
LFD_EXPORT void glBegin(GLenum mode) {
  REAL(glBegin);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kBegin, {mode}); });
  if (real) real(mode);
}
LFD_EXPORT void glEnd() {
  REAL(glEnd);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kEnd); });
  if (real) real();
}
LFD_EXPORT void glVertex2f(GLfloat x, GLfloat y) {
  REAL(glVertex2f);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kVertex, {}, {x, y, 0.0, 1.0}); });
  if (real) real(x, y);
}
LFD_EXPORT void glVertex3f(GLfloat x, GLfloat y, GLfloat z) {
  REAL(glVertex3f);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kVertex, {}, {x, y, z, 1.0}); });
  if (real) real(x, y, z);
}
LFD_EXPORT void glVertex3d(GLdouble x, GLdouble y, GLdouble z) {
  REAL(glVertex3d);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kVertex, {}, {x, y, z, 1.0}); });
  if (real) real(x, y, z);
}
LFD_EXPORT void glVertex3fv(const GLfloat* v) {
  REAL(glVertex3fv);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kVertex, {}, {v[0], v[1], v[2], 1.0}); });
  if (real) real(v);
}
LFD_EXPORT void glNormal3fv(const GLfloat* v) {
  REAL(glNormal3fv);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kNormal, {}, {v[0], v[1], v[2]}); });
  if (real) real(v);
}
LFD_EXPORT void glColor3f(GLfloat r, GLfloat g, GLfloat b) {
  REAL(glColor3f);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kColor, {}, {r, g, b, 1.0}); });
  if (real) real(r, g, b);
}
LFD_EXPORT void glColor4f(GLfloat r, GLfloat g, GLfloat b, GLfloat a) {
  REAL(glColor4f);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kColor, {}, {r, g, b, a}); });
  if (real) real(r, g, b, a);
}
LFD_EXPORT void glColor3fv(const GLfloat* v) {
  REAL(glColor3fv);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kColor, {}, {v[0], v[1], v[2], 1.0}); });
  if (real) real(v);
}

// ---- display lists ----
LFD_EXPORT void glNewList(GLuint list, GLenum mode) {
  REAL(glNewList);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kNewList, {list, mode}); });
  if (real) real(list, mode);
}
LFD_EXPORT void glEndList() {
  REAL(glEndList);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kEndList); });
  if (real) real();
}
LFD_EXPORT void glCallList(GLuint list) {
  REAL(glCallList);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kCallList, {list}); });
  if (real) real(list);
}
LFD_EXPORT void glDeleteLists(GLuint list, GLsizei range) {
  REAL(glDeleteLists);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDeleteLists, {list, static_cast<uint32_t>(range)}); });
  if (real) real(list, range);
}

// ---- lfd's extension (lfd_gl_ext.h) ----
LFD_EXPORT void glLfdCentralDistanceLFD(GLdouble distance) {
  if (!std::isfinite(distance)) return;
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kCentralDistance, {}, {distance}); });
}

// The extension string says the hints are there.
LFD_EXPORT const char* glXQueryExtensionsString(Display* dpy, int screen) {
  REAL(glXQueryExtensionsString);
  static std::string with_ours;
  static std::mutex mutex;
  const char* theirs = real ? real(dpy, screen) : "";
  std::lock_guard<std::mutex> lock(mutex);
  with_ours = std::string(theirs ? theirs : "") + " GLX_LFD_display_hints ";
  return with_ours.c_str();
}

// ---- what the program fetches by name ----
namespace {

const std::map<std::string, void*>& Wrapped() {
#define W(fn) {#fn, reinterpret_cast<void*>(&fn)}
  static const std::map<std::string, void*> table = {
      W(glXSwapBuffers), W(glViewport), W(glClearColor), W(glClear), W(glDrawBuffer), W(glEnable), W(glDisable), W(glShadeModel),
      W(glLightfv), W(glLightf), W(glMaterialfv), W(glMaterialf), W(glMatrixMode), W(glLoadIdentity), W(glPushMatrix),
      W(glPopMatrix), W(glLoadMatrixf), W(glLoadMatrixd), W(glMultMatrixf), W(glMultMatrixd), W(glTranslatef), W(glTranslated),
      W(glScalef), W(glScaled), W(glRotatef), W(glRotated), W(glFrustum), W(glOrtho), W(glBegin), W(glEnd), W(glVertex2f),
      W(glVertex3f), W(glVertex3d), W(glVertex3fv), W(glNormal3f), W(glNormal3d), W(glNormal3fv), W(glColor3f), W(glColor4f),
      W(glColor3fv), W(glNewList), W(glEndList), W(glCallList), W(glDeleteLists), W(glLfdCentralDistanceLFD),
      W(glXQueryExtensionsString)};
#undef W
  return table;
}

using ProcAddress = void (*)();

ProcAddress Lookup(const GLubyte* name, const char* real_name) {
  using GetProc = ProcAddress (*)(const GLubyte*);
  static const auto real = reinterpret_cast<GetProc>(dlsym(RTLD_NEXT, real_name));
  if (!name) return real ? real(name) : nullptr;
  const std::string n(reinterpret_cast<const char*>(name));
  const auto& table = Wrapped();
  if (auto it = table.find(n); it != table.end()) return reinterpret_cast<ProcAddress>(it->second);
  ProcAddress p = real ? real(name) : nullptr;
  // A GL function the stream does not carry: logged once by name, the frame still produced.
  if (p && n.rfind("gl", 0) == 0 && n.rfind("glX", 0) != 0) {
    Recorder& r = R();
    std::lock_guard<std::mutex> lock(r.mutex);
    if (r.active && r.unsupported.insert(n).second) {
      std::fprintf(stderr, "lfd glwrap: %s is not recorded (the program still calls it)\n", n.c_str());
      try {
        r.EnsureFrame();
        r.writer.AddUnsupported(n);
      } catch (...) {
        r.Fail("recording failed");
      }
    }
  }
  return p;
}

}  // namespace

LFD_EXPORT ProcAddress glXGetProcAddressARB(const GLubyte* name) { return Lookup(name, "glXGetProcAddressARB"); }
LFD_EXPORT ProcAddress glXGetProcAddress(const GLubyte* name) { return Lookup(name, "glXGetProcAddress"); }
