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
    case GlOp::kUnsupported: return {"unsupported call", 0, 0};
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
  if (c.op == GlOp::kUnsupported) return AddUnsupported(c.name);
  const GlOpInfo info = InfoOf(c.op);
  PutU16(bytes_, static_cast<uint16_t>(c.op));
  PutU16(bytes_, 0);
  PutU32(bytes_, static_cast<uint32_t>(4 * info.u32s + 8 * info.f64s));
  for (int i = 0; i < info.u32s; ++i) PutU32(bytes_, c.u[static_cast<size_t>(i)]);
  for (int i = 0; i < info.f64s; ++i) PutF64(bytes_, c.f[static_cast<size_t>(i)]);
}

void GlStreamWriter::AddUnsupported(std::string_view name) {
  const size_t n = std::min<size_t>(name.size(), 64);
  PutU16(bytes_, static_cast<uint16_t>(GlOp::kUnsupported));
  PutU16(bytes_, 0);
  PutU32(bytes_, static_cast<uint32_t>(4 + n));
  PutU32(bytes_, static_cast<uint32_t>(n));
  for (size_t i = 0; i < n; ++i) bytes_.push_back(static_cast<uint8_t>(name[i]));
}

}  // namespace lfd
