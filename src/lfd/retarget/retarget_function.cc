#include "lfd/retarget/retarget_function.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "lfd/util/error.h"

namespace lfd {

RetargetMode ParseRetargetMode(const std::string& name, const std::string& what) {
  if (name == "none") return RetargetMode::kNone;
  if (name == "fill") return RetargetMode::kFill;
  if (name == "linear") return RetargetMode::kLinear;
  if (name == "log") return RetargetMode::kLog;
  if (name == "adaptive") return RetargetMode::kAdaptive;
  ThrowInputError("{} \"{}\": expected none, fill, linear, log or adaptive", what, name);
}

const char* RetargetModeName(RetargetMode mode) {
  switch (mode) {
    case RetargetMode::kNone: return "none";
    case RetargetMode::kFill: return "fill";
    case RetargetMode::kLinear: return "linear";
    case RetargetMode::kLog: return "log";
    case RetargetMode::kAdaptive: return "adaptive";
  }
  return "?";
}

void RetargetOptions::Check() const {
  saliency.Check();
  LFD_REQUIRE(std::isfinite(min_cluster_fraction) && min_cluster_fraction > 0.0 && min_cluster_fraction <= 1.0,
              "retarget option min_cluster_fraction = {}: expected a value in (0, 1]", min_cluster_fraction);
  LFD_REQUIRE(log_knots >= 2 && log_knots <= 4096, "retarget option log_knots = {}: expected 2…4096", log_knots);
  LFD_REQUIRE(std::isfinite(max_change_mm_per_frame) && max_change_mm_per_frame >= 0.0,
              "retarget option max_change_mm_per_frame = {}: expected a finite value ≥ 0 (0: no smoothing)",
              max_change_mm_per_frame);
}

RetargetOptions RetargetOptionsFromJson(const JsonValue& json) {
  json.ExpectOnlyKeys({"clusters", "histogram_bins", "colour_weight", "dilate_radius", "peak_window", "nearness_exponent",
                       "min_cluster_fraction", "log_knots", "max_change_mm_per_frame",
                       "screen_at_saliency_median", "keep_empty_ends"});
  RetargetOptions o;
  if (auto j = json.Find("clusters")) o.saliency.clusters = j->AsPositiveInt();
  if (auto j = json.Find("histogram_bins")) o.saliency.histogram_bins = j->AsPositiveInt();
  if (auto j = json.Find("colour_weight")) o.saliency.colour_weight = j->AsNonNegative();
  if (auto j = json.Find("dilate_radius")) o.saliency.dilate_radius = j->AsInt();
  if (auto j = json.Find("peak_window")) o.saliency.peak_window = j->AsInt();
  if (auto j = json.Find("nearness_exponent")) o.saliency.nearness_exponent = j->AsNonNegative();
  if (auto j = json.Find("min_cluster_fraction")) o.min_cluster_fraction = j->AsPositive();
  if (auto j = json.Find("log_knots")) o.log_knots = j->AsPositiveInt();
  if (auto j = json.Find("max_change_mm_per_frame")) o.max_change_mm_per_frame = j->AsNonNegative();
  if (auto j = json.Find("screen_at_saliency_median")) o.screen_at_saliency_median = j->AsBool();
  if (auto j = json.Find("keep_empty_ends")) o.keep_empty_ends = j->AsBool();
  o.Check();
  return o;
}

RetargetRanges MakeRetargetRanges(const Display& display, double scene_far, double scene_near) {
  LFD_REQUIRE(std::isfinite(scene_far) && std::isfinite(scene_near) && scene_far < scene_near,
              "retargeting: the scene's depth range [{}, {}] mm is empty", scene_far, scene_near);
  LFD_REQUIRE(scene_near < display.observer().z(),
              "retargeting: the scene reaches z = {} mm, beyond the observer line at z = {} mm", scene_near,
              display.observer().z());
  return {scene_far, scene_near, -display.comfortable_back_mm(), display.comfortable_front_mm()};
}

namespace {

DepthRetarget Knots(std::vector<double> xs, std::vector<double> ys, const Display& display) {
  return DepthRetarget(PiecewiseLinearMap(std::move(xs), std::move(ys)), display.observer());
}

// A cluster with fewer surface pixels than this share is empty.
constexpr double kEmptyOccupancy = 1e-3;

// Adaptive knots (see RetargetOptions: keep_empty_ends, screen_at_saliency_median). The knots
// are always the even cluster bounds, so that a video's functions share them (the smoother).
DepthRetarget AdaptiveRetarget(const Display& display, const RetargetRanges& r, const DepthSaliency& s,
                               const RetargetOptions& options, std::vector<SpringSolution>* springs) {
  const size_t n = s.saliency.size();
  const double sf = r.scene_far, sn = r.scene_near, step = (sn - sf) / static_cast<double>(n);
  const double budget = r.display_near - r.display_far;
  std::vector<double> xs(n + 1);
  for (size_t i = 0; i <= n; ++i) xs[i] = i == n ? sn : sf + step * static_cast<double>(i);
  auto linear = [&](double z) { return r.display_far + (z - sf) * budget / (sn - sf); };
  // S_min: a cluster keeps min_cluster_fraction of its even share of the budget.
  const double s_min = options.min_cluster_fraction * budget / static_cast<double>(n);
  // The occupied clusters [first, last]: empty ones at either end keep the linear share.
  size_t first = 0, last = n - 1;
  if (options.keep_empty_ends) {
    while (first < last && s.surface[first] < kEmptyOccupancy) ++first;
    while (last > first && s.surface[last] < kEmptyOccupancy) --last;
  }
  // The screen goes to the cluster bound nearest the saliency-weighted median depth of the
  // occupied clusters (saliency spread evenly within each), when that bound is inside them.
  size_t screen = 0;  // 0: no split
  if (options.screen_at_saliency_median && linear(xs[first]) < 0.0 && linear(xs[last + 1]) > 0.0) {
    double total = 0.0, acc = 0.0, median = 0.0;
    for (size_t i = first; i <= last; ++i) total += s.saliency[i];
    for (size_t i = first; i <= last && total > 0.0; ++i) {
      if (acc + s.saliency[i] >= 0.5 * total) {
        median = static_cast<double>(i) + (0.5 * total - acc) / s.saliency[i];
        break;
      }
      acc += s.saliency[i];
    }
    const size_t k = static_cast<size_t>(std::lround(median));
    if (total > 0.0 && k > first && k <= last) screen = k;
  }
  // Display lengths of clusters [from, to) squeezed into `room`; never stretched beyond their
  // scene depth (retargeting only compresses).
  std::vector<double> length(n, 0.0);
  auto solve = [&](size_t from, size_t to, double room) {
    SpringProblem p;
    for (size_t i = from; i < to; ++i) {
      p.rest_lengths.push_back(step);
      p.stiffness.push_back(s.saliency[i]);
    }
    if (static_cast<double>(to - from) * step <= room) {
      for (size_t i = from; i < to; ++i) length[i] = step;
      return;
    }
    p.total = room;
    p.min_length = std::min(s_min, room / static_cast<double>(to - from));
    springs->push_back(SolveSprings(p));
    for (size_t i = from; i < to; ++i) length[i] = springs->back().lengths[i - from];
  };
  std::vector<double> ys(n + 1, 0.0);
  if (screen > 0) {
    solve(first, screen, -linear(xs[first]));
    solve(screen, last + 1, linear(xs[last + 1]));
    ys[screen] = 0.0;
    for (size_t i = screen; i-- > first;) ys[i] = ys[i + 1] - length[i];
    for (size_t i = screen; i <= last; ++i) ys[i + 1] = ys[i] + length[i];
  } else {
    solve(first, last + 1, linear(xs[last + 1]) - linear(xs[first]));
    ys[first] = linear(xs[first]);
    for (size_t i = first; i <= last; ++i) ys[i + 1] = ys[i] + length[i];
  }
  // The empty ends: evenly from the budget's ends to the occupied range.
  for (size_t i = 0; i < first; ++i) ys[i] = r.display_far + (ys[first] - r.display_far) * i / first;
  for (size_t i = last + 2; i <= n; ++i) {
    ys[i] = ys[last + 1] + (r.display_near - ys[last + 1]) * (i - last - 1) / (n - last - 1);
  }
  return DepthRetarget(PiecewiseLinearMap(std::move(xs), std::move(ys)), display.observer());
}

}  // namespace

RetargetResult MakeRetarget(RetargetMode mode, const Display& display, const RetargetRanges& r,
                            const std::optional<DepthSaliency>& saliency, const RetargetOptions& options) {
  options.Check();
  LFD_REQUIRE(mode != RetargetMode::kNone, "retargeting: mode none has no retargeting function");
  const double sf = r.scene_far, sn = r.scene_near, df = r.display_far, dn = r.display_near;
  const double scene_depth = sn - sf, budget = dn - df;
  const double cz = display.observer().z();
  RetargetResult out{Knots({sf, sn}, {sf, sn}, display), saliency, {}};
  if (mode == RetargetMode::kFill) return out;
  if (scene_depth <= budget) {  // fits: move it inside the budget, no squeeze
    const double shift = std::clamp(0.0, df - sf, dn - sn);
    out.retarget = Knots({sf, sn}, {sf + shift, sn + shift}, display);
    return out;
  }
  switch (mode) {
    case RetargetMode::kLinear:
      out.retarget = Knots({sf, sn}, {df, dn}, display);
      break;
    case RetargetMode::kLog: {
      // Distances from the observer's plane: u' = a + b·log(u), u_near → u'_near, u_far → u'_far.
      const double un = cz - sn, uf = cz - sf, vn = cz - dn, vf = cz - df;
      const double b = (vf - vn) / std::log(uf / un), a = vn - b * std::log(un);
      std::vector<double> xs, ys;
      for (int k = 0; k < options.log_knots; ++k) {
        const double z = sf + scene_depth * k / (options.log_knots - 1);
        xs.push_back(z);
        ys.push_back(k == 0 ? df : k == options.log_knots - 1 ? dn : cz - (a + b * std::log(cz - z)));
      }
      out.retarget = Knots(std::move(xs), std::move(ys), display);
      break;
    }
    case RetargetMode::kAdaptive: {
      LFD_REQUIRE(saliency.has_value(), "adaptive retargeting needs a saliency measurement");
      out.retarget = AdaptiveRetarget(display, r, *saliency, options, &out.springs);
      break;
    }
    default:
      break;
  }
  return out;
}

nlohmann::json RetargetAnalysisJson(RetargetMode mode, const RetargetRanges& r, const RetargetResult& result,
                                    int clusters) {
  nlohmann::json list = nlohmann::json::array();
  const double step = (r.scene_near - r.scene_far) / clusters;
  for (int i = 0; i < clusters; ++i) {
    const double from = r.scene_far + step * i, to = i + 1 == clusters ? r.scene_near : from + step;
    const double s = result.saliency && static_cast<size_t>(i) < result.saliency->saliency.size()
                         ? result.saliency->saliency[static_cast<size_t>(i)]
                         : 0.0;
    list.push_back({{"scene_from", from},
                    {"scene_to", to},
                    {"display_from", result.retarget.DisplayZ(from)},
                    {"display_to", result.retarget.DisplayZ(to)},
                    {"saliency", s}});
  }
  nlohmann::json j = {{"mode", RetargetModeName(mode)},
                      {"scene_depth_range", {r.scene_far, r.scene_near}},
                      {"display_depth_range", {r.display_far, r.display_near}},
                      {"clusters", list},
                      {"retarget", result.retarget.ToJson()}};
  if (result.saliency) {
    j["histogram"] = result.saliency->histogram;
    j["occupancy"] = result.saliency->occupancy;
    j["texture"] = result.saliency->texture;
  }
  if (!result.springs.empty()) {
    nlohmann::json lambdas = nlohmann::json::array();
    for (const SpringSolution& sp : result.springs) lambdas.push_back(sp.lambda);
    j["lambda"] = lambdas;
  }
  return j;
}

DepthRetarget RetargetSmoother::Next(const DepthRetarget& target) {
  if (!previous_ || max_change_mm_ <= 0.0 || previous_->map().xs() != target.map().xs()) {
    previous_ = target;
    return target;
  }
  const std::vector<double>& y0 = previous_->map().ys();
  const std::vector<double>& y1 = target.map().ys();
  double change = 0.0;
  for (size_t i = 0; i < y0.size(); ++i) change = std::max(change, std::abs(y1[i] - y0[i]));
  const double tau = change > max_change_mm_ ? max_change_mm_ / change : 1.0;
  std::vector<double> ys(y0.size());
  for (size_t i = 0; i < ys.size(); ++i) ys[i] = y0[i] + tau * (y1[i] - y0[i]);
  previous_ = DepthRetarget(PiecewiseLinearMap(target.map().xs(), std::move(ys)), target.centre());
  return *previous_;
}

}  // namespace lfd
