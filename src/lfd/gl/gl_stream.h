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
  // Core profile (docs/gl.md "Shader programs"). Ids are the program's own names; "blob" is a
  // u32 byte count and that many bytes, filling the rest of the payload.
  kBindBuffer = 100,           // u32 target, id
  kBufferData = 101,           // u32 target, usage, size; blob: empty (uninitialised) or `size` bytes
  kBufferSubData = 102,        // u32 target, offset; blob
  kDeleteBuffer = 103,         // u32 id
  kBindVertexArray = 104,      // u32 id
  kDeleteVertexArray = 105,    // u32 id
  kVertexAttribPointer = 106,  // u32 index, size, type, flags (1 normalised, 2 integer), stride, offset
  kEnableVertexAttribArray = 107,   // u32 index
  kDisableVertexAttribArray = 108,  // u32 index
  kVertexAttribDivisor = 109,  // u32 index, divisor
  kCreateShader = 110,         // u32 id, type
  kShaderSource = 111,         // u32 id; blob: the source, its strings joined
  kDeleteShader = 112,         // u32 id
  kCreateProgram = 113,        // u32 id
  kAttachShader = 114,         // u32 program, shader
  kLinkProgram = 115,          // u32 program, linked (0/1); blob: its interface, "attribute|uniform NAME LOCATION" lines
  kUseProgram = 116,           // u32 program (0: none)
  kDeleteProgram = 117,        // u32 id
  kUniform = 118,              // u32 location, type (GL_FLOAT_VEC3, …), count; blob: count × components × 4 bytes (matrices column-major)
  kActiveTexture = 120,        // u32 unit (GL_TEXTURE0 + i)
  kBindTexture = 121,          // u32 target, id
  kTexImage2D = 122,           // u32 target, level, internal format, width, height, format, type, unpack alignment; blob: empty or the pixels
  kTexSubImage2D = 123,        // u32 target, level, x, y, width, height, format, type, unpack alignment; blob: the pixels
  kTexParameter = 124,         // u32 target, pname, value
  kGenerateMipmap = 125,       // u32 target
  kDeleteTexture = 126,        // u32 id
  kDrawArrays = 130,           // u32 mode, first, count, instances
  kDrawElements = 131,         // u32 mode, count, index type, offset, instances
  kDepthFunc = 140,            // u32 func
  kDepthMask = 141,            // u32 flag
  kBlendFunc = 142,            // u32 source RGB, destination RGB, source alpha, destination alpha
  kCullFace = 143,             // u32 mode
  kFrontFace = 144,            // u32 mode
  kBindFramebuffer = 145,      // u32 target, id (draws into a framebuffer of the program's own are not shown)
};

// The op's name ("glVertex", …) and payload: u32 arguments then f64 arguments, then a blob
// when `blob`; nullptr name for an unknown op.
struct GlOpInfo {
  const char* name;
  int u32s, f64s;
  bool blob = false;
};
GlOpInfo InfoOf(GlOp op);

struct GlCommand {
  GlOp op = GlOp::kFrameEnd;
  std::array<uint32_t, 10> u{};
  std::array<double, 16> f{};
  std::string data;  // the blob; kUnsupported: the call's name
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
  void AddBlob(GlOp op, std::initializer_list<uint32_t> u, const void* data, size_t bytes);  // an op with a blob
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
  size_t max_blob_bytes = size_t{1} << 28;  // one buffer's, texture's or shader's data
  uint32_t max_texture_size = 16384;
};

// The whole stream, checked (see the header comment). `source` names it in errors.
std::vector<GlFrame> ParseGlStream(std::string_view bytes, const std::string& source, const GlStreamLimits& limits = {});
// A stream file: at most limits.max_bytes (1 GB), checked before and while reading; a special
// file (/dev/zero, a FIFO) is refused.
std::vector<GlFrame> ReadGlStream(const std::string& file, const GlStreamLimits& limits = {});

}  // namespace lfd
