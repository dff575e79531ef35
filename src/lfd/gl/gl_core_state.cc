#include "lfd/gl/gl_core_state.h"

#include <algorithm>
#include <cstring>
#include <sstream>

#include "lfd/util/error.h"

namespace lfd {
namespace e = gl_enum;

size_t CoreAttribute::ElementBytes() const { return static_cast<size_t>(size) * GlTypeBytes(type); }

bool CoreState::Handles(GlOp op) {
  const int k = static_cast<int>(op);
  return (k >= 100 && k < 150) || op == GlOp::kEnable || op == GlOp::kDisable;
}

namespace {

bool ValidName(const std::string& n) {
  if (n.empty() || n.size() > 256) return false;
  return std::all_of(n.begin(), n.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '.' || ch == '[' ||
           ch == ']';
  });
}

bool ValidBlendFactor(uint32_t f) { return f <= 1 || (f >= 0x0300 && f <= 0x0308) || (f >= 0x8001 && f <= 0x8004); }

}  // namespace

void CoreState::Apply(const GlCommand& c, const std::string& where) {
  const auto& u = c.u;
  const char* name = InfoOf(c.op).name;
  // The buffer a target names now (the element buffer is the vertex array's).
  const auto bound = [&](uint32_t target) -> CoreBuffer& {
    const uint32_t id = target == e::kElementArrayBuffer ? vertex_arrays[vertex_array].element_buffer
                                                         : (bound_buffers.count(target) ? bound_buffers[target] : 0);
    const auto it = buffers.find(id);
    LFD_REQUIRE(id != 0 && it != buffers.end(), "{}: {}: no buffer is bound to target {:#x}", where, name, target);
    return it->second;
  };
  const auto texture = [&]() -> CoreTexture& {
    LFD_REQUIRE(u[0] == e::kTexture2D, "{}: {}: target {:#x}; lfd takes GL_TEXTURE_2D", where, name, u[0]);
    const uint32_t id = unit_textures[active_unit];
    LFD_REQUIRE(id != 0 && textures.count(id), "{}: {}: no texture is bound to unit {}", where, name, active_unit);
    return textures[id];
  };
  const auto attribute = [&](uint32_t index) -> CoreAttribute& {
    LFD_REQUIRE(index < 16, "{}: {}: attribute {} is not within 0…15", where, name, index);
    return vertex_arrays[vertex_array].attributes[index];
  };
  switch (c.op) {
    case GlOp::kEnable:
    case GlOp::kDisable: {
      const bool on = c.op == GlOp::kEnable;
      if (u[0] == e::kDepthTest) depth_test = on;
      if (u[0] == e::kBlend) blend = on;
      if (u[0] == e::kCullFace) cull = on;
      break;
    }
    case GlOp::kBindBuffer:
      if (u[1] != 0 && !buffers.count(u[1])) buffers[u[1]].version = Version();
      if (u[0] == e::kElementArrayBuffer) vertex_arrays[vertex_array].element_buffer = u[1];
      else bound_buffers[u[0]] = u[1];
      break;
    case GlOp::kBufferData: {
      CoreBuffer& b = bound(u[0]);
      LFD_REQUIRE(u[2] <= (1u << 28), "{}: {}: {} bytes, more than the 2^28 a buffer may have", where, name, u[2]);
      LFD_REQUIRE(c.data.empty() || c.data.size() == u[2], "{}: {}: {} bytes of data for a buffer of {}", where, name, c.data.size(), u[2]);
      b.size = u[2];
      if (keep_bytes_) b.bytes = std::make_shared<const std::string>(c.data.empty() ? std::string(u[2], '\0') : c.data);
      b.version = Version();
      break;
    }
    case GlOp::kBufferSubData: {
      CoreBuffer& b = bound(u[0]);
      LFD_REQUIRE(u[1] <= b.size && c.data.size() <= b.size - u[1], "{}: {}: bytes {}…{} of a buffer of {}", where, name, u[1],
                  u[1] + c.data.size(), b.size);
      if (keep_bytes_ && b.bytes) {
        auto copy = std::make_shared<std::string>(*b.bytes);
        std::memcpy(copy->data() + u[1], c.data.data(), c.data.size());
        b.bytes = std::move(copy);
      }
      b.version = Version();
      break;
    }
    case GlOp::kDeleteBuffer:
      buffers.erase(u[0]);
      for (auto& [target, id] : bound_buffers) id = id == u[0] ? 0 : id;
      if (vertex_arrays[vertex_array].element_buffer == u[0]) vertex_arrays[vertex_array].element_buffer = 0;
      break;
    case GlOp::kBindVertexArray:
      vertex_arrays[u[0]];
      vertex_array = u[0];
      break;
    case GlOp::kDeleteVertexArray:
      if (u[0] == 0) break;
      vertex_arrays.erase(u[0]);
      if (vertex_array == u[0]) vertex_array = 0;
      break;
    case GlOp::kVertexAttribPointer: {
      CoreAttribute& a = attribute(u[0]);
      LFD_REQUIRE(u[1] >= 1 && u[1] <= 4, "{}: {}: size {}; expected 1…4", where, name, u[1]);
      LFD_REQUIRE(GlTypeBytes(u[2]) > 0, "{}: {}: type {:#x} is not one lfd takes", where, name, u[2]);
      LFD_REQUIRE(u[4] <= 2048, "{}: {}: stride {}; expected ≤ 2048", where, name, u[4]);
      const uint32_t id = bound_buffers.count(e::kArrayBuffer) ? bound_buffers[e::kArrayBuffer] : 0;
      LFD_REQUIRE(id != 0, "{}: {}: no GL_ARRAY_BUFFER is bound (client-side arrays are not recorded)", where, name);
      a.buffer = id;
      a.size = u[1];
      a.type = u[2];
      a.flags = u[3];
      a.stride = u[4];
      a.offset = u[5];
      break;
    }
    case GlOp::kEnableVertexAttribArray: attribute(u[0]).enabled = true; break;
    case GlOp::kDisableVertexAttribArray: attribute(u[0]).enabled = false; break;
    case GlOp::kVertexAttribDivisor: attribute(u[0]).divisor = u[1]; break;
    case GlOp::kCreateShader:
      LFD_REQUIRE(u[0] != 0, "{}: {}: shader id 0", where, name);
      shaders[u[0]] = CoreShader{u[1], {}};
      break;
    case GlOp::kShaderSource:
      LFD_REQUIRE(shaders.count(u[0]), "{}: {}: shader {} was never created", where, name, u[0]);
      shaders[u[0]].source = c.data;
      break;
    case GlOp::kDeleteShader: {
      const bool attached = std::any_of(programs.begin(), programs.end(), [&](const auto& p) {
        return std::find(p.second.shaders.begin(), p.second.shaders.end(), u[0]) != p.second.shaders.end();
      });
      if (!attached) shaders.erase(u[0]);  // GL keeps an attached shader until it is detached
      break;
    }
    case GlOp::kCreateProgram:
      LFD_REQUIRE(u[0] != 0, "{}: {}: program id 0", where, name);
      programs[u[0]] = CoreProgram{};
      break;
    case GlOp::kAttachShader: {
      LFD_REQUIRE(programs.count(u[0]), "{}: {}: program {} was never created", where, name, u[0]);
      LFD_REQUIRE(shaders.count(u[1]), "{}: {}: shader {} was never created", where, name, u[1]);
      auto& s = programs[u[0]].shaders;
      if (std::find(s.begin(), s.end(), u[1]) == s.end()) s.push_back(u[1]);
      break;
    }
    case GlOp::kLinkProgram: {
      LFD_REQUIRE(programs.count(u[0]), "{}: {}: program {} was never created", where, name, u[0]);
      CoreProgram& p = programs[u[0]];
      p.stages.clear();
      for (const uint32_t s : p.shaders) {
        if (shaders.count(s)) p.stages.push_back(shaders[s]);
      }
      p.attributes.clear();
      p.uniform_names.clear();
      p.uniforms.clear();  // linking resets the uniforms
      std::istringstream lines(c.data);
      std::string line;
      int n = 0;
      while (std::getline(lines, line)) {
        if (line.empty()) continue;
        LFD_REQUIRE(++n <= 4096, "{}: {}: more than 4096 interface lines", where, name);
        std::istringstream fields(line);
        std::string kind, var;
        long location = -1;
        std::string rest;
        fields >> kind >> var >> location;
        LFD_REQUIRE((kind == "attribute" || kind == "uniform") && ValidName(var) && location >= 0 && location < (1 << 20) && !(fields >> rest),
                    "{}: {}: interface line {} \"{}\"; expected \"attribute|uniform NAME LOCATION\"", where, name, n, line.substr(0, 80));
        if (kind == "attribute") p.attributes[var] = static_cast<uint32_t>(location);
        else p.uniform_names[static_cast<uint32_t>(location)] = var;
      }
      p.linked = u[1] != 0;
      p.link_version = Version();
      break;
    }
    case GlOp::kUseProgram:
      LFD_REQUIRE(u[0] == 0 || programs.count(u[0]), "{}: {}: program {} was never created", where, name, u[0]);
      program = u[0];
      break;
    case GlOp::kDeleteProgram:
      programs.erase(u[0]);
      if (program == u[0]) program = 0;
      break;
    case GlOp::kUniform: {
      LFD_REQUIRE(program != 0 && programs.count(program), "{}: {}: no program in use", where, name);
      const int components = GlUniformComponents(u[1]);
      LFD_REQUIRE(components > 0, "{}: {}: uniform type {:#x} is not one lfd takes", where, name, u[1]);
      LFD_REQUIRE(u[2] >= 1 && u[2] <= 4096 && c.data.size() == static_cast<size_t>(u[2]) * components * 4,
                  "{}: {}: {} bytes for {} values of {} components", where, name, c.data.size(), u[2], components);
      if (u[0] == 0xFFFFFFFFu) break;  // location −1: GL ignores it
      programs[program].uniforms[u[0]] = CoreUniform{u[1], u[2], c.data};
      break;
    }
    case GlOp::kActiveTexture:
      LFD_REQUIRE(u[0] >= e::kTexture0 && u[0] < e::kTexture0 + 32, "{}: {}: unit {:#x}; expected GL_TEXTURE0…31", where, name, u[0]);
      active_unit = u[0] - e::kTexture0;
      break;
    case GlOp::kBindTexture:
      LFD_REQUIRE(u[0] == e::kTexture2D, "{}: {}: target {:#x}; lfd takes GL_TEXTURE_2D", where, name, u[0]);
      if (u[1] != 0 && !textures.count(u[1])) textures[u[1]].version = Version();
      unit_textures[active_unit] = u[1];
      break;
    case GlOp::kTexImage2D: {
      CoreTexture& t = texture();
      LFD_REQUIRE(u[1] < 16, "{}: {}: level {}; expected 0…15", where, name, u[1]);
      LFD_REQUIRE(u[3] <= 16384 && u[4] <= 16384, "{}: {}: {}×{}; expected at most 16384 a side", where, name, u[3], u[4]);
      LFD_REQUIRE(GlFormatComponents(u[5]) > 0 && (u[6] == e::kUnsignedByte || u[6] == e::kFloat),
                  "{}: {}: format {:#x}, type {:#x}; lfd takes RED/RG/RGB/RGBA/BGR/BGRA in unsigned bytes or floats", where, name, u[5],
                  u[6]);
      LFD_REQUIRE(u[7] == 1 || u[7] == 2 || u[7] == 4 || u[7] == 8, "{}: {}: unpack alignment {}; expected 1, 2, 4 or 8", where, name, u[7]);
      const size_t bytes = GlImageBytes(u[3], u[4], u[5], u[6], u[7]);
      LFD_REQUIRE(c.data.empty() || c.data.size() == bytes, "{}: {}: {} bytes of pixels; a {}×{} image needs {}", where, name,
                  c.data.size(), u[3], u[4], bytes);
      CoreTextureLevel level{u[2], u[3], u[4], u[5], u[6], u[7], nullptr};
      if (keep_bytes_ && !c.data.empty()) level.bytes = std::make_shared<const std::string>(c.data);
      t.levels[u[1]] = std::move(level);
      t.version = Version();
      break;
    }
    case GlOp::kTexSubImage2D: {
      CoreTexture& t = texture();
      const auto it = t.levels.find(u[1]);
      LFD_REQUIRE(it != t.levels.end(), "{}: {}: level {} was never given an image", where, name, u[1]);
      CoreTextureLevel& l = it->second;
      LFD_REQUIRE(u[2] <= l.width && u[4] <= l.width - u[2] && u[3] <= l.height && u[5] <= l.height - u[3],
                  "{}: {}: {}×{} at ({}, {}) does not fit the {}×{} level", where, name, u[4], u[5], u[2], u[3], l.width, l.height);
      LFD_REQUIRE(u[6] == l.format && u[7] == l.type, "{}: {}: format {:#x}/{:#x}; lfd takes sub-images in the level's own ({:#x}/{:#x})",
                  where, name, u[6], u[7], l.format, l.type);
      LFD_REQUIRE(u[8] == 1 || u[8] == 2 || u[8] == 4 || u[8] == 8, "{}: {}: unpack alignment {}", where, name, u[8]);
      LFD_REQUIRE(c.data.size() == GlImageBytes(u[4], u[5], u[6], u[7], u[8]), "{}: {}: {} bytes of pixels for {}×{}", where, name,
                  c.data.size(), u[4], u[5]);
      if (keep_bytes_) {
        const size_t level_bytes = GlImageBytes(l.width, l.height, l.format, l.type, l.alignment);
        auto copy = std::make_shared<std::string>(l.bytes ? *l.bytes : std::string(level_bytes, '\0'));
        const size_t pixel = static_cast<size_t>(GlFormatComponents(l.format)) * GlTypeBytes(l.type);
        const size_t dst_row = (l.width * pixel + l.alignment - 1) / l.alignment * l.alignment;
        const size_t src_row = (u[4] * pixel + u[8] - 1) / u[8] * u[8];
        for (uint32_t y = 0; y < u[5]; ++y) {
          std::memcpy(copy->data() + (u[3] + y) * dst_row + u[2] * pixel, c.data.data() + y * src_row, u[4] * pixel);
        }
        l.bytes = std::move(copy);
      }
      t.version = Version();
      break;
    }
    case GlOp::kTexParameter:
      texture().parameters[u[1]] = u[2];
      texture().version = Version();
      break;
    case GlOp::kGenerateMipmap:
      texture().mipmaps = true;
      texture().version = Version();
      break;
    case GlOp::kDeleteTexture:
      textures.erase(u[0]);
      for (uint32_t& id : unit_textures) id = id == u[0] ? 0 : id;
      break;
    case GlOp::kDrawArrays:
      CheckDraw(CoreDraw{u[0], u[1], u[2], 0, 0, u[3], false}, where);
      break;
    case GlOp::kDrawElements:
      CheckDraw(CoreDraw{u[0], 0, u[1], u[2], u[3], u[4], true}, where);
      break;
    case GlOp::kDepthFunc:
      LFD_REQUIRE(u[0] >= 0x0200 && u[0] <= 0x0207, "{}: {}: {:#x} is not a depth function", where, name, u[0]);
      depth_func = u[0];
      break;
    case GlOp::kDepthMask: depth_mask = u[0] != 0; break;
    case GlOp::kBlendFunc:
      for (int i = 0; i < 4; ++i) {
        LFD_REQUIRE(ValidBlendFactor(u[static_cast<size_t>(i)]), "{}: {}: {:#x} is not a blend factor", where, name, u[static_cast<size_t>(i)]);
        blend_func[static_cast<size_t>(i)] = u[static_cast<size_t>(i)];
      }
      break;
    case GlOp::kCullFace:
      LFD_REQUIRE(u[0] == 0x0404 || u[0] == 0x0405 || u[0] == 0x0408, "{}: {}: {:#x}; expected GL_FRONT, GL_BACK or GL_FRONT_AND_BACK",
                  where, name, u[0]);
      cull_face = u[0];
      break;
    case GlOp::kFrontFace:
      LFD_REQUIRE(u[0] == 0x0900 || u[0] == 0x0901, "{}: {}: {:#x}; expected GL_CW or GL_CCW", where, name, u[0]);
      front_face = u[0];
      break;
    case GlOp::kBindFramebuffer:
      if (u[0] != 0x8CA8) framebuffer = u[1];  // not GL_READ_FRAMEBUFFER
      break;
    default:
      break;
  }
}

void CoreState::CheckDraw(const CoreDraw& d, const std::string& where) const {
  const char* name = d.indexed ? "glDrawElements" : "glDrawArrays";
  LFD_REQUIRE(d.mode <= 6, "{}: {}: mode {}; expected GL_POINTS…GL_TRIANGLE_FAN", where, name, d.mode);
  LFD_REQUIRE(d.count <= (1u << 28) && d.instances <= (1u << 20), "{}: {}: {} vertices × {} instances is more than lfd draws", where,
              name, d.count, d.instances);
  LFD_REQUIRE(program != 0 && programs.count(program), "{}: {}: no program in use", where, name);
  if (d.count == 0 || d.instances == 0) return;
  const CoreVertexArray& va = vertex_arrays.at(vertex_array);
  uint64_t max_vertex = static_cast<uint64_t>(d.first) + d.count - 1;
  if (d.indexed) {
    const size_t index_bytes = d.index_type == e::kUnsignedByte ? 1 : d.index_type == e::kUnsignedShort ? 2 : d.index_type == e::kUnsignedInt ? 4 : 0;
    LFD_REQUIRE(index_bytes > 0, "{}: {}: index type {:#x}; expected unsigned byte, short or int", where, name, d.index_type);
    const auto it = buffers.find(va.element_buffer);
    LFD_REQUIRE(va.element_buffer != 0 && it != buffers.end(), "{}: {}: no element buffer is bound", where, name);
    const uint64_t end = static_cast<uint64_t>(d.offset) + static_cast<uint64_t>(d.count) * index_bytes;
    LFD_REQUIRE(d.offset % index_bytes == 0 && end <= it->second.size, "{}: {}: indices at bytes {}…{} of an element buffer of {}", where,
                name, d.offset, end, it->second.size);
    max_vertex = 0;
    if (it->second.bytes) {
      const auto* p = reinterpret_cast<const uint8_t*>(it->second.bytes->data()) + d.offset;
      for (uint32_t i = 0; i < d.count; ++i) {
        uint32_t v = 0;
        std::memcpy(&v, p + i * index_bytes, index_bytes);  // little-endian
        max_vertex = std::max<uint64_t>(max_vertex, v);
      }
    }
  }
  for (size_t i = 0; i < va.attributes.size(); ++i) {
    const CoreAttribute& a = va.attributes[i];
    if (!a.enabled) continue;
    const auto it = buffers.find(a.buffer);
    LFD_REQUIRE(it != buffers.end(), "{}: {}: attribute {} reads buffer {}, which does not exist", where, name, i, a.buffer);
    if (d.indexed && !it->second.bytes && a.divisor == 0) continue;  // sizes only: the indices are not known
    const uint64_t last = a.divisor == 0 ? max_vertex : (d.instances - 1) / a.divisor;
    const uint64_t end = a.offset + last * a.Stride() + a.ElementBytes();
    LFD_REQUIRE(end <= it->second.size, "{}: {}: attribute {} reads bytes up to {} of buffer {} of {} (vertex {})", where, name, i, end,
                a.buffer, it->second.size, last);
  }
}

void CoreState::Write(GlStreamWriter* w) const {
  const auto blob = [&](GlOp op, std::initializer_list<uint32_t> u, const std::string* s) {
    w->AddBlob(op, u, s ? s->data() : nullptr, s ? s->size() : 0);
  };
  for (const auto& [id, b] : buffers) {
    w->Add(GlOp::kBindBuffer, {e::kArrayBuffer, id});
    blob(GlOp::kBufferData, {e::kArrayBuffer, 0x88E4, static_cast<uint32_t>(b.size)}, b.bytes.get());
  }
  w->Add(GlOp::kActiveTexture, {e::kTexture0});
  for (const auto& [id, t] : textures) {
    w->Add(GlOp::kBindTexture, {e::kTexture2D, id});
    for (const auto& [level, l] : t.levels) {
      blob(GlOp::kTexImage2D, {e::kTexture2D, level, l.internal_format, l.width, l.height, l.format, l.type, l.alignment}, l.bytes.get());
    }
    for (const auto& [pname, value] : t.parameters) w->Add(GlOp::kTexParameter, {e::kTexture2D, pname, value});
    if (t.mipmaps) w->Add(GlOp::kGenerateMipmap, {e::kTexture2D});
  }
  for (const auto& [id, s] : shaders) {
    w->Add(GlOp::kCreateShader, {id, s.type});
    blob(GlOp::kShaderSource, {id}, &s.source);
  }
  for (const auto& [id, p] : programs) {
    w->Add(GlOp::kCreateProgram, {id});
    // The sources the program was linked with, under its attached shaders' ids, then the
    // shaders' current sources back.
    for (size_t i = 0; i < p.shaders.size(); ++i) {
      w->Add(GlOp::kAttachShader, {id, p.shaders[i]});
      if (i < p.stages.size()) blob(GlOp::kShaderSource, {p.shaders[i]}, &p.stages[i].source);
    }
    std::string interface;
    for (const auto& [n, l] : p.attributes) interface += "attribute " + n + " " + std::to_string(l) + "\n";
    for (const auto& [l, n] : p.uniform_names) interface += "uniform " + n + " " + std::to_string(l) + "\n";
    blob(GlOp::kLinkProgram, {id, p.linked ? 1u : 0u}, &interface);
    for (size_t i = 0; i < p.shaders.size() && i < p.stages.size(); ++i) {
      if (shaders.count(p.shaders[i])) blob(GlOp::kShaderSource, {p.shaders[i]}, &shaders.at(p.shaders[i]).source);
    }
    w->Add(GlOp::kUseProgram, {id});
    for (const auto& [location, v] : p.uniforms) blob(GlOp::kUniform, {location, v.type, v.count}, &v.bytes);
  }
  for (const auto& [id, va] : vertex_arrays) {
    w->Add(GlOp::kBindVertexArray, {id});
    for (uint32_t i = 0; i < 16; ++i) {
      const CoreAttribute& a = va.attributes[i];
      if (a.buffer != 0 && buffers.count(a.buffer)) {
        w->Add(GlOp::kBindBuffer, {e::kArrayBuffer, a.buffer});
        w->Add(GlOp::kVertexAttribPointer, {i, a.size, a.type, a.flags, a.stride, a.offset});
      }
      w->Add(a.enabled ? GlOp::kEnableVertexAttribArray : GlOp::kDisableVertexAttribArray, {i});
      if (a.divisor) w->Add(GlOp::kVertexAttribDivisor, {i, a.divisor});
    }
    if (buffers.count(va.element_buffer)) w->Add(GlOp::kBindBuffer, {e::kElementArrayBuffer, va.element_buffer});
  }
  w->Add(GlOp::kBindVertexArray, {vertex_array});
  for (const auto& [target, id] : bound_buffers) w->Add(GlOp::kBindBuffer, {target, buffers.count(id) ? id : 0});
  for (uint32_t i = 0; i < 32; ++i) {
    if (unit_textures[i] == 0 || !textures.count(unit_textures[i])) continue;
    w->Add(GlOp::kActiveTexture, {e::kTexture0 + i});
    w->Add(GlOp::kBindTexture, {e::kTexture2D, unit_textures[i]});
  }
  w->Add(GlOp::kActiveTexture, {e::kTexture0 + active_unit});
  w->Add(GlOp::kUseProgram, {programs.count(program) ? program : 0});
  w->Add(depth_test ? GlOp::kEnable : GlOp::kDisable, {e::kDepthTest});
  w->Add(blend ? GlOp::kEnable : GlOp::kDisable, {e::kBlend});
  w->Add(cull ? GlOp::kEnable : GlOp::kDisable, {e::kCullFace});
  w->Add(GlOp::kDepthFunc, {depth_func});
  w->Add(GlOp::kDepthMask, {depth_mask ? 1u : 0u});
  w->Add(GlOp::kBlendFunc, {blend_func[0], blend_func[1], blend_func[2], blend_func[3]});
  w->Add(GlOp::kCullFace, {cull_face});
  w->Add(GlOp::kFrontFace, {front_face});
  w->Add(GlOp::kBindFramebuffer, {0x8D40, framebuffer});
}

}  // namespace lfd
