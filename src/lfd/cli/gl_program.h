#pragma once
// An OpenGL program run with liblfd_glwrap.so preloaded (`lfd gl run`, docs/gl.md): started
// with the interposer and its settings in the environment, and stopped — SIGTERM, SIGKILL after
// 2 s — when no longer wanted.

#include <sys/types.h>

#include <string>
#include <utility>
#include <vector>

namespace lfd::cli {

class InterposedProgram {
 public:
  // env: the interposer's settings (LFD_GL_STREAM, LFD_GL_SOCKET, …); close_in_child: a file
  // descriptor of ours the program must not inherit (−1: none). InputError when fork fails; a
  // program that cannot be run exits with code 127.
  InterposedProgram(const std::vector<std::string>& command, const std::string& wrapper,
                    const std::vector<std::pair<std::string, std::string>>& env, int close_in_child = -1);
  ~InterposedProgram() { Stop(); }
  InterposedProgram(const InterposedProgram&) = delete;
  InterposedProgram& operator=(const InterposedProgram&) = delete;

  bool Exited();              // without waiting: has the program ended (by itself or stopped)?
  std::string How() const;    // "exited with code N" or "was killed by signal N", once Exited()
  void Stop();                // ends it unless it has ended

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool ended_ = false;
};

}  // namespace lfd::cli
