#pragma once
// The Leap Motion hand frame (thesis 5.2; ../shared/data/leap/leapjs/Leap_JSON.rst): what the
// Leap service sends over its WebSocket (protocol 6) and what recordings hold, in the Leap's
// own frame (millimetres, origin at the device, y up, z towards the user). Parsing is strict
// and bounded: every error names the field and what was expected, and nothing unbounded is
// allocated (interact/ feeds on devices and networks).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace lfd {

struct LeapHand {
  int64_t id = 0;
  std::string type;                          // "left", "right", or empty (older protocols)
  Eigen::Vector3d palm_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d stabilized_palm_position = Eigen::Vector3d::Zero();  // the palm position when absent
  Eigen::Vector3d palm_normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // palm → fingers
  Eigen::Vector3d palm_velocity = Eigen::Vector3d::Zero();  // mm/s
  double grab_strength = 0.0, pinch_strength = 0.0;   // 0…1
  double sphere_radius = 0.0;                          // mm; 0 when absent
  double confidence = 1.0;                             // 0…1; 1 when absent (older protocols)
};

struct LeapPointable {
  int64_t id = 0, hand_id = -1;
  int type = -1;  // 0 thumb … 4 pinky; −1 unknown or a tool
  bool tool = false;
  Eigen::Vector3d tip_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d stabilized_tip_position = Eigen::Vector3d::Zero();  // the tip when absent
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  Eigen::Vector3d tip_velocity = Eigen::Vector3d::Zero();
  double length = 0.0;
};

// Timestamps are the device's clock in µs since the service started: never negative, and at
// most 2^53 (285 years; JSON numbers hold integers exactly up to there, and differences of
// timestamps cannot overflow).
inline constexpr int64_t kMaxLeapTimestampUs = int64_t{1} << 53;

struct LeapFrame {
  int64_t id = 0;
  int64_t timestamp_us = 0;  // the device's clock, µs, 0…kMaxLeapTimestampUs
  double frame_rate = 0.0;   // currentFrameRate; 0 when absent
  std::vector<LeapHand> hands;
  std::vector<LeapPointable> pointables;

  nlohmann::json ToJson() const;  // protocol-6 field names, what FromJson reads back
};

struct LeapLimits {
  size_t max_hands = 16, max_pointables = 128;
  double max_coordinate_mm = 1e6;  // positions and velocities beyond this are refused
  size_t max_message_bytes = size_t{1} << 20;  // a WebSocket frame message
};

// The pointing fingertip of the frame's first hand: its index finger's tip (type 1), else its
// first pointable's, else the first pointable's of any hand; nullopt when there is none.
std::optional<Eigen::Vector3d> IndexFingertip(const LeapFrame& frame);

// One frame from its JSON object; InputError "<where>: <field>: expected …".
LeapFrame LeapFrameFromJson(const nlohmann::json& frame, const std::string& where, const LeapLimits& limits = {});

// One message of the Leap service's stream: a frame, or nullopt for messages that are not
// frames (the {"version": …, "serviceVersion": …} greeting, events). InputError naming what
// was wrong for malformed ones (not JSON, over max_message_bytes, a broken frame).
std::optional<LeapFrame> ParseLeapMessage(std::string_view text, const LeapLimits& limits = {});

}  // namespace lfd
