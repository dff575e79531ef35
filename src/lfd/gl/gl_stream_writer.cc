// The stream's writer and op table: the part liblfd_glwrap.so carries, on the standard library alone.
#include <algorithm>
#include <cstring>

#include "lfd/gl/gl_stream.h"

namespace lfd {
namespace {

void PutU16(std::vector<uint8_t>& b, uint16_t v) {
  b.push_back(static_cast<uint8_t>(v));
  b.push_back(static_cast<uint8_t>(v >> 8));
}
void PutU32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
}
void PutF64(std::vector<uint8_t>& b, double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, 8);
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<uint8_t>(bits >> (8 * i)));
}
}  // namespace

GlOpInfo InfoOf(GlOp op) {
  switch (op) {
    case GlOp::kFrameBegin: return {"frame begin", 1, 0};
    case GlOp::kFrameEnd: return {"frame end", 0, 0};
    case GlOp::kViewport: return {"glViewport", 4, 0};
    case GlOp::kClearColor: return {"glClearColor", 0, 4};
    case GlOp::kClear: return {"glClear", 1, 0};
    case GlOp::kDrawBuffer: return {"glDrawBuffer", 1, 0};
    case GlOp::kMatrixMode: return {"glMatrixMode", 1, 0};
    case GlOp::kLoadIdentity: return {"glLoadIdentity", 0, 0};
    case GlOp::kLoadMatrix: return {"glLoadMatrix", 0, 16};
    case GlOp::kMultMatrix: return {"glMultMatrix", 0, 16};
    case GlOp::kPushMatrix: return {"glPushMatrix", 0, 0};
    case GlOp::kPopMatrix: return {"glPopMatrix", 0, 0};
    case GlOp::kTranslate: return {"glTranslate", 0, 3};
    case GlOp::kRotate: return {"glRotate", 0, 4};
    case GlOp::kScale: return {"glScale", 0, 3};
    case GlOp::kFrustum: return {"glFrustum", 0, 6};
    case GlOp::kOrtho: return {"glOrtho", 0, 6};
    case GlOp::kEnable: return {"glEnable", 1, 0};
    case GlOp::kDisable: return {"glDisable", 1, 0};
    case GlOp::kShadeModel: return {"glShadeModel", 1, 0};
    case GlOp::kLight: return {"glLight", 2, 4};
    case GlOp::kMaterial: return {"glMaterial", 2, 4};
    case GlOp::kBegin: return {"glBegin", 1, 0};
    case GlOp::kEnd: return {"glEnd", 0, 0};
    case GlOp::kVertex: return {"glVertex", 0, 4};
    case GlOp::kNormal: return {"glNormal", 0, 3};
    case GlOp::kColor: return {"glColor", 0, 4};
    case GlOp::kNewList: return {"glNewList", 2, 0};
    case GlOp::kEndList: return {"glEndList", 0, 0};
    case GlOp::kCallList: return {"glCallList", 1, 0};
    case GlOp::kDeleteLists: return {"glDeleteLists", 2, 0};
    case GlOp::kCentralDistance: return {"glLfdCentralDistanceLFD", 0, 1};
    case GlOp::kUnsupported: return {"unsupported call", 0, 0, true};
    case GlOp::kBindBuffer: return {"glBindBuffer", 2, 0};
    case GlOp::kBufferData: return {"glBufferData", 3, 0, true};
    case GlOp::kBufferSubData: return {"glBufferSubData", 2, 0, true};
    case GlOp::kDeleteBuffer: return {"glDeleteBuffers", 1, 0};
    case GlOp::kBindVertexArray: return {"glBindVertexArray", 1, 0};
    case GlOp::kDeleteVertexArray: return {"glDeleteVertexArrays", 1, 0};
    case GlOp::kVertexAttribPointer: return {"glVertexAttribPointer", 6, 0};
    case GlOp::kEnableVertexAttribArray: return {"glEnableVertexAttribArray", 1, 0};
    case GlOp::kDisableVertexAttribArray: return {"glDisableVertexAttribArray", 1, 0};
    case GlOp::kVertexAttribDivisor: return {"glVertexAttribDivisor", 2, 0};
    case GlOp::kCreateShader: return {"glCreateShader", 2, 0};
    case GlOp::kShaderSource: return {"glShaderSource", 1, 0, true};
    case GlOp::kDeleteShader: return {"glDeleteShader", 1, 0};
    case GlOp::kCreateProgram: return {"glCreateProgram", 1, 0};
    case GlOp::kAttachShader: return {"glAttachShader", 2, 0};
    case GlOp::kLinkProgram: return {"glLinkProgram", 2, 0, true};
    case GlOp::kUseProgram: return {"glUseProgram", 1, 0};
    case GlOp::kDeleteProgram: return {"glDeleteProgram", 1, 0};
    case GlOp::kUniform: return {"glUniform", 3, 0, true};
    case GlOp::kActiveTexture: return {"glActiveTexture", 1, 0};
    case GlOp::kBindTexture: return {"glBindTexture", 2, 0};
    case GlOp::kTexImage2D: return {"glTexImage2D", 8, 0, true};
    case GlOp::kTexSubImage2D: return {"glTexSubImage2D", 9, 0, true};
    case GlOp::kTexParameter: return {"glTexParameter", 3, 0};
    case GlOp::kGenerateMipmap: return {"glGenerateMipmap", 1, 0};
    case GlOp::kDeleteTexture: return {"glDeleteTextures", 1, 0};
    case GlOp::kDrawArrays: return {"glDrawArrays", 4, 0};
    case GlOp::kDrawElements: return {"glDrawElements", 5, 0};
    case GlOp::kDepthFunc: return {"glDepthFunc", 1, 0};
    case GlOp::kDepthMask: return {"glDepthMask", 1, 0};
    case GlOp::kBlendFunc: return {"glBlendFunc", 4, 0};
    case GlOp::kCullFace: return {"glCullFace", 1, 0};
    case GlOp::kFrontFace: return {"glFrontFace", 1, 0};
    case GlOp::kBindFramebuffer: return {"glBindFramebuffer", 2, 0};
  }
  return {nullptr, 0, 0};
}

GlStreamWriter::GlStreamWriter() { Clear(true); }

void GlStreamWriter::Clear(bool with_header) {
  bytes_.clear();
  if (!with_header) return;
  for (const char c : kGlStreamMagic) bytes_.push_back(static_cast<uint8_t>(c));
  PutU16(bytes_, kGlStreamVersion);
}

void GlStreamWriter::Add(GlOp op, std::initializer_list<uint32_t> u, std::initializer_list<double> f) {
  const GlOpInfo info = InfoOf(op);
  PutU16(bytes_, static_cast<uint16_t>(op));
  PutU16(bytes_, 0);
  PutU32(bytes_, static_cast<uint32_t>(4 * info.u32s + 8 * info.f64s));
  // Missing arguments are written as zeros so a record always has its op's size.
  auto ui = u.begin();
  for (int i = 0; i < info.u32s; ++i) PutU32(bytes_, ui != u.end() ? *ui++ : 0u);
  auto fi = f.begin();
  for (int i = 0; i < info.f64s; ++i) PutF64(bytes_, fi != f.end() ? *fi++ : 0.0);
}

void GlStreamWriter::AddCommand(const GlCommand& c) {
  if (c.op == GlOp::kUnsupported) return AddUnsupported(c.data);
  const GlOpInfo info = InfoOf(c.op);
  const size_t blob = info.blob ? 4 + c.data.size() : 0;
  PutU16(bytes_, static_cast<uint16_t>(c.op));
  PutU16(bytes_, 0);
  PutU32(bytes_, static_cast<uint32_t>(4 * info.u32s + 8 * info.f64s + blob));
  for (int i = 0; i < info.u32s; ++i) PutU32(bytes_, c.u[static_cast<size_t>(i)]);
  for (int i = 0; i < info.f64s; ++i) PutF64(bytes_, c.f[static_cast<size_t>(i)]);
  if (info.blob) {
    PutU32(bytes_, static_cast<uint32_t>(c.data.size()));
    bytes_.insert(bytes_.end(), c.data.begin(), c.data.end());
  }
}

void GlStreamWriter::AddBlob(GlOp op, std::initializer_list<uint32_t> u, const void* data, size_t bytes) {
  const GlOpInfo info = InfoOf(op);
  PutU16(bytes_, static_cast<uint16_t>(op));
  PutU16(bytes_, 0);
  PutU32(bytes_, static_cast<uint32_t>(4 * info.u32s + 4 + bytes));
  auto ui = u.begin();
  for (int i = 0; i < info.u32s; ++i) PutU32(bytes_, ui != u.end() ? *ui++ : 0u);
  PutU32(bytes_, static_cast<uint32_t>(bytes));
  const auto* p = static_cast<const uint8_t*>(data);
  if (bytes > 0) bytes_.insert(bytes_.end(), p, p + bytes);
}

void GlStreamWriter::AddUnsupported(std::string_view name) {
  AddBlob(GlOp::kUnsupported, {}, name.data(), std::min<size_t>(name.size(), 64));
}

}  // namespace lfd
