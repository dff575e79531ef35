#pragma once
// The front end's frame message (thesis 4.5.1: "the several captured multiview images are
// packed into a single multiview frame" with the retargeting function as metadata): what a
// render node needs for one frame, in one self-checking blob. ZeroMQ carries it; this file
// only writes and reads it. Every read is bounded and checked: a malformed, truncated,
// oversized, wrong-version or wrong-checksum message is an InputError naming what was wrong
// (docs/cluster.md), never a crash — nodes log it and keep running.
//
// Wire format (little-endian):
//   "LFDF"  u16 version  u64 frame_id  i64 capture_time_ns
//   u16 n + stream name (e.g. "display", "node/3")
//   u32 n + layout JSON (what the parts are: cameras, packing; may be empty)
//   u32 n + retargeting function JSON (display/depth_retarget.h; empty: none)
//   u16 parts, each: u16 camera  u8 codec  u32 n + bytes
//   u32 CRC-32 (zlib) of everything before it

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lfd {

enum class FrameCodec : uint8_t { kRaw = 0, kJpeg = 1, kPng = 2, kH264 = 3 };
const char* FrameCodecName(FrameCodec codec);

struct FramePart {
  uint16_t camera = 0;  // index in the rig (or the packed stream's index)
  FrameCodec codec = FrameCodec::kJpeg;
  std::string bytes;
};

struct FrameMessage {
  static constexpr uint16_t kVersion = 1;
  uint64_t frame_id = 0;
  int64_t capture_time_ns = 0;  // steady clock of the front end at capture
  std::string stream = "display";
  std::string layout_json;
  std::string retarget_json;  // empty: no retargeting
  std::vector<FramePart> parts;
};

// Bounds a reader enforces before it allocates anything.
struct FrameMessageLimits {
  size_t max_message_bytes = size_t{512} << 20;  // 512 MB: 18 raw 1080p cameras fit twice over
  size_t max_parts = 1024;
  size_t max_json_bytes = size_t{1} << 20;
  size_t max_stream_name = 64;
};

std::string EncodeFrameMessage(const FrameMessage& message);
// The CRC-32 (zlib) a message's last four bytes hold, of the bytes before them.
uint32_t FrameMessageChecksum(std::string_view bytes_before_checksum);
// InputError "frame message: …" naming the field, the frame id once it is known, and what
// was expected.
FrameMessage DecodeFrameMessage(std::string_view bytes, const FrameMessageLimits& limits = {});

}  // namespace lfd
