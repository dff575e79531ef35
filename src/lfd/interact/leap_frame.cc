#include "lfd/interact/leap_frame.h"

#include <cmath>

#include <fmt/format.h>

#include "lfd/util/error.h"

namespace lfd {
namespace {

// A field reader that names where it is: "wave.json frame 12: hands[0].palmPosition".
class Fields {
 public:
  Fields(const nlohmann::json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j_.is_object()) Fail("", "an object", j_);
  }
  bool Has(const char* key) const { return j_.contains(key) && !j_.at(key).is_null(); }
  const nlohmann::json& Get(const char* key) const {
    if (!Has(key)) ThrowInputError("{}: {}{}: missing", where_, Prefix(), key);
    return j_.at(key);
  }
  double Number(const char* key, double lo, double hi) const {
    const nlohmann::json& v = Get(key);
    if (!v.is_number()) Fail(key, "a number", v);
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) Fail(key, fmt::format("a finite number within {}…{}", lo, hi), v);
    return x;
  }
  double Number(const char* key, double lo, double hi, double fallback) const {
    return Has(key) ? Number(key, lo, hi) : fallback;
  }
  int64_t Integer(const char* key) const {
    const nlohmann::json& v = Get(key);
    if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() &&
                                     std::fabs(v.get<double>()) < 9e15)) {
      Fail(key, "an integer", v);
    }
    return v.is_number_integer() ? v.get<int64_t>() : static_cast<int64_t>(v.get<double>());
  }
  Eigen::Vector3d Vector(const char* key, double bound) const {
    const nlohmann::json& v = Get(key);
    if (!v.is_array() || v.size() != 3) Fail(key, "[x, y, z]", v);
    Eigen::Vector3d out;
    for (int k = 0; k < 3; ++k) {
      if (!v[static_cast<size_t>(k)].is_number()) Fail(key, "[x, y, z] of numbers", v);
      out[k] = v[static_cast<size_t>(k)].get<double>();
      if (!std::isfinite(out[k]) || std::fabs(out[k]) > bound) Fail(key, fmt::format("[x, y, z] of finite numbers within ±{:g}", bound), v);
    }
    return out;
  }
  Eigen::Vector3d Vector(const char* key, double bound, const Eigen::Vector3d& fallback) const {
    return Has(key) ? Vector(key, bound) : fallback;
  }
  std::string Prefix() const { return prefix_.empty() ? "" : prefix_ + "."; }
  void SetPrefix(std::string p) { prefix_ = std::move(p); }
  [[noreturn]] void Fail(const char* key, const std::string& expected, const nlohmann::json& got) const {
    std::string shown = got.dump();
    if (shown.size() > 60) shown = shown.substr(0, 57) + "...";
    ThrowInputError("{}: {}{}: expected {}, got {}", where_, Prefix(), key, expected, shown);
  }

 private:
  const nlohmann::json& j_;
  std::string where_;
  std::string prefix_;
};

nlohmann::json V(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

LeapFrame LeapFrameFromJson(const nlohmann::json& j, const std::string& where, const LeapLimits& limits) {
  Fields f(j, where);
  LeapFrame frame;
  frame.id = f.Integer("id");
  frame.timestamp_us = f.Integer("timestamp");
  if (frame.timestamp_us < 0 || frame.timestamp_us > kMaxLeapTimestampUs) {
    f.Fail("timestamp", fmt::format("the device's clock in µs, an integer within 0…{}", kMaxLeapTimestampUs), f.Get("timestamp"));
  }
  frame.frame_rate = f.Number("currentFrameRate", 0.0, 1e4, 0.0);
  const double pos = limits.max_coordinate_mm;
  if (f.Has("hands")) {
    const nlohmann::json& hands = f.Get("hands");
    if (!hands.is_array() || hands.size() > limits.max_hands) f.Fail("hands", fmt::format("a list of at most {} hands", limits.max_hands), hands);
    for (size_t i = 0; i < hands.size(); ++i) {
      Fields h(hands[i], where);
      h.SetPrefix(fmt::format("hands[{}]", i));
      LeapHand hand;
      hand.id = h.Integer("id");
      if (h.Has("type")) {
        if (!h.Get("type").is_string()) h.Fail("type", "\"left\" or \"right\"", h.Get("type"));
        hand.type = h.Get("type").get<std::string>();
        if (hand.type != "left" && hand.type != "right") h.Fail("type", "\"left\" or \"right\"", h.Get("type"));
      }
      hand.palm_position = h.Vector("palmPosition", pos);
      hand.stabilized_palm_position = h.Vector("stabilizedPalmPosition", pos, hand.palm_position);
      hand.palm_normal = h.Vector("palmNormal", 2.0);
      hand.direction = h.Vector("direction", 2.0);
      hand.palm_velocity = h.Vector("palmVelocity", pos, Eigen::Vector3d::Zero());
      hand.grab_strength = h.Number("grabStrength", 0.0, 1.0, 0.0);
      hand.pinch_strength = h.Number("pinchStrength", 0.0, 1.0, 0.0);
      hand.sphere_radius = h.Number("sphereRadius", 0.0, pos, 0.0);
      hand.confidence = h.Number("confidence", 0.0, 1.0, 1.0);
      frame.hands.push_back(std::move(hand));
    }
  }
  if (f.Has("pointables")) {
    const nlohmann::json& ps = f.Get("pointables");
    if (!ps.is_array() || ps.size() > limits.max_pointables) {
      f.Fail("pointables", fmt::format("a list of at most {} pointables", limits.max_pointables), ps);
    }
    for (size_t i = 0; i < ps.size(); ++i) {
      Fields p(ps[i], where);
      p.SetPrefix(fmt::format("pointables[{}]", i));
      LeapPointable pt;
      pt.id = p.Integer("id");
      pt.hand_id = p.Has("handId") ? p.Integer("handId") : -1;
      if (p.Has("tool")) {
        if (!p.Get("tool").is_boolean()) p.Fail("tool", "true or false", p.Get("tool"));
        pt.tool = p.Get("tool").get<bool>();
      }
      pt.type = p.Has("type") ? static_cast<int>(p.Number("type", -1, 4)) : -1;
      pt.tip_position = p.Vector("tipPosition", pos);
      pt.stabilized_tip_position = p.Vector("stabilizedTipPosition", pos, pt.tip_position);
      pt.direction = p.Vector("direction", 2.0);
      pt.tip_velocity = p.Vector("tipVelocity", pos, Eigen::Vector3d::Zero());
      pt.length = p.Number("length", 0.0, pos, 0.0);
      frame.pointables.push_back(std::move(pt));
    }
  }
  return frame;
}

nlohmann::json LeapFrame::ToJson() const {
  nlohmann::json hs = nlohmann::json::array(), ps = nlohmann::json::array();
  for (const LeapHand& h : hands) {
    nlohmann::json j = {{"id", h.id},
                        {"palmPosition", V(h.palm_position)},
                        {"stabilizedPalmPosition", V(h.stabilized_palm_position)},
                        {"palmNormal", V(h.palm_normal)},
                        {"direction", V(h.direction)},
                        {"palmVelocity", V(h.palm_velocity)},
                        {"grabStrength", h.grab_strength},
                        {"pinchStrength", h.pinch_strength},
                        {"sphereRadius", h.sphere_radius},
                        {"confidence", h.confidence}};
    if (!h.type.empty()) j["type"] = h.type;
    hs.push_back(j);
  }
  for (const LeapPointable& p : pointables) {
    ps.push_back({{"id", p.id},
                  {"handId", p.hand_id},
                  {"type", p.type},
                  {"tool", p.tool},
                  {"tipPosition", V(p.tip_position)},
                  {"stabilizedTipPosition", V(p.stabilized_tip_position)},
                  {"direction", V(p.direction)},
                  {"tipVelocity", V(p.tip_velocity)},
                  {"length", p.length}});
  }
  return {{"id", id}, {"timestamp", timestamp_us}, {"currentFrameRate", frame_rate}, {"hands", hs}, {"pointables", ps}};
}

std::optional<LeapFrame> ParseLeapMessage(std::string_view text, const LeapLimits& limits) {
  LFD_REQUIRE(text.size() <= limits.max_message_bytes, "leap message: {} bytes, more than the {} a frame may have",
              text.size(), limits.max_message_bytes);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError("leap message: not JSON ({})", e.what());
  }
  if (!j.is_object()) ThrowInputError("leap message: expected a JSON object");
  if (!j.contains("id") && !j.contains("hands")) return std::nullopt;  // the greeting, an event
  return LeapFrameFromJson(j, "leap message", limits);
}

std::optional<Eigen::Vector3d> IndexFingertip(const LeapFrame& frame) {
  if (frame.pointables.empty()) return std::nullopt;
  if (!frame.hands.empty()) {
    const int64_t hand = frame.hands[0].id;
    const LeapPointable* first = nullptr;
    for (const LeapPointable& p : frame.pointables) {
      if (p.hand_id != hand) continue;
      if (p.type == 1) return p.tip_position;
      if (!first) first = &p;
    }
    if (first) return first->tip_position;
  }
  return frame.pointables[0].tip_position;
}

}  // namespace lfd
