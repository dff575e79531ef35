#include "lfd/interact/gesture_cases.h"

#include <cmath>
#include <optional>

#include <Eigen/Geometry>

namespace lfd {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kStart = 0.3;        // hands still before the gesture, s
constexpr double kKeyStep = 1.0;      // one key a second, four keys of motion
constexpr double kSettle = 0.2;       // still after

// A hand at `palm` turned by `r` from the rest pose (pointing away from the user, palm down).
HandKey Key(double t, const Eigen::Vector3d& palm, const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity(), double grab = 0.0) {
  HandKey k;
  k.t = t;
  k.palm = palm;
  k.direction = r * Eigen::Vector3d(0, 0, -1);
  k.normal = r * Eigen::Vector3d(0, -1, 0);
  k.grab = grab;
  return k;
}

Eigen::Matrix3d Turn(double deg, const Eigen::Vector3d& axis) { return Eigen::AngleAxisd(deg * kDeg, axis.normalized()).toRotationMatrix(); }

// A script that holds its first pose until kStart, goes through `poses` a second apart, and
// holds the last one for kSettle.
HandScript Script(int id, const std::string& type, const std::vector<HandKey>& poses) {
  HandScript s;
  s.id = id;
  s.type = type;
  HandKey first = poses.front();
  first.t = 0;
  s.keys.push_back(first);
  for (size_t i = 0; i < poses.size(); ++i) {
    HandKey k = poses[i];
    k.t = kStart + kKeyStep * static_cast<double>(i);
    s.keys.push_back(k);
  }
  HandKey last = s.keys.back();
  last.t += kSettle;
  s.keys.push_back(last);
  return s;
}

GestureCase Case(const std::string& name, bool map, int intended, std::vector<HandScript> hands, double start = kStart) {
  GestureCase c;
  c.name = name;
  c.map = map;
  c.intended = intended;
  c.hands = std::move(hands);
  c.from_s = start;
  c.to_s = c.hands.front().keys[c.hands.front().keys.size() - 2].t;
  return c;
}

// Two open hands `distance` apart about `centre`.
std::vector<HandScript> TwoHands(const std::vector<std::pair<Eigen::Vector3d, double>>& centre_distance, double left_grab = 0.0,
                                 const std::vector<Eigen::Matrix3d>& right_turns = {}) {
  std::vector<HandKey> left, right;
  for (size_t i = 0; i < centre_distance.size(); ++i) {
    const auto& [c, d] = centre_distance[i];
    left.push_back(Key(0, c - Eigen::Vector3d(d / 2, 0, 0), Eigen::Matrix3d::Identity(), left_grab));
    right.push_back(Key(0, c + Eigen::Vector3d(d / 2, 0, 0), right_turns.empty() ? Eigen::Matrix3d::Identity() : right_turns[i]));
  }
  return {Script(1, "left", left), Script(2, "right", right)};
}

const Eigen::Vector3d kHome(0, 200, 0);

}  // namespace

std::vector<GestureCase> ObjectGestureCases() {
  std::vector<GestureCase> cases;
  // Rotation about all three axes at once: the wrist turns about a different oblique axis each second.
  cases.push_back(Case("rotate", false, static_cast<int>(ObjectGesture::kRotate),
                       {Script(1, "right",
                               {Key(0, kHome), Key(0, kHome, Turn(45, {1, 0.5, 0.3})), Key(0, kHome, Turn(40, {0.3, 1, 0.5})),
                                Key(0, kHome, Turn(45, {0.5, 0.3, 1})), Key(0, kHome)})}));
  // Both hands moving together, 200 mm apart.
  cases.push_back(Case("translate", false, static_cast<int>(ObjectGesture::kTranslate),
                       TwoHands({{kHome, 200},
                                 {kHome + Eigen::Vector3d(80, 40, -30), 200},
                                 {kHome + Eigen::Vector3d(-60, -30, 40), 200},
                                 {kHome + Eigen::Vector3d(50, 60, 0), 200},
                                 {kHome, 200}})));
  // The hands moving apart and together about a still midpoint.
  cases.push_back(Case("scale", false, static_cast<int>(ObjectGesture::kScale),
                       TwoHands({{kHome, 200}, {kHome, 320}, {kHome, 160}, {kHome, 300}, {kHome, 200}})));
  // The left palm closed, the right wrist rolling back and forth.
  cases.push_back(Case("spin", false, static_cast<int>(ObjectGesture::kSpin),
                       TwoHands({{kHome, 220}, {kHome, 220}, {kHome, 220}, {kHome, 220}, {kHome, 220}}, 1.0,
                                {Eigen::Matrix3d::Identity(), Turn(80, {0, 0, 1}), Turn(-10, {0, 0, 1}), Turn(80, {0, 0, 1}),
                                 Eigen::Matrix3d::Identity()})));
  return cases;
}

std::vector<GestureCase> MapGestureCases() {
  std::vector<GestureCase> cases;
  cases.push_back(Case("map pan", true, static_cast<int>(MapGesture::kPan),
                       {Script(1, "right",
                               {Key(0, kHome), Key(0, kHome + Eigen::Vector3d(100, 50, 0)), Key(0, kHome + Eigen::Vector3d(-80, -20, 20)),
                                Key(0, kHome + Eigen::Vector3d(60, -60, 0)), Key(0, kHome)})}));
  // The palm settles for 0.6 s (rotation starts after still_s), then the hand turns in place.
  GestureCase rotate = Case("map rotate", true, static_cast<int>(MapGesture::kRotate),
                            {Script(1, "right",
                                    {Key(0, kHome), Key(0, kHome, Turn(60, {0, 1, 0})), Key(0, kHome, Turn(-30, {0, 1, 0})),
                                     Key(0, kHome, Turn(40, {0.3, 1, 0})), Key(0, kHome)})});
  for (HandKey& k : rotate.hands[0].keys) k.t += 0.3;
  rotate.from_s += 0.3;
  rotate.to_s += 0.3;
  rotate.precursors = {static_cast<int>(MapGesture::kPan)};
  cases.push_back(rotate);
  cases.push_back(Case("map zoom", true, static_cast<int>(MapGesture::kZoom),
                       TwoHands({{kHome, 200}, {kHome, 350}, {kHome, 150}, {kHome, 300}, {kHome, 200}})));
  return cases;
}

SyntheticHandOptions NoisyHands(uint64_t seed) {
  SyntheticHandOptions o;
  o.tremor_mm = 0.5;
  o.tremor_deg = 0.3;
  o.dropouts_per_s = 0.5;
  o.freezes_per_s = 0.5;
  o.false_positions_per_s = 1.0;
  o.seed = seed;
  return o;
}

GestureScore ScoreGestureCase(const GestureCase& c, const SyntheticHandOptions& hands, const ObjectGestureOptions& object_options,
                              const MapNavigationOptions& map_options) {
  const std::vector<LeapFrame> frames = SynthesizeHands(c.hands, hands);
  // Every case is scored by the recogniser its gestures belong to.
  std::optional<ObjectGestures> object;
  std::optional<MapNavigator> map;
  if (c.map) {
    map.emplace(map_options);
  } else {
    object.emplace(ExtentsBox::Unbounded(), object_options);
  }
  GestureScore score;
  score.name = c.name;
  int previous = 0;
  bool entered = false;
  const LeapFrame* before = nullptr;
  for (const LeapFrame& f : frames) {
    const bool reported = !f.hands.empty() && !(before && !before->hands.empty() &&
                                                before->hands[0].palm_position == f.hands[0].palm_position);
    before = &f;
    const int mode = c.map ? static_cast<int>(map->Update(f).mode) : static_cast<int>(object->Update(f).mode);
    const double t = f.timestamp_us * 1e-6;
    const bool inside = t >= c.from_s && t <= c.to_s;
    if (mode != previous) {
      const bool allowed = mode == 0 || mode == c.intended ||
                           std::find(c.precursors.begin(), c.precursors.end(), mode) != c.precursors.end();
      if (!allowed || (inside && entered && previous == c.intended)) ++score.spurious_switches;
    }
    if (mode == c.intended) entered = true;
    if (inside) {
      ++score.frames;
      score.reported_frames += reported;
      if (mode == c.intended) {
        ++score.correct;
        score.reported_correct += reported;
        if (score.recognised_after_s < 0) score.recognised_after_s = std::max(0.0, t - c.from_s);
      }
    }
    previous = mode;
  }
  return score;
}

nlohmann::json RecordingRotation::ToJson() const {
  return {{"frames_with_hands", frames_with_hands},
          {"rotate_frames", rotate_frames},
          {"turned_deg", {{"x", turned_deg.x()}, {"y", turned_deg.y()}, {"z", turned_deg.z()}}}};
}

RecordingRotation RotationOfRecording(const std::vector<LeapFrame>& frames, const ObjectGestureOptions& options) {
  ObjectGestures gestures(ExtentsBox::Unbounded(), options);
  RecordingRotation r;
  bool have = false;
  double last_t = 0;
  Eigen::Quaterniond last = Eigen::Quaterniond::Identity();
  for (const LeapFrame& f : frames) {
    const ObjectGestureState& s = gestures.Update(f);
    if (!f.hands.empty()) ++r.frames_with_hands;
    if (s.mode == ObjectGesture::kRotate) ++r.rotate_frames;
    if (!have || s.t - last_t >= 0.1) {
      if (have) {
        const Eigen::AngleAxisd step(s.pose.orientation * last.conjugate());
        r.turned_deg += (step.angle() / kDeg * step.axis()).cwiseAbs();
      }
      have = true;
      last_t = s.t;
      last = s.pose.orientation;
    }
  }
  return r;
}

}  // namespace lfd
