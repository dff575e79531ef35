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

#include "lfd/gl/glwrap_internal.h"

using lfd::GlOp;
using lfd_glwrap::R;
using lfd_glwrap::Record;
using lfd_glwrap::Recorder;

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
  static const std::map<std::string, void*> with_core = [] {
    std::map<std::string, void*> t = table;
    lfd_glwrap::AddCoreEntryPoints(t);
    return t;
  }();
  return with_core;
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
  if (p && n.rfind("gl", 0) == 0 && n.rfind("glX", 0) != 0) lfd_glwrap::NoteUnsupported(n);
  return p;
}

}  // namespace

LFD_EXPORT ProcAddress glXGetProcAddressARB(const GLubyte* name) { return Lookup(name, "glXGetProcAddressARB"); }
LFD_EXPORT ProcAddress glXGetProcAddress(const GLubyte* name) { return Lookup(name, "glXGetProcAddress"); }
