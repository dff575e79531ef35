#include "lfd/gl/shader_draws.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cmath>
#include <regex>

#include <fmt/format.h>

#include "lfd/util/error.h"

namespace lfd {

// The module's HPO projection of a display point P (thesis eq. 2.2 inverted): the screen point
// S whose rendering ray — from O on the observer line, O_x = α + β·S_x — passes through P, then
// the module pixel of S (in its display copy). Depth is the fraction t of the way from O to S
// at which the ray meets P: nearer the observer, smaller. gl_Position's w is t·h_z (h the
// module's homogeneous pixel of S), which is linear in P wherever the horizontal and vertical
// centres coincide, so GL's perspective-correct interpolation of texture coordinates, colours
// and the display z across a triangle is the true one there and close to it elsewhere.
const char* const kModuleProjectionGlsl = R"(
uniform vec3 lfd_observer;
uniform float lfd_alpha, lfd_beta;
uniform float lfd_fold_sign, lfd_fold_offset;
uniform mat4 lfd_pixel_from_display;
uniform vec2 lfd_size;
vec4 lfd_module_position(vec3 p) {
  float t = (lfd_observer.z - p.z) / lfd_observer.z;
  lfd_z = p.z;
  if (t <= 1e-6) return vec4(0.0, 0.0, -2.0, 1.0);  // at or behind the observer's plane: not on any rendering ray
  float sx = (p.x - (1.0 - t) * lfd_alpha) / ((1.0 - t) * lfd_beta + t);
  float sy = lfd_observer.y + (p.y - lfd_observer.y) / t;
  vec4 h = lfd_pixel_from_display * vec4(lfd_fold_sign * sx + lfd_fold_offset, sy, 0.0, 1.0);
  vec2 pixel = h.xy / h.z;
  float w = ((1.0 - t) * lfd_beta + t) * abs(h.z);
  return vec4(2.0 * pixel.x / lfd_size.x - 1.0, 1.0 - 2.0 * pixel.y / lfd_size.y, clamp(t - 1.0, -1.0, 1.0), 1.0) * w;
}
)";

// A fragment's light reaches the screen through this display copy only if its module pixel's
// ray meets the screen plane there: the pixel (gl_FragCoord, rows from the top) back onto the
// screen through the inverse of the module's projection of the plane z = 0, then folded back.
const char* const kScreenTestGlsl = R"(
uniform mat3 lfd_screen_from_pixel;
uniform vec2 lfd_half_screen;
uniform float lfd_fold_sign, lfd_fold_offset;
uniform vec2 lfd_size;
bool lfd_misses_screen() {
  vec3 s = lfd_screen_from_pixel * vec3(gl_FragCoord.x, lfd_size.y - gl_FragCoord.y, 1.0);
  vec2 unfolded = s.xy / s.z;
  return abs(lfd_fold_sign * (unfolded.x - lfd_fold_offset)) > lfd_half_screen.x || abs(unfolded.y) > lfd_half_screen.y;
}
)";

void SetModulePassUniforms(unsigned program, const ModulePass& p) {
  const auto at = [&](const char* n) { return glGetUniformLocation(program, n); };
  glUniform3f(at("lfd_observer"), p.observer.x(), p.observer.y(), p.observer.z());
  glUniform1f(at("lfd_alpha"), p.alpha);
  glUniform1f(at("lfd_beta"), p.beta);
  glUniform1f(at("lfd_fold_sign"), p.fold_sign);
  glUniform1f(at("lfd_fold_offset"), p.fold_offset);
  glUniformMatrix4fv(at("lfd_pixel_from_display"), 1, GL_FALSE, p.pixel_from_display.data());
  glUniform2f(at("lfd_size"), p.size.x(), p.size.y());
  glUniform2f(at("lfd_half_screen"), p.half_screen.x(), p.half_screen.y());
  glUniformMatrix3fv(at("lfd_screen_from_pixel"), 1, GL_FALSE, p.screen_from_pixel.data());
}

namespace {

// Where declarations may go: after #version and any #extension lines.
size_t DeclarationPoint(const std::string& source, const char* stage) {
  static const std::regex version(R"(^[ \t]*#[ \t]*version[ \t]+([0-9]+)[^\n]*\n?)", std::regex::multiline);
  std::smatch m;
  LFD_REQUIRE(std::regex_search(source, m, version), "gl back end: the {} shader has no #version line; lfd rewrites GLSL 1.50 or later",
              stage);
  LFD_REQUIRE(std::stoi(m[1].str()) >= 150, "gl back end: the {} shader is GLSL {}; lfd rewrites GLSL 1.50 or later", stage, m[1].str());
  size_t at = static_cast<size_t>(m.position(0) + m.length(0));
  static const std::regex extension(R"(^[ \t]*#[ \t]*extension[^\n]*\n?)", std::regex::multiline);
  for (auto it = std::sregex_iterator(source.begin(), source.end(), extension); it != std::sregex_iterator(); ++it) {
    at = std::max(at, static_cast<size_t>(it->position(0) + it->length(0)));
  }
  return at;
}

std::string RenameMain(const std::string& source, const char* stage) {
  static const std::regex main(R"(\bmain\s*\()");
  LFD_REQUIRE(std::regex_search(source, main), "gl back end: the {} shader has no main()", stage);
  return std::regex_replace(source, main, "lfd_program_main(");
}

std::string Rewrite(const std::string& source, const char* stage, const char* declarations, const char* body) {
  const size_t at = DeclarationPoint(source, stage);
  std::string head = source.substr(0, at);
  if (!head.empty() && head.back() != '\n') head += '\n';
  const auto line = std::count(head.begin(), head.end(), '\n') + 1;  // the program's own line numbers in compile errors
  return head + declarations + "#line " + std::to_string(line) + "\n" + RenameMain(source.substr(at), stage) + body;
}

// The name of the program's one colour output (bound to location 0), if it declares one at file scope.
std::string ColourOutput(const std::string& fragment) {
  static const std::regex out(R"((^|[;\n}])\s*(layout\s*\([^)]*\)\s*)?out\s+(highp\s+|mediump\s+|lowp\s+)?(vec4|vec3)\s+(\w+)\s*;)");
  std::smatch m;
  return std::regex_search(fragment, m, out) ? m[5].str() : std::string();
}

GLuint CompileShader(GLenum type, const std::string& source, std::string* error) {
  const GLuint s = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    *error = log;
    glDeleteShader(s);
    return 0;
  }
  return s;
}

struct GlProgram {
  GLuint name = 0;
  std::string error;  // why it could not be made
  std::map<std::string, GLint> locations;
  GLint Location(const std::string& n) {
    auto it = locations.find(n);
    if (it == locations.end()) it = locations.emplace(n, glGetUniformLocation(name, n.c_str())).first;
    return it->second;
  }
};

struct GlObject {
  GLuint name = 0;
  uint64_t version = ~uint64_t{0};
};

void UploadUniform(GLint at, const CoreUniform& v) {
  if (at < 0) return;
  const auto* f = reinterpret_cast<const GLfloat*>(v.bytes.data());
  const auto* i = reinterpret_cast<const GLint*>(v.bytes.data());
  const auto n = static_cast<GLsizei>(v.count);
  switch (v.type) {
    case gl_enum::kFloat: glUniform1fv(at, n, f); break;
    case 0x8B50: glUniform2fv(at, n, f); break;
    case 0x8B51: glUniform3fv(at, n, f); break;
    case 0x8B52: glUniform4fv(at, n, f); break;
    case gl_enum::kInt:
    case gl_enum::kUnsignedInt: glUniform1iv(at, n, i); break;
    case 0x8B53: glUniform2iv(at, n, i); break;
    case 0x8B54: glUniform3iv(at, n, i); break;
    case 0x8B55: glUniform4iv(at, n, i); break;
    case 0x8B5A: glUniformMatrix2fv(at, n, GL_FALSE, f); break;
    case 0x8B5B: glUniformMatrix3fv(at, n, GL_FALSE, f); break;
    case 0x8B5C: glUniformMatrix4fv(at, n, GL_FALSE, f); break;
    default: break;
  }
}

constexpr const char* kVertexDeclarations = R"(out vec4 lfd_clip;
out float lfd_z;
uniform vec3 lfd_map;  // kx/c, ky/c, 1/c
uniform int lfd_measure;
)";
constexpr const char* kVertexMain = R"(
void main() {
  lfd_program_main();
  lfd_clip = gl_Position;
  if (lfd_measure != 0) return;
  vec4 c = gl_Position;
  gl_Position = lfd_module_position(lfd_observer * (1.0 - c.w * lfd_map.z) + vec3(lfd_map.x * c.x, lfd_map.y * c.y, 0.0));
}
)";
constexpr const char* kFragmentDeclarations = R"(in float lfd_z;
out float lfd_out_z;
)";
constexpr const char* kFragmentMain = R"(
void main() {
  if (lfd_misses_screen()) discard;
  lfd_program_main();
  lfd_out_z = lfd_z;
}
)";

}  // namespace

std::string ShaderDraws::RewriteVertexShader(const std::string& source) {
  // The projection function goes after the program's source (it needs lfd_z).
  return Rewrite(source, "vertex", kVertexDeclarations, (std::string(kModuleProjectionGlsl) + kVertexMain).c_str());
}

std::string ShaderDraws::RewriteFragmentShader(const std::string& source) {
  return Rewrite(source, "fragment", kFragmentDeclarations, (std::string(kScreenTestGlsl) + kFragmentMain).c_str());
}

struct ShaderDraws::Impl {
  std::shared_ptr<const CoreState> start;
  std::vector<GlCommand> commands;
  uint32_t frame_index = 0;
  Eigen::Vector3f map{0, 0, 0};
  GLuint vao = 0, feedback = 0;
  size_t feedback_bytes = 0;
  std::map<uint32_t, GlObject> buffers, textures;
  std::map<std::pair<uint32_t, uint64_t>, GlProgram> programs;

  GlProgram& ProgramFor(uint32_t id, const CoreProgram& p) {
    auto it = programs.find({id, p.link_version});
    if (it != programs.end()) return it->second;
    GlProgram g;
    try {
      std::string error;
      std::vector<GLuint> shaders;
      std::string colour_output;
      for (const CoreShader& s : p.stages) {
        LFD_REQUIRE(s.type == gl_enum::kVertexShader || s.type == gl_enum::kFragmentShader,
                    "gl back end: program {} has a shader of type {:#x}; lfd rewrites vertex and fragment shaders", id, s.type);
        const bool vertex = s.type == gl_enum::kVertexShader;
        if (!vertex) colour_output = ColourOutput(s.source);
        const GLuint shader = CompileShader(s.type, vertex ? RewriteVertexShader(s.source) : RewriteFragmentShader(s.source), &error);
        LFD_REQUIRE(shader, "gl back end: program {}'s rewritten {} shader does not compile: {}", id, vertex ? "vertex" : "fragment", error);
        shaders.push_back(shader);
      }
      g.name = glCreateProgram();
      for (const GLuint s : shaders) glAttachShader(g.name, s);
      for (const auto& [n, l] : p.attributes) glBindAttribLocation(g.name, l, n.c_str());
      if (!colour_output.empty()) glBindFragDataLocation(g.name, 0, colour_output.c_str());
      glBindFragDataLocation(g.name, 1, "lfd_out_z");
      const char* varyings[] = {"lfd_clip"};
      glTransformFeedbackVaryings(g.name, 1, varyings, GL_INTERLEAVED_ATTRIBS);
      glLinkProgram(g.name);
      for (const GLuint s : shaders) glDeleteShader(s);
      GLint linked = 0;
      glGetProgramiv(g.name, GL_LINK_STATUS, &linked);
      if (!linked) {
        char log[2048] = {0};
        glGetProgramInfoLog(g.name, sizeof log, nullptr, log);
        glDeleteProgram(g.name);
        g.name = 0;
        throw InputError(fmt::format("gl back end: program {}, rewritten, does not link: {}", id, log));
      }
    } catch (const InputError& e) {
      g.error = e.what();
    }
    return programs.emplace(std::make_pair(id, p.link_version), std::move(g)).first->second;
  }

  GLuint Buffer(uint32_t id, const CoreBuffer& b) {
    GlObject& o = buffers[id];
    if (!o.name) glGenBuffers(1, &o.name);
    if (o.version != b.version) {
      glBindBuffer(GL_COPY_WRITE_BUFFER, o.name);
      glBufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(b.size), b.bytes ? b.bytes->data() : nullptr, GL_STATIC_DRAW);
      o.version = b.version;
    }
    return o.name;
  }

  GLuint Texture(uint32_t id, const CoreTexture& t) {
    GlObject& o = textures[id];
    if (!o.name) glGenTextures(1, &o.name);
    glBindTexture(GL_TEXTURE_2D, o.name);
    if (o.version != t.version) {
      for (const auto& [level, l] : t.levels) {
        glPixelStorei(GL_UNPACK_ALIGNMENT, static_cast<GLint>(l.alignment));
        glTexImage2D(GL_TEXTURE_2D, static_cast<GLint>(level), static_cast<GLint>(l.internal_format), static_cast<GLsizei>(l.width),
                     static_cast<GLsizei>(l.height), 0, l.format, l.type, l.bytes ? l.bytes->data() : nullptr);
      }
      for (const auto& [pname, value] : t.parameters) glTexParameteri(GL_TEXTURE_2D, pname, static_cast<GLint>(value));
      if (t.mipmaps) glGenerateMipmap(GL_TEXTURE_2D);
      o.version = t.version;
    }
    return o.name;
  }

  // Uploads what the draw reads and sets the program's state; false when it cannot be drawn.
  bool Prepare(const CoreState& s, const ModulePass* pass, std::vector<std::string>* skipped) {
    const auto skip = [&](const std::string& why) {
      if (skipped && std::find(skipped->begin(), skipped->end(), why) == skipped->end()) skipped->push_back(why);
      return false;
    };
    if (s.framebuffer != 0) return skip("draws into the program's own framebuffers");
    const CoreProgram& p = s.programs.at(s.program);
    if (!p.linked) return skip(fmt::format("draws with program {}, which did not link for the program either", s.program));
    GlProgram& g = ProgramFor(s.program, p);
    if (!g.name) return skip(g.error);
    glUseProgram(g.name);
    for (const auto& [location, value] : p.uniforms) {
      const auto it = p.uniform_names.find(location);
      if (it != p.uniform_names.end()) UploadUniform(g.Location(it->second), value);
    }
    glUniform3f(g.Location("lfd_map"), map.x(), map.y(), map.z());
    glUniform1i(g.Location("lfd_measure"), pass ? 0 : 1);
    if (pass) SetModulePassUniforms(g.name, *pass);
    const CoreVertexArray& va = s.vertex_arrays.at(s.vertex_array);
    glBindVertexArray(vao);
    for (GLuint i = 0; i < 16; ++i) {
      const CoreAttribute& a = va.attributes[i];
      if (!a.enabled) {
        glDisableVertexAttribArray(i);
        continue;
      }
      glBindBuffer(GL_ARRAY_BUFFER, Buffer(a.buffer, s.buffers.at(a.buffer)));
      const auto* offset = reinterpret_cast<const void*>(static_cast<uintptr_t>(a.offset));
      if (a.flags & 2) glVertexAttribIPointer(i, static_cast<GLint>(a.size), a.type, static_cast<GLsizei>(a.stride), offset);
      else glVertexAttribPointer(i, static_cast<GLint>(a.size), a.type, (a.flags & 1) ? GL_TRUE : GL_FALSE, static_cast<GLsizei>(a.stride), offset);
      glVertexAttribDivisor(i, a.divisor);
      glEnableVertexAttribArray(i);
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, va.element_buffer && s.buffers.count(va.element_buffer)
                                              ? Buffer(va.element_buffer, s.buffers.at(va.element_buffer))
                                              : 0);
    for (GLuint unit = 0; unit < 32; ++unit) {
      const uint32_t id = s.unit_textures[unit];
      if (!id || !s.textures.count(id)) continue;
      glActiveTexture(GL_TEXTURE0 + unit);
      Texture(id, s.textures.at(id));
    }
    glActiveTexture(GL_TEXTURE0);
    if (!pass) return true;
    // The program's raster state; the display z target never blends.
    if (s.depth_test) glEnable(GL_DEPTH_TEST);
    else glDisable(GL_DEPTH_TEST);
    glDepthFunc(s.depth_func);
    glDepthMask(s.depth_mask ? GL_TRUE : GL_FALSE);
    if (s.blend) glEnablei(GL_BLEND, 0);
    else glDisablei(GL_BLEND, 0);
    glDisablei(GL_BLEND, 1);
    glBlendFuncSeparate(s.blend_func[0], s.blend_func[1], s.blend_func[2], s.blend_func[3]);
    if (s.cull) glEnable(GL_CULL_FACE);
    else glDisable(GL_CULL_FACE);
    glCullFace(s.cull_face);
    const bool ccw = s.front_face == gl_enum::kCcw;
    glFrontFace(ccw != pass->odd_fold ? GL_CCW : GL_CW);
    return true;
  }

  // Runs the frame's commands from its start state, calling `draw` at each draw.
  template <typename Draw>
  void Run(Draw&& draw) {
    CoreState s = *start;
    for (size_t i = 0; i < commands.size(); ++i) {
      const GlCommand& c = commands[i];
      s.Apply(c, fmt::format("gl back end: frame {}, core command {}", frame_index, i));
      if (c.op == GlOp::kDrawArrays) draw(s, CoreDraw{c.u[0], c.u[1], c.u[2], 0, 0, c.u[3], false});
      if (c.op == GlOp::kDrawElements) draw(s, CoreDraw{c.u[0], 0, c.u[1], c.u[2], c.u[3], c.u[4], true});
    }
  }
};

ShaderDraws::ShaderDraws() : impl_(std::make_unique<Impl>()) {
  glGenVertexArrays(1, &impl_->vao);
  glGenBuffers(1, &impl_->feedback);
}

ShaderDraws::~ShaderDraws() {
  Impl& m = *impl_;
  for (auto& [k, p] : m.programs) {
    if (p.name) glDeleteProgram(p.name);
  }
  for (auto* objects : {&m.buffers}) {
    for (auto& [k, o] : *objects) glDeleteBuffers(1, &o.name);
  }
  for (auto& [k, o] : m.textures) glDeleteTextures(1, &o.name);
  glDeleteBuffers(1, &m.feedback);
  glDeleteVertexArrays(1, &m.vao);
}

void ShaderDraws::SetFrame(const EyeFrame& frame) {
  impl_->start = frame.core_start ? frame.core_start : std::make_shared<const CoreState>(true);
  impl_->commands = frame.core_commands;
  impl_->frame_index = frame.index;
}

bool ShaderDraws::empty() const {
  return std::none_of(impl_->commands.begin(), impl_->commands.end(),
                      [](const GlCommand& c) { return c.op == GlOp::kDrawArrays || c.op == GlOp::kDrawElements; });
}

void ShaderDraws::SetMapping(double central_distance, double kx, double ky) {
  impl_->map = Eigen::Vector3f(static_cast<float>(kx / central_distance), static_cast<float>(ky / central_distance),
                               static_cast<float>(1.0 / central_distance));
}

ClipDepthRange ShaderDraws::Measure() {
  Impl& m = *impl_;
  ClipDepthRange range;
  range.near_w = 1e300;
  range.far_w = -1e300;
  bool all_one = true;
  constexpr size_t kMaxVertices = size_t{1} << 22;  // a draw's first 4 M vertices say where it is
  glEnable(GL_RASTERIZER_DISCARD);
  m.Run([&](const CoreState& s, const CoreDraw& d) {
    if (!m.Prepare(s, nullptr, nullptr) || d.count == 0 || d.instances == 0) return;
    const size_t instances = std::min<size_t>(d.instances, kMaxVertices / std::max<size_t>(1, std::min<size_t>(d.count, kMaxVertices)));
    const size_t count = std::min<size_t>(d.count, kMaxVertices);
    const size_t bytes = count * std::max<size_t>(1, instances) * 16;
    glBindBuffer(GL_TRANSFORM_FEEDBACK_BUFFER, m.feedback);
    if (bytes > m.feedback_bytes) {
      glBufferData(GL_TRANSFORM_FEEDBACK_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_STREAM_READ);
      m.feedback_bytes = bytes;
    }
    glBindBufferBase(GL_TRANSFORM_FEEDBACK_BUFFER, 0, m.feedback);
    glBeginTransformFeedback(GL_POINTS);
    if (d.indexed) {
      glDrawElementsInstanced(GL_POINTS, static_cast<GLsizei>(count), d.index_type,
                              reinterpret_cast<const void*>(static_cast<uintptr_t>(d.offset)), static_cast<GLsizei>(instances));
    } else {
      glDrawArraysInstanced(GL_POINTS, static_cast<GLint>(d.first), static_cast<GLsizei>(count), static_cast<GLsizei>(instances));
    }
    glEndTransformFeedback();
    std::vector<float> clip(bytes / 4);
    glGetBufferSubData(GL_TRANSFORM_FEEDBACK_BUFFER, 0, static_cast<GLsizeiptr>(bytes), clip.data());
    for (size_t v = 0; v + 3 < clip.size(); v += 4) {
      const double w = clip[v + 3];
      all_one = all_one && w == 1.0;
      if (!(w > 0) || !std::isfinite(w)) continue;
      range.near_w = std::min(range.near_w, w);
      range.far_w = std::max(range.far_w, w);
      ++range.vertices;
    }
  });
  glDisable(GL_RASTERIZER_DISCARD);
  range.all_w_one = range.vertices > 0 && all_one;
  return range;
}

void ShaderDraws::Draw(const ModulePass& pass, std::vector<std::string>* skipped) {
  Impl& m = *impl_;
  m.Run([&](const CoreState& s, const CoreDraw& d) {
    if (d.count == 0 || d.instances == 0 || !m.Prepare(s, &pass, skipped)) return;
    if (d.indexed) {
      glDrawElementsInstanced(d.mode, static_cast<GLsizei>(d.count), d.index_type, reinterpret_cast<const void*>(static_cast<uintptr_t>(d.offset)),
                              static_cast<GLsizei>(d.instances));
    } else {
      glDrawArraysInstanced(d.mode, static_cast<GLint>(d.first), static_cast<GLsizei>(d.count), static_cast<GLsizei>(d.instances));
    }
  });
}

}  // namespace lfd
