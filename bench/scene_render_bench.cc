// The ray tracer on module rays of the `default` scene for lfd72 (issue 3): shaded primary
// rays per second on all cores, with and without generating the rays, and a whole display.
#include <benchmark/benchmark.h>

#include "lfd/display/display_geometry.h"
#include "lfd/display/display_json.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

struct Fixture {
  Display display = LoadDisplayPreset("lfd72");
  Scene scene = MakeBuiltinScene("default");
  RayTracer tracer{scene, DisplayFromWorld(scene, display)};
  std::vector<Ray> module_rays;  // module 36, precomputed
  Fixture() {
    const ModuleProjection& m = display.module(36);
    for (int v = 0; v < m.height(); ++v)
      for (int u = 0; u < m.width(); ++u)
        if (auto r = RenderingRayOfPixel(display, 36, Eigen::Vector2d(u + 0.5, v + 0.5))) module_rays.push_back(*r);
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

// Trace + shade only: precomputed rays of one module, 32-ray batches over all cores.
void BM_TraceShadedRays(benchmark::State& state) {
  Fixture& f = Get();
  const int64_t n = static_cast<int64_t>(f.module_rays.size());
  std::vector<Hit> hits(f.module_rays.size());
  for (auto _ : state) {
    ParallelFor(n, 800, [&](int64_t begin, int64_t end, int) {
      f.tracer.Trace(f.module_rays.data() + begin, static_cast<int>(end - begin), hits.data() + begin);
    });
    benchmark::DoNotOptimize(hits.data());
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(n * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["threads"] = NumThreads();
  state.counters["triangles"] = static_cast<double>(f.tracer.triangle_count());
}

// A whole module image as `lfd scene render-display` makes it: rendering rays, trace, shade,
// colour and depth images.
void BM_RenderModule(benchmark::State& state) {
  Fixture& f = Get();
  SetNumThreads(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(RenderModule(f.tracer, f.display, 36).colour.data);
  state.counters["rays_per_s"] = benchmark::Counter(800.0 * 600.0 * state.iterations(), benchmark::Counter::kIsRate);
  SetNumThreads(0);
}

// The ground truth's module image: s×s rays a pixel averaged (PixelSampling), both cores.
// Against BM_RenderModule/threads:2 it costs s² + (s even) traces of the same rays.
void BM_RenderModuleSampled(benchmark::State& state) {
  Fixture& f = Get();
  const PixelSampling sampling{static_cast<int>(state.range(0))};
  for (auto _ : state) benchmark::DoNotOptimize(RenderModule(f.tracer, f.display, 36, {}, sampling).colour.data);
  const int rays_a_pixel = sampling.per_axis * sampling.per_axis + (sampling.per_axis % 2 == 0 ? 1 : 0);
  state.counters["rays_per_s"] =
      benchmark::Counter(800.0 * 600.0 * rays_a_pixel * state.iterations(), benchmark::Counter::kIsRate);
}

// All 72 modules of lfd72 (34.6 M rays), images kept one at a time.
void BM_RenderWholeDisplay(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    for (int m = 0; m < f.display.num_modules(); ++m) {
      benchmark::DoNotOptimize(RenderModule(f.tracer, f.display, m).colour.data);
    }
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(72.0 * 800.0 * 600.0 * state.iterations(), benchmark::Counter::kIsRate);
}

// Building the BVH of the scene (done once per animation frame).
void BM_BuildScene(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    RayTracer tracer(f.scene, DisplayFromWorld(f.scene, f.display), 3);
    benchmark::DoNotOptimize(&tracer);
  }
}

BENCHMARK(BM_TraceShadedRays)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderModule)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderModuleSampled)->ArgName("per_axis")->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderWholeDisplay)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_BuildScene)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
