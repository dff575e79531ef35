#pragma once
// One ray's search at one pyramid level of the depth sweep (depth_sweep.h) as a sequence of
// candidate planes: the sweep asks each lane's search for its next plane, evaluates sixteen at
// once (sweep_kernels.h) and reports the costs back. Every search is the same whether its
// costs come one at a time or sixteen at a time, so the result does not depend on the kernel.

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>

#include "lfd/lightfield/sweep_kernels.h"

namespace lfd {

// The union of `ranges` ranges [lo_i, hi_i] (sorted by lo, lo_i ≤ hi_i; at most `max`) as
// disjoint intervals in order, ranges that overlap or touch merged (their minima continue);
// their count. `stride`: the distance between consecutive outputs.
inline int MergeRanges(const int* lo, const int* hi, int ranges, int max, int* out_lo, int* out_hi, int stride = 1) {
  int n = 0;
  for (int q = 0; q < std::min(ranges, max); ++q) {
    if (n > 0 && lo[q] <= out_hi[(n - 1) * stride] + 1) {
      out_hi[(n - 1) * stride] = std::max(out_hi[(n - 1) * stride], hi[q]);
    } else {
      out_lo[n * stride] = lo[q];
      out_hi[n++ * stride] = hi[q];
    }
  }
  return n;
}

class RaySearch {
 public:
  static constexpr float kNoCost = std::numeric_limits<float>::infinity();
  static constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();

  // The best of the planes in ranges [lo_i, hi_i] (sorted by lo, lo_i ≤ hi_i; a plane in two
  // ranges is tried once), the first on ties; with no finite cost, the middle of the first
  // range as given. With `walk` (levels below the finest searched one), then the best's
  // neighbours whose costs the ranges did not give are tried and the best moves to a better
  // neighbour, at most twice; their costs are kept for the sub-plane depth. No range: plane
  // `planes` / 2. With `minima`, the local minima of the ranges' costs are kept for margin().
  void Start(const int* lo, const int* hi, int ranges, int planes, bool walk, bool minima = false) {
    ranges_ = MergeRanges(lo, hi, ranges, kMaxRanges, lo_, hi_);
    fallback_ = ranges > 0 ? (lo[0] + hi[0]) / 2 : planes / 2;
    planes_ = planes;
    walk_ = walk;
    q_ = 0;
    best_ = -1;
    cost_ = kNoCost;
    below_ = above_ = kUnknown;
    last_k_ = -2;
    moves_ = 0;
    minima_ = minima;
    n_minima_ = 0;
    previous_ = before_previous_ = kNoCost;
    if (ranges_ > 0) {
      phase_ = kRanges;
      next_ = k_ = lo_[0];
    } else {
      k_ = 0;
      EndOfRanges();
    }
  }

  // The plane to evaluate next; −1 when the search is over.
  int Next() const { return next_; }

  // The cost of the plane Next() returned. The search moves on to its next plane here, so
  // that Next() is a load (the sweep asks sixteen searches for their plane every round). A
  // NaN counts as +inf (NaN marks the walk's unknown neighbours).
  void Report(float cost) {
    if (std::isnan(cost)) cost = kNoCost;
    switch (phase_) {
      case kRanges:
        ReportInRange(cost);
        return;
      case kBelow:
        below_ = cost;
        break;
      case kAbove:
        above_ = cost;
        break;
      case kDone:
        return;
    }
    Walk();
  }

  // With `minima`: how much more the best local minimum more than `apart` planes from the best
  // costs than the best (+inf when there is none: one clear minimum). Small margins mark
  // depths the costs cannot tell: untextured areas (every plane alike) and repetitive texture
  // (a minimum every period) — issue 27's confidence.
  float margin(int apart = 2) const {
    for (int i = 0; i < n_minima_; ++i) {
      if (minimum_plane_[i] > best_ + apart || minimum_plane_[i] < best_ - apart) return minimum_cost_[i] - cost_;
    }
    return kNoCost;
  }
  int best() const { return best_; }
  float cost() const { return cost_; }
  // The costs of planes best − 1 and best + 1: with `walk` always (+inf beyond the planes);
  // otherwise where the ranges tried them next to the best (NaN where they did not).
  float below() const { return below_; }
  float above() const { return above_; }

 private:
  static constexpr int kMaxRanges = 4, kMaxMinima = 6;
  enum Phase { kRanges, kBelow, kAbove, kDone };

  void ReportInRange(float cost) {
    if (cost < cost_) {
      // The best's neighbours as far as the ranges give them: the plane before if it was the
      // last one tried, the one after if it comes next.
      below_ = k_ - 1 == last_k_ ? last_cost_ : kUnknown;
      above_ = kUnknown;
      cost_ = cost;
      best_ = k_;
    } else if (best_ >= 0 && k_ == best_ + 1) {
      above_ = cost;
    }
    if (minima_) Track(cost);
    last_k_ = k_;
    last_cost_ = cost;
    if (++k_ <= hi_[q_]) {
      next_ = k_;
      return;
    }
    if (minima_) EndOfRange();
    if (++q_ < ranges_) {
      next_ = k_ = lo_[q_];
      return;
    }
    EndOfRanges();
  }
  void EndOfRanges() {
    // No camera pair sees any candidate: the middle one, so that depth stays finite.
    if (best_ < 0) best_ = fallback_;
    if (walk_) return Walk();
    phase_ = kDone;
    next_ = -1;
  }
  // The walk: the best's unknown neighbours first (those the ranges tried are known), then a
  // move to the better neighbour while one is better, at most twice.
  void Walk() {
    for (;;) {
      if (std::isnan(below_)) {
        if (best_ - 1 >= 0) {
          phase_ = kBelow;
          next_ = best_ - 1;
          return;
        }
        below_ = kNoCost;
      }
      if (std::isnan(above_)) {
        if (best_ + 1 < planes_) {
          phase_ = kAbove;
          next_ = best_ + 1;
          return;
        }
        above_ = kNoCost;
      }
      if (moves_ == 2 || !(below_ < cost_ || above_ < cost_)) break;
      ++moves_;
      if (below_ < above_) {
        above_ = cost_;
        cost_ = below_;
        --best_;
        below_ = kUnknown;
      } else {
        below_ = cost_;
        cost_ = above_;
        ++best_;
        above_ = kUnknown;
      }
    }
    phase_ = kDone;
    next_ = -1;
  }
  // Plane k_ − 1 is a local minimum when its cost is below the next and at most the one before.
  void Track(float cost) {
    const bool first = k_ == lo_[q_];
    if (first) {
      before_previous_ = kNoCost;
    } else if (previous_ < cost && previous_ <= before_previous_) {
      Keep(previous_, k_ - 1);
    }
    before_previous_ = first ? kNoCost : previous_;
    previous_ = cost;
  }
  // At the end of an interval (k_ one past it): its last plane is a minimum when at most the one before.
  void EndOfRange() {
    if (previous_ <= before_previous_) Keep(previous_, k_ - 1);
    previous_ = before_previous_ = kNoCost;
  }
  // The kMaxMinima lowest minima, by cost.
  void Keep(float cost, int plane) {
    const bool full = n_minima_ == kMaxMinima;
    if (full && cost >= minimum_cost_[kMaxMinima - 1]) return;
    int i = full ? kMaxMinima - 1 : n_minima_++;
    while (i > 0 && minimum_cost_[i - 1] > cost) {
      minimum_cost_[i] = minimum_cost_[i - 1];
      minimum_plane_[i] = minimum_plane_[i - 1];
      --i;
    }
    minimum_cost_[i] = cost;
    minimum_plane_[i] = plane;
  }
  int lo_[kMaxRanges], hi_[kMaxRanges];
  int ranges_ = 0, planes_ = 0, q_ = 0, k_ = 0, best_ = -1, moves_ = 0, next_ = -1;
  int fallback_ = 0;  // the best where no candidate has a finite cost
  bool walk_ = false, minima_ = false;
  int last_k_ = -2;  // the plane last tried in the ranges and its cost
  float last_cost_ = kNoCost;
  int n_minima_ = 0, minimum_plane_[kMaxMinima];
  float minimum_cost_[kMaxMinima], previous_ = kNoCost, before_previous_ = kNoCost;
  Phase phase_ = kDone;
  float cost_ = kNoCost, below_ = kNoCost, above_ = kNoCost;
};

// Lanes in `active` whose cost is below their best's take the plane (the first of equal costs
// stays: candidates come in increasing plane order).
inline void KeepBetter(uint32_t active, const int* plane, const float* cost, int* best, float* best_cost) {
  for (int l = 0; l < kSweepLanes; ++l) {
    const bool better = (active >> l & 1) && cost[l] < best_cost[l];
    best[l] = better ? plane[l] : best[l];
    best_cost[l] = better ? cost[l] : best_cost[l];
  }
}

// The searches of up to sixteen rays side by side at a searched level where only the best
// plane is wanted (no neighbours' costs, no minima): every round each lane tries the next
// plane of its ranges' union, in order. The same plane and cost as RaySearch (the first
// minimum; with no finite cost, the middle of the first range as given) in short loops over
// the lanes. Costs are never NaN (the kernels give +inf where no camera pair sees a point).
class RangeLanes {
 public:
  static constexpr int kLanes = kSweepLanes;
  static constexpr float kNoCost = RaySearch::kNoCost;

  // Lane `lane`'s ranges [lo_i, hi_i] (1 to 4, sorted by lo, lo_i ≤ hi_i).
  void Set(int lane, const int* lo, const int* hi, int ranges) {
    const int n = MergeRanges(lo, hi, ranges, kMaxRanges, &lo_[0][lane], &hi_[0][lane], kLanes);
    count_[lane] = 0;
    for (int q = 0; q < n; ++q) count_[lane] += hi_[q][lane] - lo_[q][lane] + 1;
    first_[lane] = ranges > 0 ? (lo[0] + hi[0]) / 2 : 0;
  }

  // Runs the searches of the lanes in `lanes`; `evaluate(plane, active, cost)` fills cost[l]
  // for the lanes l set in `active`, at plane[l].
  template <typename Evaluate>
  void Run(uint32_t lanes, Evaluate&& evaluate) {
    int plane[kLanes], q[kLanes];
    float cost[kLanes];
    int rounds = 0;
    for (int l = 0; l < kLanes; ++l) {
      best_[l] = -1;
      cost_[l] = kNoCost;
      q[l] = 0;
      plane[l] = lo_[0][l];
      if (lanes >> l & 1) rounds = std::max(rounds, count_[l]);
    }
    for (int r = 0; r < rounds; ++r) {
      uint32_t active = 0;
      for (int l = 0; l < kLanes; ++l) {
        if ((lanes >> l & 1) && r < count_[l]) active |= 1u << l;
      }
      evaluate(plane, active, cost);
      KeepBetter(active, plane, cost, best_, cost_);
      for (int l = 0; l < kLanes; ++l) {
        // On to the next plane of the union (past its end the lane is inactive).
        const bool next_range = plane[l] >= hi_[q[l]][l] && q[l] + 1 < kMaxRanges;
        q[l] += next_range;
        plane[l] = next_range ? lo_[q[l]][l] : plane[l] + 1;
      }
    }
    for (int l = 0; l < kLanes; ++l) {
      if (best_[l] < 0) best_[l] = first_[l];  // no camera pair saw any: the middle of the first
    }
  }

  int best(int lane) const { return best_[lane]; }
  float cost(int lane) const { return cost_[lane]; }

 private:
  static constexpr int kMaxRanges = 4;
  int lo_[kMaxRanges][kLanes] = {}, hi_[kMaxRanges][kLanes] = {}, count_[kLanes] = {}, first_[kLanes] = {};
  int best_[kLanes];
  float cost_[kLanes];
};

// The walk of up to sixteen rays side by side (walk levels, tabulated mappings), in rounds all
// lanes take together: each ray's candidates (its 2×2 coarse rays' planes), then both
// neighbours of the best, then up to two moves to a better neighbour. It gives every ray the
// plane, cost and neighbour costs RaySearch gives it with `walk` — a walk level's candidates
// are never neighbours (a coarse step is at least two planes, so the ranges never tell a
// neighbour's cost) — in short loops over the lanes instead of a state machine per ray.
class WalkLanes {
 public:
  static constexpr int kLanes = kSweepLanes;
  static constexpr float kNoCost = RaySearch::kNoCost;

  // Lane `lane`'s candidates (1 to 4, sorted; equal ones are tried once).
  void Set(int lane, const int* sorted, int n) {
    int m = 0;
    for (int q = 0; q < n; ++q) {
      if (m == 0 || sorted[q] != candidates_[m - 1][lane]) candidates_[m++][lane] = sorted[q];
    }
    count_[lane] = m;
  }

  // Runs the walks of the lanes in `lanes` over `planes` planes; `evaluate(plane, active,
  // cost)` fills cost[l] for the lanes l set in `active`, at plane[l].
  template <typename Evaluate>
  void Run(uint32_t lanes, int planes, Evaluate&& evaluate) {
    int plane[kLanes];
    float cost[kLanes];
    int rounds = 0;
    for (int l = 0; l < kLanes; ++l) {
      best_[l] = -1;
      cost_[l] = kNoCost;
      if (lanes >> l & 1) rounds = std::max(rounds, count_[l]);
    }
    // The candidates, the first of equal costs winning.
    for (int r = 0; r < rounds; ++r) {
      uint32_t active = 0;
      for (int l = 0; l < kLanes; ++l) {
        plane[l] = candidates_[r][l];
        if ((lanes >> l & 1) && r < count_[l]) active |= 1u << l;
      }
      evaluate(plane, active, cost);
      KeepBetter(active, plane, cost, best_, cost_);
    }
    for (int l = 0; l < kLanes; ++l) {
      if (best_[l] < 0) best_[l] = candidates_[0][l];  // no camera pair saw any: the first
    }
    // Both neighbours (+inf beyond the planes).
    for (const int side : {-1, 1}) {
      uint32_t active = 0;
      for (int l = 0; l < kLanes; ++l) {
        plane[l] = best_[l] + side;
        if ((lanes >> l & 1) && plane[l] >= 0 && plane[l] < planes) active |= 1u << l;
      }
      evaluate(plane, active, cost);
      float* to = side < 0 ? below_ : above_;
      for (int l = 0; l < kLanes; ++l) to[l] = (active >> l & 1) ? cost[l] : kNoCost;
    }
    // Up to two moves to the better neighbour; the one beyond it is evaluated next.
    int side_of[kLanes];
    for (int move = 0; move < 2; ++move) {
      uint32_t active = 0, moving = 0;
      for (int l = 0; l < kLanes; ++l) {
        if (!(lanes >> l & 1) || !(below_[l] < cost_[l] || above_[l] < cost_[l])) continue;
        moving |= 1u << l;
        if (below_[l] < above_[l]) {
          above_[l] = cost_[l];
          cost_[l] = below_[l];
          plane[l] = --best_[l] - 1;
          side_of[l] = -1;
        } else {
          below_[l] = cost_[l];
          cost_[l] = above_[l];
          plane[l] = ++best_[l] + 1;
          side_of[l] = 1;
        }
        if (plane[l] >= 0 && plane[l] < planes) {
          active |= 1u << l;
        } else {
          (side_of[l] < 0 ? below_ : above_)[l] = kNoCost;
        }
      }
      if (!moving) break;
      if (active) evaluate(plane, active, cost);
      for (uint32_t m = active; m; m &= m - 1) {
        const int l = __builtin_ctz(m);
        (side_of[l] < 0 ? below_ : above_)[l] = cost[l];
      }
    }
  }

  int best(int lane) const { return best_[lane]; }
  float cost(int lane) const { return cost_[lane]; }
  float below(int lane) const { return below_[lane]; }
  float above(int lane) const { return above_[lane]; }

 private:
  int candidates_[4][kLanes] = {}, count_[kLanes] = {};
  int best_[kLanes];
  float cost_[kLanes], below_[kLanes], above_[kLanes];
};

}  // namespace lfd
