// The OpenGL path (docs/gl.md "Speed"): what recording a frame costs the program, and the back
// end's re-rendering per module on Mesa (llvmpipe here). Frames: glxgears' first frame (its set-up
// and display lists) and a later one, from the fuzz seed fuzz/corpus/gl_stream/.
#include <benchmark/benchmark.h>

#include "lfd/display/display_json.h"
#include "lfd/gl/gl_replay.h"
#include "lfd/gl/gl_stream.h"
#include "lfd/gl/module_renderer.h"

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

// One node of lfd72 (4 modules of 800×600), and the whole display (72), re-rendered.
void BM_RenderModules(benchmark::State& state) {
  static const Display display = LoadDisplayPreset("lfd72");
  const EyeFrame frame = ReplayEyeFrame(Gears(), 0);
  ModuleRenderer renderer(display);
  renderer.SetFrame(frame);
  const int modules = static_cast<int>(state.range(0));
  for (auto _ : state) {
    for (int m = 0; m < modules; ++m) benchmark::DoNotOptimize(renderer.Render(modules == 4 ? 34 + m : m));
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(renderer.renderer());
}
BENCHMARK(BM_RenderModules)->Arg(4)->Arg(72)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
