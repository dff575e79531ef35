#include "lfd/util/progress.h"

#include <unistd.h>

#include <algorithm>

#include "lfd/util/log.h"

namespace lfd {

ProgressReporter::ProgressReporter(std::string title, int64_t total, Style style, std::FILE* out)
    : title_(std::move(title)), total_(std::max<int64_t>(total, 1)), style_(style), out_(out) {
  if (style_ == Style::kAuto) {
    if (!spdlog::should_log(spdlog::level::info)) {
      style_ = Style::kSilent;
    } else {
      style_ = isatty(fileno(out_)) ? Style::kBar : Style::kLines;
    }
  }
}

ProgressReporter::~ProgressReporter() { Done(); }

void ProgressReporter::Advance(int64_t units) {
  if (style_ == Style::kSilent) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_ = std::min(total_, done_ + units);
  DrawLocked(false);
}

void ProgressReporter::Done() {
  if (style_ == Style::kSilent) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  done_ = total_;
  DrawLocked(true);
  finished_ = true;
}

void ProgressReporter::DrawLocked(bool final) {
  const double fraction = static_cast<double>(done_) / static_cast<double>(total_);
  const double seconds = timer_.ElapsedSeconds();
  if (style_ == Style::kLines) {
    const int decile = static_cast<int>(fraction * 10.0 + 1e-9);
    if (decile <= last_decile_ && !(final && last_decile_ < 10)) return;
    last_decile_ = std::max(decile, final ? 10 : decile);
    std::fprintf(out_, "%s: %3d%% (%.1f s)\n", title_.c_str(), last_decile_ * 10, seconds);
    std::fflush(out_);
    return;
  }
  // Bar: redraw at most 10 times a second.
  if (!final && last_draw_s_ >= 0.0 && seconds - last_draw_s_ < 0.1) return;
  last_draw_s_ = seconds;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, ' ');
  std::fprintf(out_, "\r%s [%s] %3d%% %.1f s%s", title_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100.0), seconds, final ? "\n" : "");
  std::fflush(out_);
}

}  // namespace lfd
