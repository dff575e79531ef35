#include "lfd/gl/gl_stream.h"

#include <cmath>
#include <cstring>
#include <optional>
#include <map>
#include <set>

#include <fmt/format.h>

#include "lfd/gl/gl_core_state.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"

namespace lfd {
namespace {

uint16_t GetU16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
uint32_t GetU32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) | (static_cast<uint32_t>(p[2]) << 16) |
         (static_cast<uint32_t>(p[3]) << 24);
}
double GetF64(const uint8_t* p) {
  uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) bits |= static_cast<uint64_t>(p[i]) << (8 * i);
  double v;
  std::memcpy(&v, &bits, 8);
  return v;
}

}  // namespace

std::vector<GlFrame> ParseGlStream(std::string_view bytes, const std::string& source, const GlStreamLimits& limits) {
  LFD_REQUIRE(bytes.size() <= limits.max_bytes, "{}: {} bytes, more than the {} a stream may have", source, bytes.size(), limits.max_bytes);
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  LFD_REQUIRE(bytes.size() >= 8 && std::memcmp(data, kGlStreamMagic, 6) == 0,
              "{}: not an lfd OpenGL stream (expected the header \"LFDGL\\0\" and a version)", source);
  const uint16_t version = GetU16(data + 6);
  LFD_REQUIRE(version == kGlStreamVersion, "{}: stream version {}; this lfd reads version {}", source, version, kGlStreamVersion);
  std::vector<GlFrame> frames;
  std::set<uint32_t> lists;            // defined display lists
  CoreState core(/*keep_bytes=*/false);  // the core profile's ids and sizes
  std::optional<uint32_t> compiling;   // the list being defined
  bool in_frame = false, in_begin = false;
  int depth[3] = {0, 0, 0};  // modelview, projection, texture stacks (pushes beyond the first)
  uint32_t matrix_mode = 0x1700;  // GL_MODELVIEW
  size_t pos = 8;
  while (pos < bytes.size()) {
    const size_t at = pos;
    const std::string where =
        fmt::format("{}: frame {}, record at byte {}", source, in_frame ? std::to_string(frames.back().index) : "(between frames)", at);
    LFD_REQUIRE(bytes.size() - pos >= 8, "{}: truncated record header ({} bytes left, expected 8)", where, bytes.size() - pos);
    const auto op = static_cast<GlOp>(GetU16(data + pos));
    const uint32_t length = GetU32(data + pos + 4);
    const GlOpInfo info = InfoOf(op);
    LFD_REQUIRE(info.name, "{}: unknown op {}", where, static_cast<int>(op));
    LFD_REQUIRE(GetU16(data + pos + 2) == 0, "{}: {}: reserved field not 0", where, info.name);
    pos += 8;
    LFD_REQUIRE(length <= bytes.size() - pos, "{}: {}: truncated ({} payload bytes announced, {} left)", where, info.name, length,
                bytes.size() - pos);
    GlCommand c;
    c.op = op;
    const uint32_t fixed = static_cast<uint32_t>(4 * info.u32s + 8 * info.f64s);
    if (info.blob) {
      LFD_REQUIRE(length >= fixed + 4, "{}: {}: payload of {} bytes; expected {} and a blob's length", where, info.name, length, fixed);
      const uint32_t n = GetU32(data + pos + fixed);
      LFD_REQUIRE(length == fixed + 4 + n, "{}: {}: a blob of {} bytes in a {}-byte payload; expected it to fill the payload", where,
                  info.name, n, length);
      LFD_REQUIRE(n <= limits.max_blob_bytes, "{}: {}: a blob of {} bytes, more than the {} one call may carry", where, info.name, n,
                  limits.max_blob_bytes);
      LFD_REQUIRE(op != GlOp::kUnsupported || n <= 64, "{}: {}: a name of {} bytes; expected ≤ 64", where, info.name, n);
      c.data.assign(bytes.substr(pos + fixed + 4, n));
    } else {
      LFD_REQUIRE(length == fixed, "{}: {}: payload of {} bytes; expected {}", where, info.name, length, fixed);
    }
    for (int i = 0; i < info.u32s; ++i) c.u[static_cast<size_t>(i)] = GetU32(data + pos + 4 * i);
    for (int i = 0; i < info.f64s; ++i) c.f[static_cast<size_t>(i)] = GetF64(data + pos + 4 * info.u32s + 8 * i);
    for (int i = 0; i < info.f64s; ++i) {
      LFD_REQUIRE(std::isfinite(c.f[static_cast<size_t>(i)]), "{}: {}: argument {} is not finite", where, info.name, info.u32s + i + 1);
    }
    pos += length;
    // The frame structure and the resources.
    if (op == GlOp::kFrameBegin) {
      LFD_REQUIRE(!in_frame, "{}: a frame begins inside frame {}", where, frames.empty() ? 0 : frames.back().index);
      LFD_REQUIRE(frames.size() < limits.max_frames, "{}: more than {} frames", where, limits.max_frames);
      frames.push_back({c.u[0], {}});
      in_frame = true;
      continue;
    }
    LFD_REQUIRE(in_frame, "{}: {} outside a frame", where, info.name);
    if (op == GlOp::kFrameEnd) {
      LFD_REQUIRE(!in_begin && !compiling, "{}: the frame ends inside {}", where, in_begin ? "glBegin" : "glNewList");
      in_frame = false;
      continue;
    }
    switch (op) {
      case GlOp::kBegin:
        LFD_REQUIRE(!in_begin, "{}: glBegin inside glBegin", where);
        in_begin = true;
        break;
      case GlOp::kEnd:
        LFD_REQUIRE(in_begin, "{}: glEnd without glBegin", where);
        in_begin = false;
        break;
      case GlOp::kNewList:
        LFD_REQUIRE(!compiling && !in_begin, "{}: glNewList({}) inside another list or glBegin", where, c.u[0]);
        LFD_REQUIRE(c.u[0] >= 1 && c.u[0] <= limits.max_list_id, "{}: glNewList: list id {} is not within 1…{}", where, c.u[0],
                    limits.max_list_id);
        compiling = c.u[0];
        break;
      case GlOp::kEndList:
        LFD_REQUIRE(compiling, "{}: glEndList without glNewList", where);
        lists.insert(*compiling);
        compiling.reset();
        break;
      case GlOp::kCallList:
        // Inside a list being compiled the call is resolved when that list runs (GL's rule).
        LFD_REQUIRE(compiling || lists.count(c.u[0]), "{}: glCallList({}): list {} was never defined in this stream", where, c.u[0],
                    c.u[0]);
        break;
      case GlOp::kCentralDistance:
        LFD_REQUIRE(c.f[0] < 1e12, "{}: glLfdCentralDistanceLFD({}): expected a distance below 1e12 (≤ 0: the default)", where, c.f[0]);
        break;
      case GlOp::kDeleteLists:
        for (uint32_t k = 0; k < c.u[1] && k < limits.max_list_id; ++k) lists.erase(c.u[0] + k);
        break;
      case GlOp::kMatrixMode:
        LFD_REQUIRE(c.u[0] >= 0x1700 && c.u[0] <= 0x1702, "{}: glMatrixMode({:#x}): expected GL_MODELVIEW, GL_PROJECTION or GL_TEXTURE",
                    where, c.u[0]);
        matrix_mode = c.u[0];
        break;
      case GlOp::kPushMatrix:
        if (!compiling) {
          int& d = depth[matrix_mode - 0x1700];
          LFD_REQUIRE(++d < limits.max_matrix_depth, "{}: glPushMatrix beyond a depth of {}", where, limits.max_matrix_depth);
        }
        break;
      case GlOp::kPopMatrix:
        if (!compiling) {
          int& d = depth[matrix_mode - 0x1700];
          LFD_REQUIRE(d > 0, "{}: glPopMatrix of an empty stack", where);
          --d;
        }
        break;
      default:
        if (CoreState::Handles(op)) core.Apply(c, where);
        break;
    }
    LFD_REQUIRE(frames.back().commands.size() < limits.max_commands_per_frame, "{}: more than {} commands in a frame", where,
                limits.max_commands_per_frame);
    frames.back().commands.push_back(std::move(c));
  }
  LFD_REQUIRE(!in_frame, "{}: the stream ends inside frame {} (truncated?)", source, frames.empty() ? 0 : frames.back().index);
  return frames;
}

std::vector<GlFrame> ReadGlStream(const std::string& file, const GlStreamLimits& limits) {
  // The stream's own bound, checked before reading and while reading (a stream still being
  // recorded grows); special files are refused.
  return ParseGlStream(ReadTextFile(file, FileSizeBound{limits.max_bytes, "an OpenGL stream"}), file, limits);
}

}  // namespace lfd
