// The display emulator (issue 4): emulated views per second at lfd72's 2D-equivalent
// resolution (1066×600) from its 72 module images, on all cores; and the s(z) blur model.
#include <benchmark/benchmark.h>

#include "lfd/display/display_json.h"
#include "lfd/emulate/blur_model.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/metrics.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

struct Fixture {
  Display display = LoadDisplayPreset("lfd72");
  Scene scene = MakeBuiltinScene("default");
  RayTracer tracer{scene, DisplayFromWorld(scene, display)};
  ModuleImages images;
  RenderedImage pinhole;
  Fixture() {
    for (int m = 0; m < display.num_modules(); ++m) images.images.push_back(RenderModule(tracer, display, m).colour);
    pinhole = RenderView(tracer, display, display.observer(), 1066, 600);
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_EmulateView(benchmark::State& state) {
  Fixture& f = Get();
  SetNumThreads(static_cast<int>(state.range(0)));
  const Emulator emulator(f.display);
  double x = -300;
  for (auto _ : state) {
    benchmark::DoNotOptimize(emulator.Render(f.images, Eigen::Vector3d(x, 0, 2500)).image.data);
    x = x > 300 ? -300 : x + 7.3;  // a moving eye, as in the viewer
  }
  state.counters["views_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  SetNumThreads(0);
}

void BM_BlurModel(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) benchmark::DoNotOptimize(ApplyDepthBlur(f.pinhole.colour, f.pinhole.depth, f.display).data);
  state.counters["views_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_CompareImages(benchmark::State& state) {
  Fixture& f = Get();
  const cv::Mat other = f.pinhole.colour + cv::Scalar(3, 3, 3);
  for (auto _ : state) benchmark::DoNotOptimize(CompareImages(f.pinhole.colour, other).ssim);
}

BENCHMARK(BM_EmulateView)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BlurModel)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CompareImages)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
