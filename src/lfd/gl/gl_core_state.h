#pragma once
// The core-profile half of a stream's state (docs/gl.md "Shader programs"): what the program's
// buffers, vertex arrays, shaders, programs, uniforms and textures hold after each command,
// kept on the CPU by the program's own ids. The parser runs it (sizes only) to refuse a
// stream that uses an id it never made or reads past a buffer; the back end runs it (with the
// bytes) and uploads from it before each draw, once per module; the live stream writes it out
// as commands so one frame can travel alone.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lfd/gl/gl_stream.h"

namespace lfd {

// GL enums the core state knows.
namespace gl_enum {
inline constexpr uint32_t kArrayBuffer = 0x8892, kElementArrayBuffer = 0x8893;
inline constexpr uint32_t kVertexShader = 0x8B31, kFragmentShader = 0x8B30;
inline constexpr uint32_t kTexture2D = 0x0DE1, kTexture0 = 0x84C0;
inline constexpr uint32_t kByte = 0x1400, kUnsignedByte = 0x1401, kShort = 0x1402, kUnsignedShort = 0x1403, kInt = 0x1404,
                          kUnsignedInt = 0x1405, kFloat = 0x1406, kHalfFloat = 0x140B;
inline constexpr uint32_t kRed = 0x1903, kRg = 0x8227, kRgb = 0x1907, kRgba = 0x1908, kBgr = 0x80E0, kBgra = 0x80E1;
inline constexpr uint32_t kDepthTest = 0x0B71, kBlend = 0x0BE2, kCullFace = 0x0B44;
inline constexpr uint32_t kLess = 0x0201, kBack = 0x0405, kCcw = 0x0901, kOne = 1, kZero = 0;
}  // namespace gl_enum

struct CoreBuffer {
  size_t size = 0;
  std::shared_ptr<const std::string> bytes;  // null when sizes only are kept (the parser)
  uint64_t version = 0;                      // changes with every write
};

struct CoreAttribute {
  bool enabled = false;
  uint32_t buffer = 0, size = 4, type = gl_enum::kFloat, flags = 0, stride = 0, offset = 0, divisor = 0;
  size_t ElementBytes() const;  // size × the type's bytes
  size_t Stride() const { return stride ? stride : ElementBytes(); }
};

struct CoreVertexArray {
  std::array<CoreAttribute, 16> attributes;
  uint32_t element_buffer = 0;
};

struct CoreShader {
  uint32_t type = 0;
  std::string source;
};

struct CoreUniform {
  uint32_t type = 0, count = 0;
  std::string bytes;  // count × components × 4
};

struct CoreProgram {
  std::vector<uint32_t> shaders;  // attached
  // What the last link took: each stage's source, and the interface the program's driver reported.
  bool linked = false;
  uint64_t link_version = 0;
  std::vector<CoreShader> stages;
  std::map<std::string, uint32_t> attributes;   // name → location
  std::map<uint32_t, std::string> uniform_names;  // the driver's location → name ("m[2]" for array elements)
  std::map<uint32_t, CoreUniform> uniforms;     // by the driver's location
};

struct CoreTextureLevel {
  uint32_t internal_format = 0, width = 0, height = 0, format = 0, type = 0, alignment = 4;
  std::shared_ptr<const std::string> bytes;  // null: sizes only, or uninitialised (zeros)
};

struct CoreTexture {
  std::map<uint32_t, CoreTextureLevel> levels;
  std::map<uint32_t, uint32_t> parameters;  // pname → value
  bool mipmaps = false;
  uint64_t version = 0;
};

// A draw's needs, checked by CoreState::CheckDraw.
struct CoreDraw {
  uint32_t mode = 4, first = 0, count = 0, index_type = 0, offset = 0, instances = 1;
  bool indexed = false;
};

class CoreState {
 public:
  explicit CoreState(bool keep_bytes) : keep_bytes_(keep_bytes) { vertex_arrays[0]; }

  static bool Handles(GlOp op);  // the ops Apply takes (plus kEnable/kDisable's depth, blend and cull)
  // Applies one command; InputError prefixed with `where` when it names something that does
  // not exist, reads or writes past a buffer or image, or is not a call the back end can take.
  void Apply(const GlCommand& c, const std::string& where);
  // InputError when a draw would read past a buffer (indices are scanned when bytes are kept).
  void CheckDraw(const CoreDraw& d, const std::string& where) const;
  // Commands that rebuild this state (the live stream's snapshot).
  void Write(GlStreamWriter* out) const;

  std::map<uint32_t, CoreBuffer> buffers;
  std::map<uint32_t, CoreVertexArray> vertex_arrays;  // 0: the default one
  std::map<uint32_t, CoreShader> shaders;
  std::map<uint32_t, CoreProgram> programs;
  std::map<uint32_t, CoreTexture> textures;
  std::map<uint32_t, uint32_t> bound_buffers;  // target → id (the element buffer lives in the vertex array)
  uint32_t vertex_array = 0, program = 0, active_unit = 0, framebuffer = 0;
  std::array<uint32_t, 32> unit_textures{};  // GL_TEXTURE_2D bound on each unit
  bool depth_test = false, blend = false, cull = false, depth_mask = true;
  uint32_t depth_func = gl_enum::kLess, cull_face = gl_enum::kBack, front_face = gl_enum::kCcw;
  std::array<uint32_t, 4> blend_func{gl_enum::kOne, gl_enum::kZero, gl_enum::kOne, gl_enum::kZero};

 private:
  uint64_t Version() { return ++versions_; }
  bool keep_bytes_;
  uint64_t versions_ = 0;
};

size_t GlTypeBytes(uint32_t type);               // 0 for a type lfd does not take
int GlFormatComponents(uint32_t format);         // 0 for a format lfd does not take
int GlUniformComponents(uint32_t uniform_type);  // 0 for a type lfd does not take
bool GlUniformIsInteger(uint32_t uniform_type);
// Bytes of a width × height image of format/type whose rows are padded to `alignment`.
size_t GlImageBytes(uint32_t width, uint32_t height, uint32_t format, uint32_t type, uint32_t alignment);

}  // namespace lfd
