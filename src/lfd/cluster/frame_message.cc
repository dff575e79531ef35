#include "lfd/cluster/frame_message.h"

#include <cstring>

#include <zlib.h>

#include "lfd/util/error.h"

namespace lfd {
namespace {

constexpr char kMagic[4] = {'L', 'F', 'D', 'F'};

}  // namespace

uint32_t FrameMessageChecksum(std::string_view bytes) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed large messages in pieces.
  for (size_t at = 0; at < bytes.size();) {
    const size_t n = std::min<size_t>(bytes.size() - at, size_t{1} << 30);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(bytes.data() + at), static_cast<uInt>(n));
    at += n;
  }
  return static_cast<uint32_t>(crc);
}

namespace {

class Writer {
 public:
  template <typename T>
  void Put(T v) {
    char b[sizeof(T)];
    for (size_t i = 0; i < sizeof(T); ++i) b[i] = static_cast<char>((static_cast<uint64_t>(v) >> (8 * i)) & 0xff);
    out.append(b, sizeof(T));
  }
  template <typename Len>
  void PutBytes(std::string_view s, const char* what) {
    LFD_REQUIRE(s.size() <= static_cast<uint64_t>(static_cast<Len>(~Len{0})), "frame message: {} is {} bytes, too long",
                what, s.size());
    Put<Len>(static_cast<Len>(s.size()));
    out.append(s);
  }
  std::string out;
};

class Reader {
 public:
  Reader(std::string_view b, uint64_t frame) : bytes(b), frame_(frame) {}
  template <typename T>
  T Get(const char* what) {
    Need(sizeof(T), what);
    uint64_t v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(bytes[at + i])) << (8 * i);
    at += sizeof(T);
    return static_cast<T>(v);
  }
  template <typename Len>
  std::string GetBytes(const char* what, size_t limit) {
    const uint64_t n = Get<Len>(what);
    if (n > limit) Fail(what, fmt::format("declares {} bytes, more than the limit of {}", n, limit));
    Need(n, what);
    std::string s(bytes.substr(at, n));
    at += n;
    return s;
  }
  void Need(uint64_t n, const char* what) const {
    if (n > bytes.size() - at) {
      Fail(what, fmt::format("truncated: needs {} bytes at offset {}, the message has {} left", n, at, bytes.size() - at));
    }
  }
  [[noreturn]] void Fail(const char* what, const std::string& why) const {
    if (frame_ != kUnknown) ThrowInputError("frame message (frame {}): {}: {}", frame_, what, why);
    ThrowInputError("frame message: {}: {}", what, why);
  }
  void SetFrame(uint64_t f) { frame_ = f; }
  static constexpr uint64_t kUnknown = ~uint64_t{0};
  std::string_view bytes;
  size_t at = 0;

 private:
  uint64_t frame_;
};

}  // namespace

const char* FrameCodecName(FrameCodec codec) {
  switch (codec) {
    case FrameCodec::kRaw: return "raw";
    case FrameCodec::kJpeg: return "jpeg";
    case FrameCodec::kPng: return "png";
    case FrameCodec::kH264: return "h264";
  }
  return "?";
}

std::string EncodeFrameMessage(const FrameMessage& m) {
  LFD_REQUIRE(m.parts.size() <= 0xffff, "frame message: {} parts, at most 65535", m.parts.size());
  Writer w;
  w.out.append(kMagic, 4);
  w.Put<uint16_t>(FrameMessage::kVersion);
  w.Put<uint64_t>(m.frame_id);
  w.Put<int64_t>(m.capture_time_ns);
  w.PutBytes<uint16_t>(m.stream, "stream");
  w.PutBytes<uint32_t>(m.layout_json, "layout");
  w.PutBytes<uint32_t>(m.retarget_json, "retarget");
  w.Put<uint16_t>(static_cast<uint16_t>(m.parts.size()));
  for (const FramePart& p : m.parts) {
    w.Put<uint16_t>(p.camera);
    w.Put<uint8_t>(static_cast<uint8_t>(p.codec));
    w.PutBytes<uint32_t>(p.bytes, "part");
  }
  w.Put<uint32_t>(FrameMessageChecksum(w.out));
  return std::move(w.out);
}

FrameMessage DecodeFrameMessage(std::string_view bytes, const FrameMessageLimits& limits) {
  Reader r(bytes, Reader::kUnknown);
  if (bytes.size() > limits.max_message_bytes) {
    r.Fail("size", fmt::format("{} bytes, more than the limit of {}", bytes.size(), limits.max_message_bytes));
  }
  r.Need(4, "magic");
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) r.Fail("magic", "expected \"LFDF\" (not an lfd frame message)");
  r.at = 4;
  const uint16_t version = r.Get<uint16_t>("version");
  if (version != FrameMessage::kVersion) {
    r.Fail("version", fmt::format("{}, this reader reads version {}", version, FrameMessage::kVersion));
  }
  FrameMessage m;
  m.frame_id = r.Get<uint64_t>("frame_id");
  r.SetFrame(m.frame_id);
  m.capture_time_ns = r.Get<int64_t>("capture_time_ns");
  m.stream = r.GetBytes<uint16_t>("stream", limits.max_stream_name);
  m.layout_json = r.GetBytes<uint32_t>("layout", limits.max_json_bytes);
  m.retarget_json = r.GetBytes<uint32_t>("retarget", limits.max_json_bytes);
  const uint16_t parts = r.Get<uint16_t>("parts");
  if (parts > limits.max_parts) r.Fail("parts", fmt::format("{}, more than the limit of {}", parts, limits.max_parts));
  m.parts.resize(parts);
  for (uint16_t i = 0; i < parts; ++i) {
    FramePart& p = m.parts[i];
    p.camera = r.Get<uint16_t>("part camera");
    const uint8_t codec = r.Get<uint8_t>("part codec");
    if (codec > static_cast<uint8_t>(FrameCodec::kH264)) {
      r.Fail("part codec", fmt::format("{} in part {}, expected 0 (raw), 1 (jpeg), 2 (png) or 3 (h264)", codec, i));
    }
    p.codec = static_cast<FrameCodec>(codec);
    p.bytes = r.GetBytes<uint32_t>("part bytes", limits.max_message_bytes);
  }
  const size_t body = r.at;
  const uint32_t crc = r.Get<uint32_t>("checksum");
  if (r.at != bytes.size()) r.Fail("size", fmt::format("{} bytes after the checksum", bytes.size() - r.at));
  const uint32_t actual = FrameMessageChecksum(bytes.substr(0, body));
  if (crc != actual) r.Fail("checksum", fmt::format("CRC-32 {:08x} stored, {:08x} computed: corrupted", crc, actual));
  return m;
}

}  // namespace lfd
