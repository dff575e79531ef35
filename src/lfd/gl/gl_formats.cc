// The sizes of GL's types, formats and uniform types: shared by the back end and
// liblfd_glwrap.so, on the standard library alone.
#include "lfd/gl/gl_core_state.h"

namespace lfd {
namespace e = gl_enum;

size_t GlTypeBytes(uint32_t type) {
  switch (type) {
    case e::kByte:
    case e::kUnsignedByte: return 1;
    case e::kShort:
    case e::kUnsignedShort:
    case e::kHalfFloat: return 2;
    case e::kInt:
    case e::kUnsignedInt:
    case e::kFloat: return 4;
    default: return 0;
  }
}

int GlFormatComponents(uint32_t format) {
  switch (format) {
    case e::kRed: return 1;
    case e::kRg: return 2;
    case e::kRgb:
    case e::kBgr: return 3;
    case e::kRgba:
    case e::kBgra: return 4;
    default: return 0;
  }
}

int GlUniformComponents(uint32_t t) {
  switch (t) {
    case e::kFloat:
    case e::kInt:
    case e::kUnsignedInt: return 1;
    case 0x8B50: case 0x8B53: return 2;  // vec2, ivec2
    case 0x8B51: case 0x8B54: return 3;
    case 0x8B52: case 0x8B55: return 4;
    case 0x8B5A: return 4;   // mat2
    case 0x8B5B: return 9;   // mat3
    case 0x8B5C: return 16;  // mat4
    default: return 0;
  }
}

bool GlUniformIsInteger(uint32_t t) { return t == e::kInt || t == e::kUnsignedInt || (t >= 0x8B53 && t <= 0x8B55); }

size_t GlImageBytes(uint32_t width, uint32_t height, uint32_t format, uint32_t type, uint32_t alignment) {
  const size_t row = static_cast<size_t>(width) * static_cast<size_t>(GlFormatComponents(format)) * GlTypeBytes(type);
  const size_t padded = (row + alignment - 1) / alignment * alignment;
  return height == 0 ? 0 : padded * (height - 1) + row;
}

}  // namespace lfd
