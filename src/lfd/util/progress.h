#pragma once
// Progress of long work on stderr: a redrawn bar when stderr is a terminal, otherwise one
// line per 10% (so CI logs and files stay readable). Silent under --quiet. Thread-safe: workers
// call Advance() from any thread.

#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

#include "lfd/util/timer.h"

namespace lfd {

class ProgressReporter {
 public:
  enum class Style { kAuto, kBar, kLines, kSilent };

  // `total` units of work; `out` is where to draw (stderr unless a test passes a file).
  ProgressReporter(std::string title, int64_t total, Style style = Style::kAuto,
                   std::FILE* out = stderr);
  ~ProgressReporter();  // calls Done()
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  void Advance(int64_t units = 1);
  // Finishes the bar (or prints the 100% line) once; later calls do nothing.
  void Done();

 private:
  void DrawLocked(bool final);

  std::string title_;
  int64_t total_;
  Style style_;
  std::FILE* out_;
  std::mutex mutex_;
  int64_t done_ = 0;
  int last_decile_ = 0;
  double last_draw_s_ = -1.0;
  bool finished_ = false;
  Timer timer_;
};

}  // namespace lfd
