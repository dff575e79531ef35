#include "lfd/interact/leap_recording.h"

#include <algorithm>

#include <fmt/format.h>

#include "lfd/interact/hand_pose.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/output_files.h"

namespace lfd {
namespace {

constexpr size_t kMaxFileBytes = size_t{512} << 20;
constexpr size_t kMaxFrames = 10'000'000;

// The packed format (leapjs-playback formatVersion 2): frames[0] is a header — a list whose
// elements are field names, or {name: [[keys]]} (a list of records), or {name: [keys]} (one
// record) — and every later frame is a list in the header's order.
nlohmann::json Unpack(const nlohmann::json& header, const nlohmann::json& packed, const std::string& where) {
  if (!packed.is_array() || packed.size() != header.size()) {
    ThrowInputError("{}: expected a list of {} values as the header names, got {}", where, header.size(),
                    packed.is_array() ? fmt::format("{} values", packed.size()) : std::string(packed.type_name()));
  }
  nlohmann::json out = nlohmann::json::object();
  for (size_t i = 0; i < header.size(); ++i) {
    const nlohmann::json& h = header[i];
    if (h.is_string()) {
      out[h.get<std::string>()] = packed[i];
      continue;
    }
    if (!h.is_object() || h.size() != 1) ThrowInputError("{}: header entry {} is neither a name nor {{name: keys}}", where, i);
    const std::string name = h.begin().key();
    const nlohmann::json& keys = h.begin().value();
    auto record = [&](const nlohmann::json& ks, const nlohmann::json& values) {
      if (!ks.is_array() || !values.is_array() || ks.size() != values.size()) {
        ThrowInputError("{}: {}: a record of {} values expected", where, name, ks.is_array() ? ks.size() : 0);
      }
      nlohmann::json r = nlohmann::json::object();
      for (size_t k = 0; k < ks.size(); ++k) {
        if (!ks[k].is_string()) ThrowInputError("{}: {}: header keys must be names", where, name);
        r[ks[k].get<std::string>()] = values[k];
      }
      return r;
    };
    if (keys.is_array() && keys.size() == 1 && keys[0].is_array()) {  // a list of records
      if (!packed[i].is_array()) ThrowInputError("{}: {}: expected a list of records", where, name);
      nlohmann::json list = nlohmann::json::array();
      for (const nlohmann::json& values : packed[i]) list.push_back(record(keys[0], values));
      out[name] = list;
    } else {
      out[name] = record(keys, packed[i]);
    }
  }
  return out;
}

// A recording's frames in time order: each frame's timestamp after the one before (a negative
// one is refused by LeapFrameFromJson). One that went back, or a negative first one, made the
// duration and rate nonsense ("12630.02 s, 0.0 frames/s", "50000 frames/s") and a replay's
// pacing with them.
void RequireAfterPrevious(const std::vector<LeapFrame>& frames, const std::string& where) {
  if (frames.size() < 2) return;
  const int64_t previous = frames[frames.size() - 2].timestamp_us, t = frames.back().timestamp_us;
  if (t <= previous) {
    ThrowInputError("{}: timestamp {} µs is not after the previous frame's {} µs; expected timestamps that increase", where,
                    t, previous);
  }
}

}  // namespace

LeapRecording ParseLeapRecording(std::string_view text, const std::string& source) {
  LFD_REQUIRE(text.size() <= kMaxFileBytes, "{}: {} bytes, more than the 512 MB a recording may have", source, text.size());
  LeapRecording r;
  // lfd's JSON lines: the header on the first line.
  const size_t eol = text.find('\n');
  if (text.substr(0, eol).find("\"lfd-leap-recording\"") != std::string_view::npos) {
    nlohmann::json header;
    try {
      header = nlohmann::json::parse(text.substr(0, eol));
    } catch (const nlohmann::json::exception&) {
      ThrowInputError("{}: line 1: not JSON", source);
    }
    if (!header.is_object() || header.value("format", "") != "lfd-leap-recording" || header.value("version", 0) != 1) {
      ThrowInputError("{}: line 1: expected {{\"format\": \"lfd-leap-recording\", \"version\": 1}}", source);
    }
    r.format = "lfd-leap-recording";
    r.metadata = header;
    int line_no = 1;
    for (size_t at = eol == std::string_view::npos ? text.size() : eol + 1; at < text.size();) {
      const size_t end = std::min(text.find('\n', at), text.size());
      const std::string_view line = text.substr(at, end - at);
      at = end + 1;
      ++line_no;
      if (line.empty()) continue;
      LFD_REQUIRE(r.frames.size() < kMaxFrames, "{}: more than {} frames", source, kMaxFrames);
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const nlohmann::json::exception&) {
        ThrowInputError("{}: line {}: not JSON; expected one frame object per line", source, line_no);
      }
      const std::string where = fmt::format("{} line {}", source, line_no);
      r.frames.push_back(LeapFrameFromJson(j, where));
      RequireAfterPrevious(r.frames, where);
    }
    return r;
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError("{}: not JSON: {}", source, e.what());
  }
  const nlohmann::json* frames = nullptr;
  if (j.is_array()) {
    r.format = "frame-list";
    frames = &j;
  } else if (j.is_object() && j.contains("frames") && j["frames"].is_array()) {
    frames = &j["frames"];
    if (j.contains("metadata")) {
      if (!j["metadata"].is_object()) ThrowInputError("{}: metadata: expected an object", source);
      r.metadata = j["metadata"];
    }
    const bool packed = r.metadata.contains("formatVersion") && r.metadata["formatVersion"].is_number() &&
                        r.metadata["formatVersion"].get<double>() >= 2;
    r.format = packed ? "leapjs-playback-packed" : "leapjs-playback";
  } else {
    ThrowInputError("{}: expected a leapjs-playback recording ({{\"metadata\", \"frames\"}}), a list of frames, or an lfd "
                    "recording", source);
  }
  LFD_REQUIRE(frames->size() <= kMaxFrames, "{}: {} frames, more than {}", source, frames->size(), kMaxFrames);
  if (r.format == "leapjs-playback-packed") {
    LFD_REQUIRE(!frames->empty() && (*frames)[0].is_array(), "{}: frames[0]: expected the packed format's header list", source);
    const nlohmann::json& header = (*frames)[0];
    for (size_t i = 1; i < frames->size(); ++i) {
      const std::string where = fmt::format("{} frame {}", source, i);
      r.frames.push_back(LeapFrameFromJson(Unpack(header, (*frames)[i], where), where));
      RequireAfterPrevious(r.frames, where);
    }
  } else {
    for (size_t i = 0; i < frames->size(); ++i) {
      const std::string where = fmt::format("{} frame {}", source, i);
      r.frames.push_back(LeapFrameFromJson((*frames)[i], where));
      RequireAfterPrevious(r.frames, where);
    }
  }
  return r;
}

LeapRecording ReadLeapRecording(const std::filesystem::path& file) {
  // Checked by its size before reading and again while reading (a recording still being
  // written grows); special files (/dev/zero, a FIFO) are refused.
  return ParseLeapRecording(ReadTextFile(file, FileSizeBound{kMaxFileBytes, "a Leap recording"}), file.string());
}

void WriteLeapRecording(const std::filesystem::path& file, const std::vector<LeapFrame>& frames) {
  std::string text = nlohmann::json{{"format", "lfd-leap-recording"}, {"version", 1}}.dump() + "\n";
  for (const LeapFrame& f : frames) text += f.ToJson().dump() + "\n";
  WriteFileAtomic(file, text);
}

nlohmann::json LeapRecordingInfo::ToJson() const {
  return {{"frames", frames},
          {"duration_s", duration_s},
          {"frame_rate", frame_rate},
          {"max_hands", max_hands},
          {"max_pointables", max_pointables},
          {"frames_with_hands", frames_with_hands},
          {"wrist_turn_deg", {{"pitch", wrist_turn_deg.x()}, {"yaw", wrist_turn_deg.y()}, {"roll", wrist_turn_deg.z()}}}};
}

LeapRecordingInfo DescribeLeapRecording(const LeapRecording& r) {
  LeapRecordingInfo info;
  info.frames = static_cast<int>(r.frames.size());
  for (const LeapFrame& f : r.frames) {
    const int hands = static_cast<int>(f.hands.size());
    info.max_hands = std::max(info.max_hands, hands);
    info.max_pointables = std::max(info.max_pointables, static_cast<int>(f.pointables.size()));
    if (static_cast<int>(info.frames_with_hands.size()) <= hands) info.frames_with_hands.resize(static_cast<size_t>(hands) + 1, 0);
    ++info.frames_with_hands[static_cast<size_t>(hands)];
  }
  // Steps of at least 100 ms: frame-to-frame steps would sum the tracker's jitter (a third of
  // a degree a frame at 110 frames/s is 200° over six seconds).
  const LeapHand* previous = nullptr;
  int64_t previous_t = 0;
  for (const LeapFrame& f : r.frames) {
    const LeapHand* h = f.hands.empty() ? nullptr : &f.hands[0];
    if (h && previous && h->id == previous->id && f.timestamp_us - previous_t < 100'000) continue;
    if (h && previous && h->id == previous->id) {
      const Eigen::Matrix3d b = HandBasis(*previous);
      // In the hand's own axes: about the lateral axis (pitch), the palm normal (yaw), the
      // direction (roll) — the wrist's own rotations, whichever way the hand points.
      const Eigen::Vector3d w = b.transpose() * RotationBetween(b, HandBasis(*h));
      if (w.allFinite() && w.norm() < 30.0 * 3.14159265358979323846 / 180.0) {
        info.wrist_turn_deg += Eigen::Vector3d(std::fabs(w.z()), std::fabs(w.y()), std::fabs(w.x()));
      }
    }
    previous = h;
    previous_t = f.timestamp_us;
  }
  info.wrist_turn_deg *= 180.0 / 3.14159265358979323846;
  if (r.frames.size() >= 2) {  // in time order, as the parser requires
    info.duration_s = static_cast<double>(r.frames.back().timestamp_us - r.frames.front().timestamp_us) * 1e-6;
    if (info.duration_s > 0) info.frame_rate = static_cast<double>(r.frames.size() - 1) / info.duration_s;
  }
  return info;
}

}  // namespace lfd
