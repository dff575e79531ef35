#pragma once
// One ray's search at one pyramid level of the depth sweep (depth_sweep.h) as a sequence of
// candidate planes: the sweep asks each lane's search for its next plane, evaluates sixteen at
// once (sweep_kernels.h) and reports the costs back. Every search is the same whether its
// costs come one at a time or sixteen at a time, so the result does not depend on the kernel.

#include <algorithm>
#include <limits>

namespace lfd {

class RaySearch {
 public:
  static constexpr float kNoCost = std::numeric_limits<float>::infinity();

  // The best of the planes in ranges [lo_i, hi_i] (sorted by lo; a plane in two ranges is tried
  // once), the first on ties. With `walk` (levels below the finest searched one), then the
  // planes either side of the best are tried and the best moves to a better neighbour, at most
  // twice; their costs are kept for the sub-plane depth. No range: plane `planes` / 2.
  void Start(const int* lo, const int* hi, int ranges, int planes, bool walk) {
    ranges_ = std::min(ranges, kMaxRanges);
    for (int q = 0; q < ranges_; ++q) {
      lo_[q] = lo[q];
      hi_[q] = hi[q];
    }
    planes_ = planes;
    walk_ = walk;
    state_ = kRanges;
    q_ = 0;
    k_ = ranges_ > 0 ? lo_[0] : 0;
    done_hi_ = -1;
    best_ = -1;
    cost_ = below_ = above_ = kNoCost;
    moves_ = 0;
  }

  // The plane to evaluate next; −1 when the search is over.
  int Next() {
    for (;;) {
      switch (state_) {
        case kRanges:
          if (q_ < ranges_) {
            if (k_ <= hi_[q_]) return k_;
            done_hi_ = std::max(done_hi_, hi_[q_]);
            if (++q_ < ranges_) k_ = std::max(lo_[q_], done_hi_ + 1);
            continue;
          }
          // No camera pair sees any candidate: the middle one, so that depth stays finite.
          if (best_ < 0) best_ = ranges_ > 0 ? (lo_[0] + hi_[0]) / 2 : planes_ / 2;
          state_ = walk_ ? kBelow : kDone;
          continue;
        case kBelow:
          if (best_ - 1 >= 0) return best_ - 1;
          below_ = kNoCost;
          state_ = kAbove;
          continue;
        case kAbove:
          if (best_ + 1 < planes_) return best_ + 1;
          above_ = kNoCost;
          state_ = kWalk;
          continue;
        case kWalk:
          if (moves_ < 2 && (below_ < cost_ || above_ < cost_)) {
            ++moves_;
            if (below_ < above_) {
              above_ = cost_;
              cost_ = below_;
              --best_;
              state_ = kWalkBelow;
              if (best_ - 1 >= 0) return best_ - 1;
              below_ = kNoCost;
            } else {
              below_ = cost_;
              cost_ = above_;
              ++best_;
              state_ = kWalkAbove;
              if (best_ + 1 < planes_) return best_ + 1;
              above_ = kNoCost;
            }
            state_ = kWalk;
            continue;
          }
          state_ = kDone;
          continue;
        case kWalkBelow:
        case kWalkAbove:
        case kDone:
          return -1;
      }
    }
  }

  // The cost of the plane Next() returned.
  void Report(float cost) {
    switch (state_) {
      case kRanges:
        if (cost < cost_) {
          cost_ = cost;
          best_ = k_;
        }
        ++k_;
        break;
      case kBelow:
        below_ = cost;
        state_ = kAbove;
        break;
      case kAbove:
        above_ = cost;
        state_ = kWalk;
        break;
      case kWalkBelow:
        below_ = cost;
        state_ = kWalk;
        break;
      case kWalkAbove:
        above_ = cost;
        state_ = kWalk;
        break;
      case kWalk:
      case kDone:
        break;
    }
  }

  int best() const { return best_; }
  float cost() const { return cost_; }
  // With `walk`: the costs of planes best − 1 and best + 1 (+inf beyond the range).
  float below() const { return below_; }
  float above() const { return above_; }

 private:
  static constexpr int kMaxRanges = 4;
  enum State { kRanges, kBelow, kAbove, kWalk, kWalkBelow, kWalkAbove, kDone };
  int lo_[kMaxRanges] = {}, hi_[kMaxRanges] = {};
  int ranges_ = 0, planes_ = 0, q_ = 0, k_ = 0, done_hi_ = -1, best_ = -1, moves_ = 0;
  bool walk_ = false;
  State state_ = kDone;
  float cost_ = kNoCost, below_ = kNoCost, above_ = kNoCost;
};

}  // namespace lfd
