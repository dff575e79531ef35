#pragma once
// The gesture state machines' switching rule (thesis 5.3.2): a mode indicated by the hands is
// taken only once they have indicated it without a break for `switch_s` (from another mode) or
// `enter_s` (from none, where there is no mode to protect), so tremor and single frames do not
// flip it; each mode remembers when it was last active.

#include <array>

namespace lfd {

template <int kModes>
class ModeSwitch {
 public:
  ModeSwitch() { last_active_s_.fill(-1.0); }
  // The hands indicate `indicated` at time t; returns true when the mode changed.
  bool Offer(int indicated, double t, double switch_s, double enter_s) {
    bool changed = false;
    if (indicated == mode_) {
      pending_ = indicated;
    } else {
      if (indicated != pending_) {
        pending_ = indicated;
        pending_since_ = t;
      }
      if (t - pending_since_ >= (mode_ == 0 ? enter_s : switch_s)) {
        mode_ = indicated;
        changed = true;
      }
    }
    if (mode_ != 0) last_active_s_[static_cast<size_t>(mode_)] = t;
    return changed;
  }
  // No hands at all (their tracks outlived the dropouts): mode 0 at once.
  bool Reset(double t) {
    const bool changed = mode_ != 0;
    mode_ = pending_ = 0;
    pending_since_ = t;
    return changed;
  }
  int mode() const { return mode_; }
  const std::array<double, kModes>& last_active_s() const { return last_active_s_; }

 private:
  int mode_ = 0, pending_ = 0;
  double pending_since_ = 0.0;
  std::array<double, kModes> last_active_s_{};
};

}  // namespace lfd
