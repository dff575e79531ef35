// The OpenGL path (docs/gl.md "Speed"): what recording a frame costs the program, and the back
// end's re-rendering per module on Mesa (llvmpipe here). Frames: glxgears' first frame (its set-up
// and display lists) and a later one, from the fuzz seed fuzz/corpus/gl_stream/.
#include <benchmark/benchmark.h>

#include "lfd/display/display_json.h"
#include "lfd/gl/gl_replay.h"
#include "lfd/gl/gl_stream.h"
#include "lfd/gl/module_renderer.h"

#include <cmath>

namespace lfd {
namespace {

const std::vector<GlFrame>& Gears() {
  static const std::vector<GlFrame> frames = ReadGlStream(std::string(LFD_SOURCE_DIR) + "/fuzz/corpus/gl_stream/glxgears_frame0.lfdgl");
  return frames;
}

// Every call of glxgears' first frame written into the stream, as the wrapper does.
void BM_RecordFrame(benchmark::State& state) {
  const GlFrame& frame = Gears()[0];
  GlStreamWriter writer;
  for (auto _ : state) {
    writer.Clear(false);
    writer.Add(GlOp::kFrameBegin, {0});
    for (const GlCommand& c : frame.commands) {
      if (c.op == GlOp::kUnsupported) continue;
      writer.Add(c.op, {c.u[0], c.u[1], c.u[2], c.u[3]},
                 {c.f[0], c.f[1], c.f[2], c.f[3], c.f[4], c.f[5], c.f[6], c.f[7], c.f[8], c.f[9], c.f[10], c.f[11], c.f[12], c.f[13], c.f[14], c.f[15]});
    }
    writer.Add(GlOp::kFrameEnd);
    benchmark::DoNotOptimize(writer.bytes().data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(frame.commands.size()));
  state.SetLabel(std::to_string(frame.commands.size()) + " calls");
}
BENCHMARK(BM_RecordFrame);

void BM_ReplayEyeFrame(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ReplayEyeFrame(Gears(), 0));
}
BENCHMARK(BM_ReplayEyeFrame)->Unit(benchmark::kMicrosecond);

// A frame re-rendered for one node of lfd72 (4 modules of 800×600: 34–37) or the whole display (72).
void RenderModulesOf(benchmark::State& state, const EyeFrame& frame) {
  static const Display display = LoadDisplayPreset("lfd72");
  ModuleRenderer renderer(display);
  renderer.SetFrame(frame);
  const int modules = static_cast<int>(state.range(0));
  for (auto _ : state) {
    for (int m = 0; m < modules; ++m) benchmark::DoNotOptimize(renderer.Render(modules == 4 ? 34 + m : m));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(renderer.renderer());
}

void BM_RenderModules(benchmark::State& state) { RenderModulesOf(state, ReplayEyeFrame(Gears(), 0)); }
BENCHMARK(BM_RenderModules)->Arg(4)->Arg(72)->Unit(benchmark::kMillisecond)->UseRealTime();

// A core-profile frame like tests/gl_core_model_app's: GLSL 3.30 shaders, a k × k grid of
// textured quads bent into a half cylinder (2k² triangles) drawn indexed and instanced twice,
// a 256 × 256 RGB texture, one model-view-projection uniform; the first frame uploads it all.
std::vector<GlFrame> CoreFrames(int k) {
  GlStreamWriter w;
  const auto blob = [&](GlOp op, std::initializer_list<uint32_t> u, const std::string& data) { w.AddBlob(op, u, data.data(), data.size()); };
  w.Add(GlOp::kFrameBegin, {0});
  w.Add(GlOp::kViewport, {0, 0, 320, 240});
  w.Add(GlOp::kCreateShader, {1, gl_enum::kVertexShader});
  blob(GlOp::kShaderSource, {1},
       "#version 330 core\nlayout(location = 0) in vec3 position;\nlayout(location = 1) in vec2 uv;\nlayout(location = 2) in vec3 offset;\n"
       "uniform mat4 mvp;\nout vec2 v_uv;\nvoid main() { v_uv = uv; gl_Position = mvp * vec4(position + offset, 1.0); }\n");
  w.Add(GlOp::kCreateShader, {2, gl_enum::kFragmentShader});
  blob(GlOp::kShaderSource, {2},
       "#version 330 core\nin vec2 v_uv;\nuniform sampler2D image;\nout vec4 colour;\nvoid main() { colour = texture(image, v_uv); }\n");
  w.Add(GlOp::kCreateProgram, {3});
  w.Add(GlOp::kAttachShader, {3, 1});
  w.Add(GlOp::kAttachShader, {3, 2});
  blob(GlOp::kLinkProgram, {3, 1}, "attribute position 0\nattribute uv 1\nattribute offset 2\nuniform mvp 0\nuniform image 1\n");
  std::vector<float> v;
  std::vector<uint32_t> idx;
  for (int i = 0; i <= k; ++i) {
    for (int j = 0; j <= k; ++j) {
      const double a = M_PI * (i / static_cast<double>(k) - 0.5);
      v.insert(v.end(), {static_cast<float>(0.6 * std::sin(a)), static_cast<float>(j / static_cast<double>(k) - 0.5),
                         static_cast<float>(0.6 * std::cos(a)), static_cast<float>(i) / k, static_cast<float>(j) / k});
      if (i < k && j < k) {
        const auto c = static_cast<uint32_t>(i * (k + 1) + j);
        idx.insert(idx.end(), {c, c + static_cast<uint32_t>(k + 1), c + 1, c + 1, c + static_cast<uint32_t>(k + 1), c + static_cast<uint32_t>(k + 2)});
      }
    }
  }
  const std::string vertices(reinterpret_cast<const char*>(v.data()), v.size() * 4), indices(reinterpret_cast<const char*>(idx.data()), idx.size() * 4);
  const std::vector<float> offsets = {-0.7f, 0, 0, 0.7f, 0, 0};
  w.Add(GlOp::kBindVertexArray, {4});
  w.Add(GlOp::kBindBuffer, {gl_enum::kArrayBuffer, 5});
  blob(GlOp::kBufferData, {gl_enum::kArrayBuffer, 0x88E4, static_cast<uint32_t>(vertices.size())}, vertices);
  w.Add(GlOp::kVertexAttribPointer, {0, 3, gl_enum::kFloat, 0, 20, 0});
  w.Add(GlOp::kVertexAttribPointer, {1, 2, gl_enum::kFloat, 0, 20, 12});
  w.Add(GlOp::kEnableVertexAttribArray, {0});
  w.Add(GlOp::kEnableVertexAttribArray, {1});
  w.Add(GlOp::kBindBuffer, {gl_enum::kArrayBuffer, 6});
  blob(GlOp::kBufferData, {gl_enum::kArrayBuffer, 0x88E4, 24}, std::string(reinterpret_cast<const char*>(offsets.data()), 24));
  w.Add(GlOp::kVertexAttribPointer, {2, 3, gl_enum::kFloat, 0, 0, 0});
  w.Add(GlOp::kEnableVertexAttribArray, {2});
  w.Add(GlOp::kVertexAttribDivisor, {2, 1});
  w.Add(GlOp::kBindBuffer, {gl_enum::kElementArrayBuffer, 7});
  blob(GlOp::kBufferData, {gl_enum::kElementArrayBuffer, 0x88E4, static_cast<uint32_t>(indices.size())}, indices);
  std::string texels(256 * 256 * 3, '\0');
  for (size_t i = 0; i < texels.size(); ++i) texels[i] = static_cast<char>(((i / 3 % 256) / 32 + (i / 768) / 32) % 2 ? 230 : 40 + i % 3 * 60);
  w.Add(GlOp::kActiveTexture, {gl_enum::kTexture0});
  w.Add(GlOp::kBindTexture, {gl_enum::kTexture2D, 8});
  blob(GlOp::kTexImage2D, {gl_enum::kTexture2D, 0, 0x8051, 256, 256, gl_enum::kRgb, gl_enum::kUnsignedByte, 1}, texels);
  w.Add(GlOp::kTexParameter, {gl_enum::kTexture2D, 0x2801, 0x2601});  // linear
  w.Add(GlOp::kUseProgram, {3});
  const Eigen::Matrix4f mvp = (Eigen::Matrix4f() << 2.4f, 0, 0, 0, 0, 3.2f, 0, 0, 0, 0, -1.1f, -2.1f, 0, 0, -1, 0).finished() *
                              (Eigen::Matrix4f() << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, -4, 0, 0, 0, 1).finished();
  blob(GlOp::kUniform, {0, 0x8B5C, 1}, std::string(reinterpret_cast<const char*>(mvp.data()), 64));
  w.Add(GlOp::kEnable, {gl_enum::kDepthTest});
  w.Add(GlOp::kClear, {0x4100});
  w.Add(GlOp::kDrawElements, {4, static_cast<uint32_t>(idx.size()), gl_enum::kUnsignedInt, 0, 2});
  w.Add(GlOp::kFrameEnd);
  return ParseGlStream(std::string(w.bytes().begin(), w.bytes().end()), "core bench");
}

void BM_ReplayCoreFrame(benchmark::State& state) {
  const std::vector<GlFrame> frames = CoreFrames(32);
  for (auto _ : state) benchmark::DoNotOptimize(ReplayEyeFrame(frames, 0));
}
BENCHMARK(BM_ReplayCoreFrame)->Unit(benchmark::kMicrosecond);

// The core frame (k = 32: 4,096 triangles a frame) for a node of lfd72 and the whole display.
void BM_RenderCoreModules(benchmark::State& state) { RenderModulesOf(state, ReplayEyeFrame(CoreFrames(32), 0)); }
BENCHMARK(BM_RenderCoreModules)->Arg(4)->Arg(72)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
