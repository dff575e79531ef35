#pragma once
// The OpenGL command stream (docs/gl.md): what liblfd_glwrap.so records of an unmodified
// program's frames, swap to swap, and what the back end replays once per module. Resources
// (display lists so far) are sent once, in the frame that defines them, and referred to by id
// afterwards, so a stream is read from its start.
//
// Binary, little-endian: an 8-byte header "LFDGL" 0 and the version (u16), then records of
// [u16 op][u16 0][u32 payload bytes][payload]. Each op's payload has a fixed size (GlOpInfo);
// reading is strict and bounded — an unknown op, a wrong size, a truncated record, a list used
// before it is defined or a Begin without End is an InputError naming the frame, the record's
// offset and the op.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace lfd {

inline constexpr uint16_t kGlStreamVersion = 1;
inline constexpr char kGlStreamMagic[6] = {'L', 'F', 'D', 'G', 'L', '\0'};

enum class GlOp : uint16_t {
  kFrameBegin = 1,  // u32 frame index
  kFrameEnd = 2,
  kViewport = 10,   // i32 x, y, width, height (their u32 bits)
  kClearColor = 11, // f64 r, g, b, a
  kClear = 12,      // u32 mask
  kDrawBuffer = 13, // u32 buffer
  kMatrixMode = 20, // u32 mode
  kLoadIdentity = 21,
  kLoadMatrix = 22,  // f64 × 16, column-major
  kMultMatrix = 23,  // f64 × 16
  kPushMatrix = 24,
  kPopMatrix = 25,
  kTranslate = 26,  // f64 x, y, z
  kRotate = 27,     // f64 angle (degrees), x, y, z
  kScale = 28,      // f64 x, y, z
  kFrustum = 29,    // f64 left, right, bottom, top, near, far
  kOrtho = 30,      // f64 × 6
  kEnable = 40,     // u32 cap
  kDisable = 41,    // u32 cap
  kShadeModel = 42, // u32 mode
  kLight = 43,      // u32 light, u32 pname, f64 × 4
  kMaterial = 44,   // u32 face, u32 pname, f64 × 4
  kBegin = 50,      // u32 primitive
  kEnd = 51,
  kVertex = 52,     // f64 x, y, z, w
  kNormal = 53,     // f64 x, y, z
  kColor = 54,      // f64 r, g, b, a
  kNewList = 60,    // u32 list, u32 mode
  kEndList = 61,
  kCallList = 62,   // u32 list
  kDeleteLists = 63,  // u32 first, u32 range
  kCentralDistance = 70,  // f64 distance (lfd_gl_ext.h; ≤ 0: back to the default)
  kUnsupported = 90,  // u32 name length (≤ 64), then the name's bytes: a call the wrapper forwarded but did not record
};

// The op's name ("glVertex", …) and payload: u32 arguments then f64 arguments; nullptr name
// for an unknown op.
struct GlOpInfo {
  const char* name;
  int u32s, f64s;
};
GlOpInfo InfoOf(GlOp op);

struct GlCommand {
  GlOp op = GlOp::kFrameEnd;
  std::array<uint32_t, 4> u{};
  std::array<double, 16> f{};
  std::string name;  // kUnsupported
};

struct GlFrame {
  uint32_t index = 0;
  std::vector<GlCommand> commands;  // between kFrameBegin and kFrameEnd, neither included
};

// Appends records; the wrapper's side. Never throws on well-formed calls.
class GlStreamWriter {
 public:
  GlStreamWriter();  // starts with the header
  void Add(GlOp op, std::initializer_list<uint32_t> u = {}, std::initializer_list<double> f = {});
  void AddUnsupported(std::string_view name);
  void AddCommand(const struct GlCommand& c);  // as parsed (the op's own arguments)
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  void Clear(bool with_header);  // drop what was written (e.g. after flushing it to a file)

 private:
  std::vector<uint8_t> bytes_;
};

struct GlStreamLimits {
  size_t max_bytes = size_t{1} << 30;
  size_t max_frames = 1 << 20;
  size_t max_commands_per_frame = size_t{1} << 24;
  uint32_t max_list_id = 1u << 24;
  int max_matrix_depth = 64;
};

// The whole stream, checked (see the header comment). `source` names it in errors.
std::vector<GlFrame> ParseGlStream(std::string_view bytes, const std::string& source, const GlStreamLimits& limits = {});
std::vector<GlFrame> ReadGlStream(const std::string& file, const GlStreamLimits& limits = {});

}  // namespace lfd
