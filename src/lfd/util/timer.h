#pragma once

#include <chrono>
#include <string>

namespace lfd {

// Wall-clock stopwatch.
class Timer {
 public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  void Restart() { start_ = std::chrono::steady_clock::now(); }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Logs "<label>: <seconds> s" at debug level (shown with --verbose) when it goes out of scope.
class ScopedTimer {
 public:
  explicit ScopedTimer(std::string label) : label_(std::move(label)) {}
  ~ScopedTimer();
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;
  double ElapsedSeconds() const { return timer_.ElapsedSeconds(); }

 private:
  std::string label_;
  Timer timer_;
};

}  // namespace lfd
