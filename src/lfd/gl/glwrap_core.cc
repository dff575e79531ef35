// liblfd_glwrap.so's core-profile entry points (docs/gl.md "Shader programs"): buffers (and what
// a program writes through a mapped buffer, recorded when it unmaps it), vertex arrays, shaders
// and programs (with the interface the program's own driver gave them at link: attribute and
// uniform locations by name), uniforms, 2D textures, draws and the raster state. A form the
// back end cannot take — client-side arrays, a texture target other than GL_TEXTURE_2D, a pixel
// unpack buffer — is forwarded, not recorded, and said once by name.

#include <vector>

#include "lfd/gl/gl_core_state.h"
#include "lfd/gl/glwrap_internal.h"

using lfd::GlOp;
using lfd_glwrap::NoteUnsupported;
using lfd_glwrap::Real;
using lfd_glwrap::Record;
namespace e = lfd::gl_enum;

namespace {

GLint Query(GLenum pname) {
  static const auto get = Real<void (*)(GLenum, GLint*)>("glGetIntegerv");
  GLint v = 0;
  if (get) get(pname, &v);
  return v;
}

struct Mapping {
  GLintptr offset = 0;
  GLsizeiptr length = 0;
  void* pointer = nullptr;
};
std::mutex mappings_mutex;
std::map<GLenum, Mapping>& Mappings() {
  static std::map<GLenum, Mapping> m;
  return m;
}

bool Recording() { return lfd_glwrap::R().active; }

void RecordBlob(GlOp op, std::initializer_list<uint32_t> u, const void* data, size_t bytes) {
  Record([&](lfd::GlStreamWriter& s) { s.AddBlob(op, u, data, bytes); });
}

uint32_t U(GLint v) { return static_cast<uint32_t>(v); }

}  // namespace

// ---- buffers ----
LFD_EXPORT void glBindBuffer(GLenum target, GLuint buffer) {
  REAL(glBindBuffer);
  if (real) real(target, buffer);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kBindBuffer, {target, buffer}); });
}
LFD_EXPORT void glBufferData(GLenum target, GLsizeiptr size, const void* data, GLenum usage) {
  REAL(glBufferData);
  if (real) real(target, size, data, usage);
  if (size < 0 || size > (GLsizeiptr{1} << 28)) return NoteUnsupported("glBufferData of more than 2^28 bytes");
  RecordBlob(GlOp::kBufferData, {target, usage, static_cast<uint32_t>(size)}, data, data ? static_cast<size_t>(size) : 0);
}
LFD_EXPORT void glBufferSubData(GLenum target, GLintptr offset, GLsizeiptr size, const void* data) {
  REAL(glBufferSubData);
  if (real) real(target, offset, size, data);
  if (offset < 0 || size < 0 || size > (GLsizeiptr{1} << 28) || !data) return;
  RecordBlob(GlOp::kBufferSubData, {target, static_cast<uint32_t>(offset)}, data, static_cast<size_t>(size));
}
LFD_EXPORT void glDeleteBuffers(GLsizei n, const GLuint* buffers) {
  REAL(glDeleteBuffers);
  if (real) real(n, buffers);
  for (GLsizei i = 0; i < n && buffers; ++i) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDeleteBuffer, {buffers[i]}); });
}
LFD_EXPORT void* glMapBufferRange(GLenum target, GLintptr offset, GLsizeiptr length, GLbitfield access) {
  REAL(glMapBufferRange);
  void* p = real ? real(target, offset, length, access) : nullptr;
  if (p && (access & GL_MAP_WRITE_BIT) && Recording()) {
    std::lock_guard<std::mutex> lock(mappings_mutex);
    Mappings()[target] = {offset, length, p};
  }
  return p;
}
LFD_EXPORT void* glMapBuffer(GLenum target, GLenum access) {
  REAL(glMapBuffer);
  void* p = real ? real(target, access) : nullptr;
  if (p && access != GL_READ_ONLY && Recording()) {
    static const auto size_of = Real<void (*)(GLenum, GLenum, GLint*)>("glGetBufferParameteriv");
    GLint size = 0;
    if (size_of) size_of(target, GL_BUFFER_SIZE, &size);
    std::lock_guard<std::mutex> lock(mappings_mutex);
    Mappings()[target] = {0, size, p};
  }
  return p;
}
LFD_EXPORT GLboolean glUnmapBuffer(GLenum target) {
  REAL(glUnmapBuffer);
  Mapping m;
  {
    std::lock_guard<std::mutex> lock(mappings_mutex);
    if (auto it = Mappings().find(target); it != Mappings().end()) {
      m = it->second;
      Mappings().erase(it);
    }
  }
  // What the program wrote, before the real unmap takes the memory away.
  if (m.pointer && m.length > 0 && m.length <= (GLsizeiptr{1} << 28)) {
    RecordBlob(GlOp::kBufferSubData, {target, static_cast<uint32_t>(m.offset)}, m.pointer, static_cast<size_t>(m.length));
  }
  return real ? real(target) : GL_FALSE;
}

// ---- vertex arrays ----
LFD_EXPORT void glBindVertexArray(GLuint array) {
  REAL(glBindVertexArray);
  if (real) real(array);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kBindVertexArray, {array}); });
}
LFD_EXPORT void glDeleteVertexArrays(GLsizei n, const GLuint* arrays) {
  REAL(glDeleteVertexArrays);
  if (real) real(n, arrays);
  for (GLsizei i = 0; i < n && arrays; ++i) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDeleteVertexArray, {arrays[i]}); });
}
namespace {
void RecordAttribPointer(GLuint index, GLint size, GLenum type, uint32_t flags, GLsizei stride, const void* pointer, const char* fn) {
  if (!Recording()) return;
  if (Query(GL_ARRAY_BUFFER_BINDING) == 0) return NoteUnsupported(std::string(fn) + " with client-side arrays");
  if (index >= 16 || size < 1 || size > 4 || lfd::GlTypeBytes(type) == 0 || stride < 0 || stride > 2048) {
    return NoteUnsupported(std::string(fn) + " of this size, type or stride");
  }
  Record([&](lfd::GlStreamWriter& s) {
    s.Add(GlOp::kVertexAttribPointer, {index, U(size), type, flags, U(stride), static_cast<uint32_t>(reinterpret_cast<uintptr_t>(pointer))});
  });
}
}  // namespace
LFD_EXPORT void glVertexAttribPointer(GLuint index, GLint size, GLenum type, GLboolean normalized, GLsizei stride, const void* pointer) {
  REAL(glVertexAttribPointer);
  if (real) real(index, size, type, normalized, stride, pointer);
  RecordAttribPointer(index, size, type, normalized ? 1u : 0u, stride, pointer, "glVertexAttribPointer");
}
LFD_EXPORT void glVertexAttribIPointer(GLuint index, GLint size, GLenum type, GLsizei stride, const void* pointer) {
  REAL(glVertexAttribIPointer);
  if (real) real(index, size, type, stride, pointer);
  RecordAttribPointer(index, size, type, 2u, stride, pointer, "glVertexAttribIPointer");
}
LFD_EXPORT void glEnableVertexAttribArray(GLuint index) {
  REAL(glEnableVertexAttribArray);
  if (real) real(index);
  if (index < 16) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kEnableVertexAttribArray, {index}); });
}
LFD_EXPORT void glDisableVertexAttribArray(GLuint index) {
  REAL(glDisableVertexAttribArray);
  if (real) real(index);
  if (index < 16) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDisableVertexAttribArray, {index}); });
}
LFD_EXPORT void glVertexAttribDivisor(GLuint index, GLuint divisor) {
  REAL(glVertexAttribDivisor);
  if (real) real(index, divisor);
  if (index < 16) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kVertexAttribDivisor, {index, divisor}); });
}

// ---- shaders and programs ----
LFD_EXPORT GLuint glCreateShader(GLenum type) {
  REAL(glCreateShader);
  const GLuint id = real ? real(type) : 0;
  if (id) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kCreateShader, {id, type}); });
  return id;
}
LFD_EXPORT void glShaderSource(GLuint shader, GLsizei count, const GLchar* const* strings, const GLint* lengths) {
  REAL(glShaderSource);
  if (real) real(shader, count, strings, lengths);
  if (!Recording() || !strings) return;
  std::string source;
  for (GLsizei i = 0; i < count; ++i) {
    if (!strings[i]) continue;
    if (lengths && lengths[i] >= 0) source.append(strings[i], static_cast<size_t>(lengths[i]));
    else source.append(strings[i]);
  }
  RecordBlob(GlOp::kShaderSource, {shader}, source.data(), source.size());
}
LFD_EXPORT void glDeleteShader(GLuint shader) {
  REAL(glDeleteShader);
  if (real) real(shader);
  if (shader) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDeleteShader, {shader}); });
}
LFD_EXPORT GLuint glCreateProgram() {
  REAL(glCreateProgram);
  const GLuint id = real ? real() : 0;
  if (id) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kCreateProgram, {id}); });
  return id;
}
LFD_EXPORT void glAttachShader(GLuint program, GLuint shader) {
  REAL(glAttachShader);
  if (real) real(program, shader);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kAttachShader, {program, shader}); });
}
LFD_EXPORT void glLinkProgram(GLuint program) {
  REAL(glLinkProgram);
  if (real) real(program);
  if (!Recording()) return;
  // The interface the program's driver gave it, so the back end can bind the same attribute
  // locations and find each uniform location's name.
  static const auto get_program = Real<void (*)(GLuint, GLenum, GLint*)>("glGetProgramiv");
  static const auto active_attrib = Real<void (*)(GLuint, GLuint, GLsizei, GLsizei*, GLint*, GLenum*, GLchar*)>("glGetActiveAttrib");
  static const auto active_uniform = Real<void (*)(GLuint, GLuint, GLsizei, GLsizei*, GLint*, GLenum*, GLchar*)>("glGetActiveUniform");
  static const auto attrib_location = Real<GLint (*)(GLuint, const GLchar*)>("glGetAttribLocation");
  static const auto uniform_location = Real<GLint (*)(GLuint, const GLchar*)>("glGetUniformLocation");
  if (!get_program || !active_attrib || !active_uniform || !attrib_location || !uniform_location) return;
  GLint linked = 0, attributes = 0, uniforms = 0;
  get_program(program, GL_LINK_STATUS, &linked);
  get_program(program, GL_ACTIVE_ATTRIBUTES, &attributes);
  get_program(program, GL_ACTIVE_UNIFORMS, &uniforms);
  std::string interface;
  char name[257];
  for (GLint i = 0; i < attributes && i < 256; ++i) {
    GLsizei length = 0;
    GLint size = 0;
    GLenum type = 0;
    active_attrib(program, static_cast<GLuint>(i), sizeof name, &length, &size, &type, name);
    const GLint location = attrib_location(program, name);
    if (location >= 0 && std::strncmp(name, "gl_", 3) != 0) interface += "attribute " + std::string(name) + " " + std::to_string(location) + "\n";
  }
  for (GLint i = 0; i < uniforms && i < 1024; ++i) {
    GLsizei length = 0;
    GLint size = 0;
    GLenum type = 0;
    active_uniform(program, static_cast<GLuint>(i), sizeof name, &length, &size, &type, name);
    std::string base(name);
    if (base.rfind("gl_", 0) == 0) continue;
    const bool array = base.size() > 3 && base.compare(base.size() - 3, 3, "[0]") == 0;
    if (array) base.resize(base.size() - 3);
    for (GLint k = 0; k < (array ? std::min(size, 256) : 1); ++k) {
      const std::string element = array ? base + "[" + std::to_string(k) + "]" : base;
      const GLint location = uniform_location(program, element.c_str());
      if (location >= 0) interface += "uniform " + element + " " + std::to_string(location) + "\n";  // −1: in a uniform block
    }
  }
  RecordBlob(GlOp::kLinkProgram, {program, linked ? 1u : 0u}, interface.data(), interface.size());
}
LFD_EXPORT void glUseProgram(GLuint program) {
  REAL(glUseProgram);
  if (real) real(program);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kUseProgram, {program}); });
}
LFD_EXPORT void glDeleteProgram(GLuint program) {
  REAL(glDeleteProgram);
  if (real) real(program);
  if (program) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDeleteProgram, {program}); });
}

// ---- uniforms ----
namespace {
void RecordUniform(GLint location, uint32_t type, GLsizei count, const void* values) {
  if (!Recording() || count < 1 || count > 4096 || !values || Query(GL_CURRENT_PROGRAM) == 0) return;
  const size_t bytes = static_cast<size_t>(count) * static_cast<size_t>(lfd::GlUniformComponents(type)) * 4;
  RecordBlob(GlOp::kUniform, {static_cast<uint32_t>(location), type, static_cast<uint32_t>(count)}, values, bytes);
}
}  // namespace
LFD_EXPORT void glUniform1f(GLint l, GLfloat a) {
  REAL(glUniform1f);
  if (real) real(l, a);
  const GLfloat v[] = {a};
  RecordUniform(l, e::kFloat, 1, v);
}
LFD_EXPORT void glUniform2f(GLint l, GLfloat a, GLfloat b) {
  REAL(glUniform2f);
  if (real) real(l, a, b);
  const GLfloat v[] = {a, b};
  RecordUniform(l, 0x8B50, 1, v);
}
LFD_EXPORT void glUniform3f(GLint l, GLfloat a, GLfloat b, GLfloat c) {
  REAL(glUniform3f);
  if (real) real(l, a, b, c);
  const GLfloat v[] = {a, b, c};
  RecordUniform(l, 0x8B51, 1, v);
}
LFD_EXPORT void glUniform4f(GLint l, GLfloat a, GLfloat b, GLfloat c, GLfloat d) {
  REAL(glUniform4f);
  if (real) real(l, a, b, c, d);
  const GLfloat v[] = {a, b, c, d};
  RecordUniform(l, 0x8B52, 1, v);
}
LFD_EXPORT void glUniform1i(GLint l, GLint a) {
  REAL(glUniform1i);
  if (real) real(l, a);
  const GLint v[] = {a};
  RecordUniform(l, e::kInt, 1, v);
}
LFD_EXPORT void glUniform2i(GLint l, GLint a, GLint b) {
  REAL(glUniform2i);
  if (real) real(l, a, b);
  const GLint v[] = {a, b};
  RecordUniform(l, 0x8B53, 1, v);
}
LFD_EXPORT void glUniform3i(GLint l, GLint a, GLint b, GLint c) {
  REAL(glUniform3i);
  if (real) real(l, a, b, c);
  const GLint v[] = {a, b, c};
  RecordUniform(l, 0x8B54, 1, v);
}
LFD_EXPORT void glUniform4i(GLint l, GLint a, GLint b, GLint c, GLint d) {
  REAL(glUniform4i);
  if (real) real(l, a, b, c, d);
  const GLint v[] = {a, b, c, d};
  RecordUniform(l, 0x8B55, 1, v);
}
#define LFD_UNIFORM_VECTOR(fn, T, type)                           \
  LFD_EXPORT void fn(GLint l, GLsizei count, const T* values) {  \
    REAL(fn);                                                     \
    if (real) real(l, count, values);                             \
    RecordUniform(l, type, count, values);                        \
  }
LFD_UNIFORM_VECTOR(glUniform1fv, GLfloat, e::kFloat)
LFD_UNIFORM_VECTOR(glUniform2fv, GLfloat, 0x8B50)
LFD_UNIFORM_VECTOR(glUniform3fv, GLfloat, 0x8B51)
LFD_UNIFORM_VECTOR(glUniform4fv, GLfloat, 0x8B52)
LFD_UNIFORM_VECTOR(glUniform1iv, GLint, e::kInt)
LFD_UNIFORM_VECTOR(glUniform2iv, GLint, 0x8B53)
LFD_UNIFORM_VECTOR(glUniform3iv, GLint, 0x8B54)
LFD_UNIFORM_VECTOR(glUniform4iv, GLint, 0x8B55)
#define LFD_UNIFORM_MATRIX(fn, n, type)                                                          \
  LFD_EXPORT void fn(GLint l, GLsizei count, GLboolean transpose, const GLfloat* values) {       \
    REAL(fn);                                                                                    \
    if (real) real(l, count, transpose, values);                                                 \
    if (!transpose || !values || count < 1 || count > 4096) return RecordUniform(l, type, count, values); \
    std::vector<GLfloat> column_major(static_cast<size_t>(count) * n * n);                       \
    for (size_t m = 0; m < static_cast<size_t>(count); ++m)                                      \
      for (size_t r = 0; r < n; ++r)                                                             \
        for (size_t c = 0; c < n; ++c) column_major[m * n * n + c * n + r] = values[m * n * n + r * n + c]; \
    RecordUniform(l, type, count, column_major.data());                                          \
  }
LFD_UNIFORM_MATRIX(glUniformMatrix2fv, 2, 0x8B5A)
LFD_UNIFORM_MATRIX(glUniformMatrix3fv, 3, 0x8B5B)
LFD_UNIFORM_MATRIX(glUniformMatrix4fv, 4, 0x8B5C)

// ---- textures ----
LFD_EXPORT void glActiveTexture(GLenum unit) {
  REAL(glActiveTexture);
  if (real) real(unit);
  if (unit >= GL_TEXTURE0 && unit < GL_TEXTURE0 + 32) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kActiveTexture, {unit}); });
}
LFD_EXPORT void glBindTexture(GLenum target, GLuint texture) {
  REAL(glBindTexture);
  if (real) real(target, texture);
  if (target != GL_TEXTURE_2D) return NoteUnsupported("glBindTexture of a target other than GL_TEXTURE_2D");
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kBindTexture, {target, texture}); });
}
namespace {
// The unpack state the stream's images assume (tight rows, padded to the alignment).
bool PlainUnpack(const char* fn, GLenum target, GLenum format, GLenum type) {
  if (!Recording()) return false;
  if (target != GL_TEXTURE_2D) return NoteUnsupported(std::string(fn) + " of a target other than GL_TEXTURE_2D"), false;
  if (lfd::GlFormatComponents(format) == 0 || (type != GL_UNSIGNED_BYTE && type != GL_FLOAT)) {
    return NoteUnsupported(std::string(fn) + " of this format or type"), false;
  }
  if (Query(GL_PIXEL_UNPACK_BUFFER_BINDING) != 0 || Query(GL_UNPACK_ROW_LENGTH) != 0 || Query(GL_UNPACK_SKIP_ROWS) != 0 ||
      Query(GL_UNPACK_SKIP_PIXELS) != 0) {
    return NoteUnsupported(std::string(fn) + " from a pixel unpack buffer or with row length or skips"), false;
  }
  return true;
}
}  // namespace
LFD_EXPORT void glTexImage2D(GLenum target, GLint level, GLint internal_format, GLsizei width, GLsizei height, GLint border, GLenum format,
                             GLenum type, const void* pixels) {
  REAL(glTexImage2D);
  if (real) real(target, level, internal_format, width, height, border, format, type, pixels);
  if (!PlainUnpack("glTexImage2D", target, format, type) || level < 0 || level > 15 || width < 0 || height < 0 || width > 16384 ||
      height > 16384 || border != 0) {
    return;
  }
  const uint32_t alignment = U(Query(GL_UNPACK_ALIGNMENT));
  const size_t bytes = pixels ? lfd::GlImageBytes(U(width), U(height), format, type, alignment) : 0;
  RecordBlob(GlOp::kTexImage2D, {target, U(level), U(internal_format), U(width), U(height), format, type, alignment}, pixels, bytes);
}
LFD_EXPORT void glTexSubImage2D(GLenum target, GLint level, GLint x, GLint y, GLsizei width, GLsizei height, GLenum format, GLenum type,
                                const void* pixels) {
  REAL(glTexSubImage2D);
  if (real) real(target, level, x, y, width, height, format, type, pixels);
  if (!PlainUnpack("glTexSubImage2D", target, format, type) || !pixels || level < 0 || x < 0 || y < 0 || width < 0 || height < 0) return;
  const uint32_t alignment = U(Query(GL_UNPACK_ALIGNMENT));
  RecordBlob(GlOp::kTexSubImage2D, {target, U(level), U(x), U(y), U(width), U(height), format, type, alignment}, pixels,
             lfd::GlImageBytes(U(width), U(height), format, type, alignment));
}
LFD_EXPORT void glTexParameteri(GLenum target, GLenum pname, GLint value) {
  REAL(glTexParameteri);
  if (real) real(target, pname, value);
  if (target == GL_TEXTURE_2D) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kTexParameter, {target, pname, U(value)}); });
}
LFD_EXPORT void glTexParameterf(GLenum target, GLenum pname, GLfloat value) {
  REAL(glTexParameterf);
  if (real) real(target, pname, value);
  if (target == GL_TEXTURE_2D && std::isfinite(value)) {
    Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kTexParameter, {target, pname, static_cast<uint32_t>(static_cast<GLint>(value))}); });
  }
}
LFD_EXPORT void glGenerateMipmap(GLenum target) {
  REAL(glGenerateMipmap);
  if (real) real(target);
  if (target == GL_TEXTURE_2D) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kGenerateMipmap, {target}); });
}
LFD_EXPORT void glDeleteTextures(GLsizei n, const GLuint* textures) {
  REAL(glDeleteTextures);
  if (real) real(n, textures);
  for (GLsizei i = 0; i < n && textures; ++i) Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDeleteTexture, {textures[i]}); });
}

// ---- draws ----
namespace {
// Draws of a shader program from buffers only; the fixed-function pipeline's client arrays are not recorded.
bool DrawRecordable(const char* fn, bool indexed) {
  if (!Recording()) return false;
  if (Query(GL_CURRENT_PROGRAM) == 0) return NoteUnsupported(std::string(fn) + " without a shader program"), false;
  if (indexed && Query(GL_ELEMENT_ARRAY_BUFFER_BINDING) == 0) return NoteUnsupported(std::string(fn) + " with client-side indices"), false;
  return true;
}
}  // namespace
LFD_EXPORT void glDrawArrays(GLenum mode, GLint first, GLsizei count) {
  REAL(glDrawArrays);
  if (real) real(mode, first, count);
  if (first >= 0 && count >= 0 && DrawRecordable("glDrawArrays", false))
    Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDrawArrays, {mode, U(first), U(count), 1}); });
}
LFD_EXPORT void glDrawArraysInstanced(GLenum mode, GLint first, GLsizei count, GLsizei instances) {
  REAL(glDrawArraysInstanced);
  if (real) real(mode, first, count, instances);
  if (first >= 0 && count >= 0 && instances >= 0 && DrawRecordable("glDrawArraysInstanced", false))
    Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kDrawArrays, {mode, U(first), U(count), U(instances)}); });
}
LFD_EXPORT void glDrawElements(GLenum mode, GLsizei count, GLenum type, const void* indices) {
  REAL(glDrawElements);
  if (real) real(mode, count, type, indices);
  if (count >= 0 && DrawRecordable("glDrawElements", true)) {
    Record([&](lfd::GlStreamWriter& s) {
      s.Add(GlOp::kDrawElements, {mode, U(count), type, static_cast<uint32_t>(reinterpret_cast<uintptr_t>(indices)), 1});
    });
  }
}
LFD_EXPORT void glDrawElementsInstanced(GLenum mode, GLsizei count, GLenum type, const void* indices, GLsizei instances) {
  REAL(glDrawElementsInstanced);
  if (real) real(mode, count, type, indices, instances);
  if (count >= 0 && instances >= 0 && DrawRecordable("glDrawElementsInstanced", true)) {
    Record([&](lfd::GlStreamWriter& s) {
      s.Add(GlOp::kDrawElements, {mode, U(count), type, static_cast<uint32_t>(reinterpret_cast<uintptr_t>(indices)), U(instances)});
    });
  }
}

// ---- raster state ----
#define LFD_STATE1(fn, T, op)                                                  \
  LFD_EXPORT void fn(T v) {                                                    \
    REAL(fn);                                                                  \
    if (real) real(v);                                                         \
    Record([&](lfd::GlStreamWriter& s) { s.Add(op, {static_cast<uint32_t>(v)}); }); \
  }
LFD_STATE1(glDepthFunc, GLenum, GlOp::kDepthFunc)
LFD_STATE1(glDepthMask, GLboolean, GlOp::kDepthMask)
LFD_STATE1(glCullFace, GLenum, GlOp::kCullFace)
LFD_STATE1(glFrontFace, GLenum, GlOp::kFrontFace)
LFD_EXPORT void glBlendFunc(GLenum source, GLenum destination) {
  REAL(glBlendFunc);
  if (real) real(source, destination);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kBlendFunc, {source, destination, source, destination}); });
}
LFD_EXPORT void glBlendFuncSeparate(GLenum sr, GLenum dr, GLenum sa, GLenum da) {
  REAL(glBlendFuncSeparate);
  if (real) real(sr, dr, sa, da);
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kBlendFunc, {sr, dr, sa, da}); });
}
LFD_EXPORT void glBindFramebuffer(GLenum target, GLuint framebuffer) {
  REAL(glBindFramebuffer);
  if (real) real(target, framebuffer);
  if (framebuffer != 0) NoteUnsupported("drawing into a framebuffer object (not shown)");
  Record([&](lfd::GlStreamWriter& s) { s.Add(GlOp::kBindFramebuffer, {target, framebuffer}); });
}

void lfd_glwrap::AddCoreEntryPoints(std::map<std::string, void*>& t) {
#define W(fn) t[#fn] = reinterpret_cast<void*>(&fn)
  W(glBindBuffer); W(glBufferData); W(glBufferSubData); W(glDeleteBuffers); W(glMapBufferRange); W(glMapBuffer); W(glUnmapBuffer);
  W(glBindVertexArray); W(glDeleteVertexArrays); W(glVertexAttribPointer); W(glVertexAttribIPointer); W(glEnableVertexAttribArray);
  W(glDisableVertexAttribArray); W(glVertexAttribDivisor); W(glCreateShader); W(glShaderSource); W(glDeleteShader); W(glCreateProgram);
  W(glAttachShader); W(glLinkProgram); W(glUseProgram); W(glDeleteProgram); W(glUniform1f); W(glUniform2f); W(glUniform3f);
  W(glUniform4f); W(glUniform1i); W(glUniform2i); W(glUniform3i); W(glUniform4i); W(glUniform1fv); W(glUniform2fv); W(glUniform3fv);
  W(glUniform4fv); W(glUniform1iv); W(glUniform2iv); W(glUniform3iv); W(glUniform4iv); W(glUniformMatrix2fv); W(glUniformMatrix3fv);
  W(glUniformMatrix4fv); W(glActiveTexture); W(glBindTexture); W(glTexImage2D); W(glTexSubImage2D); W(glTexParameteri);
  W(glTexParameterf); W(glGenerateMipmap); W(glDeleteTextures); W(glDrawArrays); W(glDrawArraysInstanced); W(glDrawElements);
  W(glDrawElementsInstanced); W(glDepthFunc); W(glDepthMask); W(glCullFace); W(glFrontFace); W(glBlendFunc); W(glBlendFuncSeparate);
  W(glBindFramebuffer);
#undef W
  // The ARB/EXT names loaders fall back to.
  t["glBindVertexArrayARB"] = t["glBindVertexArray"];
  t["glVertexAttribDivisorARB"] = t["glVertexAttribDivisor"];
  t["glActiveTextureARB"] = t["glActiveTexture"];
  t["glGenerateMipmapEXT"] = t["glGenerateMipmap"];
  t["glBindFramebufferEXT"] = t["glBindFramebuffer"];
}
