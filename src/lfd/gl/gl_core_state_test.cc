#include "lfd/gl/gl_core_state.h"

#include <cstring>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lfd/gl/gl_replay.h"
#include "lfd/gl/gl_stream.h"
#include "lfd/gl/shader_draws.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;
namespace e = gl_enum;

constexpr uint32_t kMat4 = 0x8B5C, kStatic = 0x88E4;

void Blob(GlStreamWriter& w, GlOp op, std::initializer_list<uint32_t> u, const std::string& data) {
  w.AddBlob(op, u, data.data(), data.size());
}
template <typename T>
std::string Bytes(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

// What a core-profile program's first frame records: shaders, a program and its interface, a
// vertex array of two buffers (positions, indices), a uniform, a texture, an indexed draw.
void CoreSetUp(GlStreamWriter& w) {
  w.Add(GlOp::kCreateShader, {1, e::kVertexShader});
  Blob(w, GlOp::kShaderSource, {1}, "#version 330 core\nin vec3 p;\nuniform mat4 m;\nvoid main() { gl_Position = m * vec4(p, 1.0); }\n");
  w.Add(GlOp::kCreateShader, {2, e::kFragmentShader});
  Blob(w, GlOp::kShaderSource, {2}, "#version 330 core\nuniform sampler2D t;\nout vec4 c;\nvoid main() { c = texture(t, vec2(0.5)); }\n");
  w.Add(GlOp::kCreateProgram, {3});
  w.Add(GlOp::kAttachShader, {3, 1});
  w.Add(GlOp::kAttachShader, {3, 2});
  Blob(w, GlOp::kLinkProgram, {3, 1}, "attribute p 0\nuniform m 0\nuniform t 1\n");
  w.Add(GlOp::kBindVertexArray, {4});
  w.Add(GlOp::kBindBuffer, {e::kArrayBuffer, 5});
  Blob(w, GlOp::kBufferData, {e::kArrayBuffer, kStatic, 36}, Bytes(std::vector<float>{0, 0, -5, 1, 0, -5, 0, 1, -5}));
  w.Add(GlOp::kVertexAttribPointer, {0, 3, e::kFloat, 0, 12, 0});
  w.Add(GlOp::kEnableVertexAttribArray, {0});
  w.Add(GlOp::kBindBuffer, {e::kElementArrayBuffer, 6});
  Blob(w, GlOp::kBufferData, {e::kElementArrayBuffer, kStatic, 6}, Bytes(std::vector<uint16_t>{0, 1, 2}));
  w.Add(GlOp::kUseProgram, {3});
  std::vector<float> identity(16, 0.0f);
  for (int i = 0; i < 4; ++i) identity[static_cast<size_t>(5 * i)] = 1;
  Blob(w, GlOp::kUniform, {0, kMat4, 1}, Bytes(identity));
  w.Add(GlOp::kActiveTexture, {e::kTexture0});
  w.Add(GlOp::kBindTexture, {e::kTexture2D, 7});
  Blob(w, GlOp::kTexImage2D, {e::kTexture2D, 0, 0x8051, 3, 2, e::kRgb, e::kUnsignedByte, 1}, std::string(18, '\x40'));
  w.Add(GlOp::kEnable, {e::kDepthTest});
}

std::string Text(const GlStreamWriter& w) { return std::string(w.bytes().begin(), w.bytes().end()); }

GlStreamWriter CoreStream() {
  GlStreamWriter w;
  w.Add(GlOp::kFrameBegin, {0});
  CoreSetUp(w);
  w.Add(GlOp::kDrawElements, {4, 3, e::kUnsignedShort, 0, 1});
  w.Add(GlOp::kFrameEnd);
  // Frame 1 moves a vertex and redraws; frame 2 changes a texel and the uniform, and redraws twice.
  w.Add(GlOp::kFrameBegin, {1});
  w.Add(GlOp::kBindBuffer, {e::kArrayBuffer, 5});
  Blob(w, GlOp::kBufferSubData, {e::kArrayBuffer, 24}, Bytes(std::vector<float>{0, 2, -6}));
  w.Add(GlOp::kDrawElements, {4, 3, e::kUnsignedShort, 0, 1});
  w.Add(GlOp::kFrameEnd);
  w.Add(GlOp::kFrameBegin, {2});
  Blob(w, GlOp::kTexSubImage2D, {e::kTexture2D, 0, 1, 1, 1, 1, e::kRgb, e::kUnsignedByte, 1}, std::string("\xff\x00\x80", 3));
  std::vector<float> scaled(16, 0.0f);
  for (int i = 0; i < 4; ++i) scaled[static_cast<size_t>(5 * i)] = i == 3 ? 1.0f : 2.0f;
  Blob(w, GlOp::kUniform, {0, kMat4, 1}, Bytes(scaled));
  w.Add(GlOp::kDrawArrays, {4, 0, 3, 2});
  w.Add(GlOp::kDrawElements, {4, 3, e::kUnsignedShort, 0, 1});
  w.Add(GlOp::kFrameEnd);
  return w;
}

TEST(GlCoreState, CoreFramesParseAndReplayInOrder) {
  const std::vector<GlFrame> frames = ParseGlStream(Text(CoreStream()), "core.lfdgl");
  ASSERT_EQ(frames.size(), 3u);
  const EyeFrame f2 = ReplayEyeFrame(frames, 2);
  EXPECT_TRUE(f2.HasShaderDraws());
  EXPECT_EQ(f2.ShaderTriangleCount(), 3u);  // two instances of one triangle, then one
  EXPECT_TRUE(f2.triangles.empty());
  ASSERT_TRUE(f2.core_start);
  // The state at frame 2's start has frame 1's vertex and frame 0's texel.
  const CoreBuffer& vertices = f2.core_start->buffers.at(5);
  float y = 0;
  std::memcpy(&y, vertices.bytes->data() + 28, 4);
  EXPECT_EQ(y, 2.0f);
  EXPECT_EQ(f2.core_start->textures.at(7).levels.at(0).bytes->at(12), '\x40');
  // Replaying frame 2's commands changes the texel (row 1 of a 3-wide RGB image, tight rows).
  CoreState s = *f2.core_start;
  for (const GlCommand& c : f2.core_commands) s.Apply(c, "test");
  EXPECT_EQ(s.textures.at(7).levels.at(0).bytes->substr(12, 3), std::string("\xff\x00\x80", 3));
  EXPECT_EQ(s.programs.at(3).uniforms.at(0).bytes.size(), 64u);
  EXPECT_EQ(s.programs.at(3).uniform_names.at(1), "t");
  EXPECT_TRUE(s.depth_test);
}

TEST(GlCoreState, BadCoreStreamsAreRefusedByName) {
  const auto refused = [](const std::function<void(GlStreamWriter&)>& body, const std::string& says) {
    GlStreamWriter w;
    w.Add(GlOp::kFrameBegin, {0});
    body(w);
    w.Add(GlOp::kFrameEnd);
    try {
      ParseGlStream(Text(w), "bad.lfdgl");
      ADD_FAILURE() << "accepted; expected: " << says;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(says));
      EXPECT_THAT(e.what(), HasSubstr("bad.lfdgl: frame 0, record at byte"));
    }
  };
  refused([](GlStreamWriter& w) { Blob(w, GlOp::kBufferData, {e::kArrayBuffer, kStatic, 4}, "abcd"); },
          "glBufferData: no buffer is bound to target 0x8892");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kCreateProgram, {3}); w.Add(GlOp::kAttachShader, {3, 9}); }, "shader 9 was never created");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kUseProgram, {7}); }, "glUseProgram: program 7 was never created");
  refused([](GlStreamWriter& w) { Blob(w, GlOp::kShaderSource, {4}, "x"); }, "glShaderSource: shader 4 was never created");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kBindTexture, {0x8513, 1}); }, "lfd takes GL_TEXTURE_2D");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kVertexAttribPointer, {0, 3, e::kFloat, 0, 12, 0}); }, "no GL_ARRAY_BUFFER is bound");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kEnableVertexAttribArray, {16}); }, "attribute 16 is not within 0…15");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kDrawArrays, {4, 0, 3, 1}); }, "glDrawArrays: no program in use");
  refused([](GlStreamWriter& w) { CoreSetUp(w); w.Add(GlOp::kDrawArrays, {4, 0, 4, 1}); }, "attribute 0 reads bytes up to 48 of buffer 5 of 36");
  refused([](GlStreamWriter& w) { CoreSetUp(w); w.Add(GlOp::kDrawElements, {4, 6, e::kUnsignedShort, 0, 1}); },
          "indices at bytes 0…12 of an element buffer of 6");
  refused([](GlStreamWriter& w) { CoreSetUp(w); w.Add(GlOp::kDrawElements, {4, 3, 0x1406, 0, 1}); }, "index type 0x1406");
  refused([](GlStreamWriter& w) { CoreSetUp(w); Blob(w, GlOp::kUniform, {0, kMat4, 1}, std::string(60, '\0')); },
          "60 bytes for 1 values of 16 components");
  refused([](GlStreamWriter& w) { CoreSetUp(w); Blob(w, GlOp::kUniform, {0, 0x8B5E, 1}, std::string(4, '\0')); },
          "uniform type 0x8b5e is not one lfd takes");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kCreateProgram, {3}); Blob(w, GlOp::kLinkProgram, {3, 1}, "attribute p\n"); },
          "interface line 1 \"attribute p\"");
  refused([](GlStreamWriter& w) { w.Add(GlOp::kCreateProgram, {3}); Blob(w, GlOp::kLinkProgram, {3, 1}, "uniform a;b 1\n"); },
          "expected \"attribute|uniform NAME LOCATION\"");
  refused([](GlStreamWriter& w) { CoreSetUp(w); Blob(w, GlOp::kBufferSubData, {e::kArrayBuffer, 30}, "12345678"); },
          "glBufferSubData: bytes 30…38 of a buffer of 36");
  refused([](GlStreamWriter& w) { CoreSetUp(w); Blob(w, GlOp::kTexImage2D, {e::kTexture2D, 0, 0x8051, 3, 2, e::kRgb, e::kUnsignedByte, 4}, std::string(18, 'x')); },
          "18 bytes of pixels; a 3×2 image needs 21");  // rows padded to 4
  refused([](GlStreamWriter& w) { CoreSetUp(w); Blob(w, GlOp::kTexSubImage2D, {e::kTexture2D, 0, 2, 0, 2, 1, e::kRgb, e::kUnsignedByte, 1}, "123456"); },
          "2×1 at (2, 0) does not fit the 3×2 level");
  refused([](GlStreamWriter& w) { CoreSetUp(w); w.Add(GlOp::kBlendFunc, {1, 0x1234, 1, 0}); }, "0x1234 is not a blend factor");
  // A blob whose length does not fill its record.
  GlStreamWriter w;
  w.Add(GlOp::kFrameBegin, {0});
  w.Add(GlOp::kCreateShader, {1, e::kVertexShader});
  Blob(w, GlOp::kShaderSource, {1}, "abc");
  w.Add(GlOp::kFrameEnd);
  std::string bytes = Text(w);
  const size_t at = bytes.find("abc");
  bytes[at - 4] = 5;  // the blob says 5 bytes; 3 follow
  try {
    ParseGlStream(bytes, "blob.lfdgl");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("glShaderSource: a blob of 5 bytes in a 11-byte payload"));
  }
  // Every cut of a good core stream is refused but at its frame boundaries.
  const std::string good = Text(CoreStream());
  int accepted = 0;
  for (size_t n = 9; n < good.size(); ++n) {
    try {
      ParseGlStream(good.substr(0, n), "cut.lfdgl");
      ++accepted;
    } catch (const InputError&) {
    }
  }
  EXPECT_EQ(accepted, 2);  // after frames 0 and 1
}

// One frame sent alone with the state before it (the live stream) carries the same core state.
TEST(GlCoreState, AFrameWithItsStateSnapshotHasTheSameCoreState) {
  const std::vector<GlFrame> frames = ParseGlStream(Text(CoreStream()), "core.lfdgl");
  GlStateTracker tracker;
  tracker.Advance(frames[0]);
  tracker.Advance(frames[1]);
  GlStreamWriter alone;
  alone.Add(GlOp::kFrameBegin, {2});
  tracker.WriteState(&alone);
  for (const GlCommand& c : frames[2].commands) alone.AddCommand(c);
  alone.Add(GlOp::kFrameEnd);
  const EyeFrame a = ReplayEyeFrame(frames, 2);
  const EyeFrame b = ReplayEyeFrame(ParseGlStream(Text(alone), "alone.lfdgl"), 0);
  CoreState sa = *a.core_start, sb = *b.core_start;
  for (const GlCommand& c : a.core_commands) sa.Apply(c, "a");
  for (const GlCommand& c : b.core_commands) sb.Apply(c, "b");
  ASSERT_EQ(sa.buffers.size(), sb.buffers.size());
  for (const auto& [id, buffer] : sa.buffers) EXPECT_EQ(*buffer.bytes, *sb.buffers.at(id).bytes) << "buffer " << id;
  EXPECT_EQ(*sa.textures.at(7).levels.at(0).bytes, *sb.textures.at(7).levels.at(0).bytes);
  EXPECT_EQ(sa.programs.at(3).uniforms.at(0).bytes, sb.programs.at(3).uniforms.at(0).bytes);
  EXPECT_EQ(sa.programs.at(3).stages.size(), 2u);
  EXPECT_EQ(sb.programs.at(3).stages[0].source, sa.programs.at(3).stages[0].source);
  EXPECT_EQ(sb.programs.at(3).attributes, sa.programs.at(3).attributes);
  EXPECT_EQ(sb.vertex_arrays.at(4).element_buffer, 6u);
  EXPECT_EQ(sb.vertex_arrays.at(4).attributes[0].buffer, 5u);
  EXPECT_TRUE(sb.vertex_arrays.at(4).attributes[0].enabled);
  EXPECT_EQ(sb.program, 3u);
  EXPECT_EQ(sb.vertex_array, 4u);
  EXPECT_TRUE(sb.depth_test);
  EXPECT_EQ(b.ShaderTriangleCount(), a.ShaderTriangleCount());
}

TEST(ShaderDraws, RewritesMainAndKeepsTheVersionAndExtensionsFirst) {
  const std::string v = ShaderDraws::RewriteVertexShader(
      "#version 330 core\n#extension GL_ARB_explicit_attrib_location : enable\nin vec3 p;\nvoid main ()\n{ gl_Position = vec4(p, 1.0); }\n");
  EXPECT_EQ(v.rfind("#version 330 core\n#extension GL_ARB_explicit_attrib_location : enable\n", 0), 0u);
  EXPECT_THAT(v, HasSubstr("void lfd_program_main()\n{ gl_Position"));
  EXPECT_THAT(v, HasSubstr("#line 3\nin vec3 p;"));  // the program's own line numbers in errors
  EXPECT_THAT(v, HasSubstr("gl_Position = lfd_module_position("));
  const std::string f = ShaderDraws::RewriteFragmentShader("#version 150\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n");
  EXPECT_THAT(f, HasSubstr("lfd_out_z = lfd_z;"));
  EXPECT_THAT(f, HasSubstr("void lfd_program_main() { c = vec4(1.0); }"));
  const auto message = [](const std::string& source) {
    try {
      ShaderDraws::RewriteVertexShader(source);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(message("void main() {}"), HasSubstr("the vertex shader has no #version line"));
  EXPECT_THAT(message("#version 120\nvoid main() {}"), HasSubstr("is GLSL 120; lfd rewrites GLSL 1.50 or later"));
  EXPECT_THAT(message("#version 330\nvoid start() {}"), HasSubstr("has no main()"));
}

}  // namespace
}  // namespace lfd
