// Display and camera geometry: how fast module pixels become rendering rays (the per-pixel
// work under every display render and conversion table), the inverse lookup the emulator
// uses, and distorted camera projection.
#include <benchmark/benchmark.h>

#include <random>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_geometry.h"
#include "lfd/display/display_json.h"
#include "lfd/util/json.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

// The lfd72 modules re-listed with projection matrices and cubic warps, as a calibrated
// display would be (exercises the warp inversion).
Display CalibratedLfd72() {
  const Display base = LoadDisplayPreset("lfd72");
  nlohmann::json list = nlohmann::json::array();
  for (int i = 0; i < base.num_modules(); ++i) {
    const auto& p = base.module(i).pixel_from_display();
    nlohmann::json rows = nlohmann::json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({p(r, 0), p(r, 1), p(r, 2), p(r, 3)});
    list.push_back({{"resolution", {800, 600}},
                    {"projection", rows},
                    {"warp", {{"u", {0, 0.8, 0.1, 0.3, -0.2, 0.1, 0.4, 0, -0.1, 0}},
                              {"v", {0, 0.1, -0.6, 0, 0.2, 0.3, 0, 0.1, 0, -0.2}}}}});
  }
  const nlohmann::json j = {{"name", "lfd72-calibrated"},
                            {"screen", {{"width_mm", 1593.9}, {"height_mm", 896.6}}},
                            {"modules", {{"list", list}}},
                            {"observer", {{"distance_mm", 2500.0}}}};
  return DisplayFromJson(JsonValue::Parse(j.dump(), "bench"));
}

int64_t TraceModule(const Display& display, int module) {
  const ModuleProjection& m = display.module(module);
  int64_t valid = 0;
  for (int v = 0; v < m.height(); ++v) {
    for (int u = 0; u < m.width(); ++u) {
      const auto ray = RenderingRayOfPixel(display, module, Eigen::Vector2d(u + 0.5, v + 0.5));
      if (ray) {
        benchmark::DoNotOptimize(ray->direction);
        ++valid;
      }
    }
  }
  return valid;
}

void BM_RenderingRaysOneModule(benchmark::State& state, const Display& display) {
  int64_t rays = 0;
  for (auto _ : state) rays += TraceModule(display, display.num_modules() / 2);
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}

void BM_RenderingRaysWholeDisplay(benchmark::State& state, const Display& display) {
  int64_t rays = 0;
  for (auto _ : state) {
    std::vector<int64_t> per_module(static_cast<size_t>(display.num_modules()));
    ParallelFor(display.num_modules(), 1, [&](int64_t begin, int64_t end, int) {
      for (int64_t m = begin; m < end; ++m) per_module[m] = TraceModule(display, static_cast<int>(m));
    });
    for (int64_t n : per_module) rays += n;
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["threads"] = NumThreads();
}

void BM_ModulesReachingEye(benchmark::State& state) {
  const Display display = LoadDisplayPreset("lfd72");
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> x(-790, 790), y(-440, 440);
  const Eigen::Vector3d eye(200, 0, 2500);
  int64_t lookups = 0;
  for (auto _ : state) {
    const Eigen::Vector3d s(x(rng), y(rng), 0);
    benchmark::DoNotOptimize(ModulesReachingEye(display, s, eye, 2));
    ++lookups;
  }
  state.counters["lookups_per_s"] = benchmark::Counter(static_cast<double>(lookups), benchmark::Counter::kIsRate);
}

void BM_CameraProjectDistorted(benchmark::State& state) {
  Rig rig = LoadRigPreset("linear18");
  Camera cam = rig.cameras[9];
  cam.distortion = {-0.2, 0.05, 0.001, -0.001, 0.01, 0, 0, 0};
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Eigen::Vector3d> points(4096);
  for (auto& p : points) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  int64_t n = 0;
  for (auto _ : state) {
    for (const auto& p : points) benchmark::DoNotOptimize(cam.Project(p));
    n += static_cast<int64_t>(points.size());
  }
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}

const Display& Lfd72() {
  static const Display d = LoadDisplayPreset("lfd72");
  return d;
}
const Display& Calibrated() {
  static const Display d = CalibratedLfd72();
  return d;
}

BENCHMARK_CAPTURE(BM_RenderingRaysOneModule, lfd72, Lfd72())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderingRaysOneModule, lfd72_calibrated, Calibrated())->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderingRaysWholeDisplay, lfd72, Lfd72())->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ModulesReachingEye);
BENCHMARK(BM_CameraProjectDistorted);

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
