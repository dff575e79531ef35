#pragma once
// An `lfd` process in the background for the end-to-end tests, its stdout (and stderr, beside
// it as FILE.err) to a file: the cluster's front ends and nodes, `lfd serve`.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "lfd/util/testing.h"

extern char** environ;

namespace lfd::testing {

// A file's text so far; "" while it does not exist.
inline std::string FileText(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// One can be killed (SIGKILL, no clean-up) and started again, or signalled.
class Process {
 public:
  Process(const std::string& args, const std::filesystem::path& out) : out_(out) {
    std::vector<std::string> argv = {LFD_BINARY};
    std::istringstream in(args);
    for (std::string a; in >> a;) argv.push_back(a);
    std::vector<char*> c;
    for (std::string& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, (out.string() + ".err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    EXPECT_EQ(posix_spawn(&pid_, LFD_BINARY, &actions, nullptr, c.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Process() {
    if (pid_ > 0) Kill();
  }
  void Kill() {
    ::kill(pid_, SIGKILL);
    Wait();
  }
  int Wait() {
    int status = 0;
    if (pid_ > 0) waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  // The exit code if the process ends within `seconds`; otherwise it is killed and -2 returned.
  int WaitFor(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (pid_ > 0 && std::chrono::steady_clock::now() < until) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        ended_by_signal_ = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    Kill();
    return -2;
  }
  void Signal(int signal) const { ::kill(pid_, signal); }
  // The signal that ended it, once WaitFor() saw it end (0: it exited).
  int EndedBySignal() const { return ended_by_signal_; }
  // What it has written to stdout and stderr so far.
  std::string Out() const { return FileText(out_); }
  std::string Err() const { return FileText(out_.string() + ".err"); }
  nlohmann::json Json() const {
    std::ifstream in(out_);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    try {
      return nlohmann::json::parse(text);
    } catch (const std::exception&) {
      std::ifstream err(out_.string() + ".err");
      ADD_FAILURE() << "not JSON: " << text << "\nstderr: " << std::string((std::istreambuf_iterator<char>(err)), {});
      return {};
    }
  }

 private:
  pid_t pid_ = -1;
  int ended_by_signal_ = 0;
  std::filesystem::path out_;
};

}  // namespace lfd::testing
