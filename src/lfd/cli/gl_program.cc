#include "lfd/cli/gl_program.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <fmt/format.h>

#include "lfd/cli/interrupts.h"
#include "lfd/util/error.h"

namespace lfd::cli {

InterposedProgram::InterposedProgram(const std::vector<std::string>& command, const std::string& wrapper,
                                     const std::vector<std::pair<std::string, std::string>>& env, int close_in_child) {
  LFD_REQUIRE(!command.empty(), "gl run: no program given; expected `lfd gl run … -- PROGRAM ARGS…`");
  pid_ = fork();
  LFD_REQUIRE(pid_ >= 0, "gl run: cannot start {}: {}", command[0], std::strerror(errno));
  if (pid_ != 0) return;
  UnblockInterruptsInChild();  // lfd blocks them for its own waiting thread (interrupts.h)
  if (close_in_child >= 0) close(close_in_child);
  const char* old = std::getenv("LD_PRELOAD");
  setenv("LD_PRELOAD", (wrapper + (old && *old ? std::string(":") + old : "")).c_str(), 1);
  for (const auto& [name, value] : env) setenv(name.c_str(), value.c_str(), 1);
  std::vector<char*> argv;
  for (const std::string& s : command) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  execvp(argv[0], argv.data());
  std::fprintf(stderr, "lfd gl run: cannot run %s: %s\n", argv[0], std::strerror(errno));
  _exit(127);
}

bool InterposedProgram::Exited() {
  if (!ended_ && waitpid(pid_, &status_, WNOHANG) == pid_) ended_ = true;
  return ended_;
}

std::string InterposedProgram::How() const {
  return WIFEXITED(status_) ? fmt::format("exited with code {}", WEXITSTATUS(status_))
                            : fmt::format("was killed by signal {}", WTERMSIG(status_));
}

void InterposedProgram::Stop() {
  if (pid_ <= 0 || Exited()) return;
  kill(pid_, SIGTERM);
  for (int i = 0; i < 100 && !Exited(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (!Exited()) {
    kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
    ended_ = true;
  }
}

}  // namespace lfd::cli
