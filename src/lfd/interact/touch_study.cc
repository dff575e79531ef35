#include "lfd/interact/touch_study.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/LU>

#include "lfd/interact/questionnaires.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

constexpr double kFingerMm = 80.0;        // synthetic hands' index tip along the hand's direction


uint64_t Mix(uint64_t seed, uint64_t salt) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ull + salt + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

const char* TouchConditionName(TouchCondition c) { return c == TouchCondition::k2D ? "2D" : "3D"; }

void TouchStudyOptions::Check() const {
  LFD_REQUIRE(trials_per_condition >= 1 && trials_per_condition <= 1000, "touch study: trials_per_condition {} must be 1…1000",
              trials_per_condition);
  for (const double v : {tile_mm, edge_margin_mm, min_separation_mm, pause_s, timeout_s, depth_3d_max_mm - depth_3d_min_mm}) {
    LFD_REQUIRE(std::isfinite(v) && v >= 0, "touch study: sizes, times and the 3D depth range must be ≥ 0 (got {})", v);
  }
  LFD_REQUIRE(tile_mm > 0 && timeout_s > 0, "touch study: tile_mm and timeout_s must be > 0");
  LFD_REQUIRE(std::isfinite(plane_2d_mm) && std::isfinite(depth_3d_min_mm), "touch study: depths must be finite");
  touch.Check();
}

std::vector<PlannedTrial> PlanTouchSession(int participant, const Display& display, const TouchStudyOptions& o, uint64_t seed) {
  o.Check();
  std::mt19937_64 rng(Mix(seed, static_cast<uint64_t>(participant)));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double hx = display.screen_width_mm() / 2 - o.edge_margin_mm, hy = display.screen_height_mm() / 2 - o.edge_margin_mm;
  LFD_REQUIRE(hx > 0 && hy > 0, "touch study: edge_margin_mm {} leaves no room on a {} × {} mm screen", o.edge_margin_mm,
              display.screen_width_mm(), display.screen_height_mm());
  const bool three_first = uni(rng) < 0.5;  // the conditions' order, random per participant
  std::vector<PlannedTrial> trials;
  for (int order = 0; order < 2; ++order) {
    const TouchCondition condition = (order == 0) == three_first ? TouchCondition::k3D : TouchCondition::k2D;
    for (int i = 0; i < o.trials_per_condition; ++i) {
      PlannedTrial t;
      t.participant = participant;
      t.order = order;
      t.condition = condition;
      t.index = i;
      t.tiles.tile_mm = o.tile_mm;
      for (size_t k = 0; k < 3; ++k) {
        for (int attempt = 0;; ++attempt) {
          LFD_REQUIRE(attempt < 10000, "touch study: cannot place three tiles {} mm apart on the screen", o.min_separation_mm);
          const Eigen::Vector3d c((2 * uni(rng) - 1) * hx, (2 * uni(rng) - 1) * hy,
                                  condition == TouchCondition::k2D ? o.plane_2d_mm
                                                                   : o.depth_3d_min_mm + uni(rng) * (o.depth_3d_max_mm - o.depth_3d_min_mm));
          bool apart = true;
          for (size_t j = 0; j < k; ++j) apart = apart && (c - t.tiles.tiles[j]).head<2>().norm() >= o.min_separation_mm;
          if (!apart) continue;
          t.tiles.tiles[k] = c;
          break;
        }
      }
      t.tiles.target = static_cast<int>(std::min(2.0, std::floor(3 * uni(rng))));
      trials.push_back(t);
    }
  }
  return trials;
}

TouchSession::TouchSession(const Display& display, std::vector<PlannedTrial> trials, const Affine34& display_from_leap,
                           const TouchStudyOptions& options)
    : display_(display), trials_(std::move(trials)), options_(options) {
  options.Check();
  LFD_REQUIRE(!trials_.empty(), "touch session: no trials");
  leap_.display_from_leap = display_from_leap;
}

void TouchSession::Show(double t) {
  if (next_ >= trials_.size()) return;
  current_ = next_++;
  shown_at_ = t;
  detector_.emplace(display_, trials_[*current_].tiles.Faces(), options_.touch);
  results_.push_back({trials_[*current_], t, -1.0, 0});
}

void TouchSession::Update(const LeapFrame& frame) {
  const double t = frame.timestamp_us * 1e-6;
  if (!started_) {
    started_ = true;
    Show(t);
  }
  if (!current_ && pause_until_ >= 0 && t >= pause_until_) {
    pause_until_ = -1;
    Show(t);
  }
  if (!current_) return;
  if (t < shown_at_) return;  // a frame from before the tiles appeared
  const std::optional<Eigen::Vector3d> tip = IndexFingertip(frame);
  const std::optional<int> hit = detector_->Update(t, tip ? std::optional<Eigen::Vector3d>(leap_.Apply(*tip)) : std::nullopt);
  TrialResult& r = results_.back();
  const bool touched = hit && *hit == trials_[*current_].tiles.target;
  if (hit && !touched) ++r.wrong_touches;
  if (touched || t - shown_at_ >= options_.timeout_s) {
    if (touched) r.completion_s = t - shown_at_;
    current_.reset();
    pause_until_ = t + options_.pause_s;
  }
}

void SimulatedParticipantOptions::Check() const {
  for (const double v : {reaction_s, reaction_sd_s, fitts_a_s, fitts_b_2d_s, fitts_b_3d_s, aim_sd_mm, depth_sd_2d_mm, depth_sd_3d_mm,
                         correction_s, skill_sd}) {
    LFD_REQUIRE(std::isfinite(v) && v >= 0 && v < 100, "simulated participant: every time and spread must be within 0…100 (got {})", v);
  }
  hands.Check();
}

std::vector<LeapFrame> SimulateTouchSession(const std::vector<PlannedTrial>& trials, const Display& display,
                                            const Affine34& display_from_leap, const TouchStudyOptions& study,
                                            const SimulatedParticipantOptions& p, uint64_t seed) {
  p.Check();
  std::mt19937_64 rng(Mix(seed, 7));
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double skill = std::exp(p.skill_sd * gauss(rng));  // > 1: slower
  const Eigen::Matrix3d leap_from_display = display_from_leap.leftCols<3>().inverse();
  const auto palm_for_tip = [&](const Eigen::Vector3d& tip) -> Eigen::Vector3d {
    return leap_from_display * (tip - display_from_leap.col(3)) + Eigen::Vector3d(0, 0, kFingerMm);
  };
  TouchSession session(display, trials, display_from_leap, study);
  std::vector<LeapFrame> frames;
  const Eigen::Vector3d rest(0, -display.screen_height_mm() / 4, 150);  // the hand at rest in front of the screen
  Eigen::Vector3d tip = rest;
  double now = 0.0;
  int64_t next_id = 1;
  uint64_t segment = 0;
  // Frames of the tip following `path` (times from 0), appended after `now` and fed to the
  // session; stops early when `stop` says so after a frame. Returns the time of the last frame kept.
  const auto emit = [&](const std::vector<std::pair<double, Eigen::Vector3d>>& path, const auto& stop) {
    HandScript script;
    for (const auto& [t, point] : path) {
      HandKey k;
      k.t = t;
      k.palm = palm_for_tip(point);
      script.keys.push_back(k);
    }
    SyntheticHandOptions h = p.hands;
    h.seed = Mix(seed, 1000 + segment++);
    const double dt = 1.0 / h.rate_hz;
    for (LeapFrame f : SynthesizeHands({script}, h)) {
      f.id = next_id++;
      f.timestamp_us += static_cast<int64_t>(std::llround((now + dt) * 1e6));
      session.Update(f);
      const double t = f.timestamp_us * 1e-6;
      frames.push_back(std::move(f));
      if (stop()) return t;
    }
    return frames.empty() ? now : frames.back().timestamp_us * 1e-6;
  };
  // A minimum-jerk reach from `from` to `to` after a wait, then a hold.
  const auto reach = [&](const Eigen::Vector3d& from, const Eigen::Vector3d& to, double wait, double move, double hold) {
    std::vector<std::pair<double, Eigen::Vector3d>> path = {{0.0, from}, {wait, from}};
    for (int i = 1; i <= 20; ++i) {
      const double u = i / 20.0, s = u * u * u * (10 - 15 * u + 6 * u * u);
      path.emplace_back(wait + u * move, from + s * (to - from));
    }
    path.emplace_back(wait + move + hold, to);
    return path;
  };
  const auto fitts = [&](double distance, double width, double b) { return skill * (p.fitts_a_s + b * std::log2(distance / width + 1)); };

  for (size_t k = 0; k < trials.size(); ++k) {
    // Wait until the session shows trial k, the hand withdrawn to rest after the last touch.
    while (session.results().size() <= k && !session.done()) {
      now = emit({{0.0, tip}, {0.4, rest}, {0.5, rest}}, [&] { return session.results().size() > k; });
      tip = rest;
    }
    const PlannedTrial& trial = trials[k];
    const TouchCondition condition = trial.condition;
    const Eigen::Vector3d target = trial.tiles.Faces()[static_cast<size_t>(trial.tiles.target)];
    const double depth_sd = condition == TouchCondition::k2D ? p.depth_sd_2d_mm : p.depth_sd_3d_mm;
    const double b = condition == TouchCondition::k2D ? p.fitts_b_2d_s : p.fitts_b_3d_s;
    const double radius = display.SpatialResolutionMm(target.z()) / 2 + study.touch.margin_mm;
    Eigen::Vector3d error(p.aim_sd_mm * gauss(rng), p.aim_sd_mm * gauss(rng), depth_sd * gauss(rng));
    double wait = std::max(0.1, skill * (p.reaction_s + p.reaction_sd_s * gauss(rng)));
    const auto finished = [&] { return session.current() == nullptr; };
    while (!finished()) {
      const Eigen::Vector3d aim = target + error;
      const double move = fitts((aim - tip).norm(), 2 * radius, b);
      now = emit(reach(tip, aim, wait, move, study.touch.dwell_s + p.correction_s), finished);
      tip = aim;
      // No touch: the participant re-judges the target, half as far off, and corrects.
      error = 0.5 * error + 0.25 * Eigen::Vector3d(p.aim_sd_mm * gauss(rng), p.aim_sd_mm * gauss(rng), depth_sd * gauss(rng));
      wait = 0.0;
    }
  }
  return frames;
}

nlohmann::json SimulateAnswers(int participant, uint64_t seed) {
  std::mt19937_64 rng(Mix(seed, 50000 + static_cast<uint64_t>(participant)));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::array<double, 6> base{}, importance{};
  for (size_t k = 0; k < 6; ++k) {
    base[k] = 45 + 15 * gauss(rng);
    importance[k] = gauss(rng);
  }
  const double impression = 1.0 + 0.6 * gauss(rng);
  nlohmann::json conditions = nlohmann::json::object();
  for (const char* name : {"2D", "3D"}) {
    const bool three = std::string(name) == "3D";
    nlohmann::json ratings = nlohmann::json::object();
    for (size_t k = 0; k < 6; ++k) ratings[kTlxScales[k]] = std::clamp(5 * std::round((base[k] + 8 * gauss(rng)) / 5), 0.0, 100.0);
    nlohmann::json pairs = nlohmann::json::array();
    for (size_t a = 0; a < 6; ++a) {
      for (size_t c = a + 1; c < 6; ++c) {
        const bool first = importance[a] + 0.5 * gauss(rng) > importance[c] + 0.5 * gauss(rng);
        pairs.push_back({{"pair", {kTlxScales[a], kTlxScales[c]}}, {"chose", first ? kTlxScales[a] : kTlxScales[c]}});
      }
    }
    nlohmann::json ueq = nlohmann::json::array();
    for (int i = 1; i <= 26; ++i) {
      const bool novelty = i == 3 || i == 10 || i == 15 || i == 26;
      const bool reversed = i == 3 || i == 4 || i == 5 || i == 9 || i == 10 || i == 12 || i == 17 || i == 18 || i == 19 || i == 21 ||
                            i == 23 || i == 24 || i == 25;
      const double v = std::clamp(std::round(impression + 0.8 * gauss(rng) + (novelty && three ? 0.8 : 0.0)), -3.0, 3.0);
      ueq.push_back(static_cast<int>(reversed ? 4 - v : v + 4));
    }
    conditions[name] = {{"tlx", {{"ratings", ratings}, {"pairs", pairs}}}, {"ueq", ueq}};
  }
  return {{"format", "lfd-touch-answers"}, {"version", 1}, {"participant", participant}, {"conditions", conditions}};
}

}  // namespace lfd
