#pragma once
// Leap Motion recordings (docs/interaction.md): the leapjs-playback files ({"metadata",
// "frames"}, plain or the packed formatVersion 2 whose frames[0] names the fields of the
// arrays that follow), leapjs' hands.json (a bare list of frames, an older protocol), and
// lfd's own JSON lines (a header line {"format": "lfd-leap-recording", "version": 1}, then one
// frame per line). Reading is strict: a broken frame is an InputError naming the file and the
// frame's index (or line), and so is a timestamp that is not after the frame before it.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "lfd/interact/leap_frame.h"

namespace lfd {

struct LeapRecording {
  std::string format;  // "leapjs-playback", "leapjs-playback-packed", "frame-list", "lfd-leap-recording"
  nlohmann::json metadata = nlohmann::json::object();
  std::vector<LeapFrame> frames;
};

// At most 512 MB of file (checked before and while reading; a special file such as /dev/zero
// or a FIFO is refused) and 10 M frames.
LeapRecording ReadLeapRecording(const std::filesystem::path& file);
LeapRecording ParseLeapRecording(std::string_view text, const std::string& source);

// lfd's JSON lines, written to a temporary file and renamed into place.
void WriteLeapRecording(const std::filesystem::path& file, const std::vector<LeapFrame>& frames);

struct LeapRecordingInfo {
  int frames = 0;
  double duration_s = 0.0;        // last timestamp − first (a library caller's frames are taken in time order)
  double frame_rate = 0.0;        // (frames − 1) / duration
  int max_hands = 0, max_pointables = 0;
  std::vector<int> frames_with_hands;  // [k]: frames with k hands
  // How far the wrist turned, degrees, about the hand's own axes: its lateral axis (pitch), its
  // palm normal (yaw) and its direction (roll) — the first hand's frame-to-frame rotations
  // (hand_pose.h) in steps of at least 100 ms, summed in absolute value per axis while the hand
  // id stays the same; a step beyond 30° (a tracking glitch, thesis 8.2) is left out.
  Eigen::Vector3d wrist_turn_deg = Eigen::Vector3d::Zero();
  // frames, duration_s, frame_rate, max_hands, max_pointables, frames_with_hands,
  // wrist_turn_deg {pitch, yaw, roll}
  nlohmann::json ToJson() const;
};
LeapRecordingInfo DescribeLeapRecording(const LeapRecording& recording);

}  // namespace lfd
