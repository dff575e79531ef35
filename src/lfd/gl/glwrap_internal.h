#pragma once
// What liblfd_glwrap.so's files share (glwrap.cc: the fixed-function and GLX entry points;
// glwrap_core.cc: the core profile's): the recorder, and how a wrapped call reaches the real one.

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

namespace lfd_glwrap {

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

inline Recorder& R() {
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

// A call the stream does not carry (or not in this form): said once by name on stderr and in
// the stream; the program's call still goes to the real GL.
inline void NoteUnsupported(const std::string& what) {
  Recorder& r = R();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.active || !r.unsupported.insert(what).second) return;
  std::fprintf(stderr, "lfd glwrap: %s is not recorded (the program still calls it)\n", what.c_str());
  try {
    r.EnsureFrame();
    r.writer.AddUnsupported(what);
  } catch (...) {
    r.Fail("recording failed");
  }
}

inline void* RealProc(const char* name) {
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

#define REAL(name) static const auto real = lfd_glwrap::Real<decltype(&name)>(#name)

// The core profile's entry points (glwrap_core.cc), for glXGetProcAddress.
void AddCoreEntryPoints(std::map<std::string, void*>& table);

}  // namespace lfd_glwrap

