// Depth retargeting speed (docs/performance.md): the exact spring solver against the general
// active-set QP on the same 64-cluster problems, and one frame's whole retargeting — saliency
// from the central and two lateral 800×600 module views, then the solve.
#include <benchmark/benchmark.h>

#include <numeric>
#include <random>

#include "lfd/display/display_json.h"
#include "lfd/retarget/active_set_qp.h"
#include "lfd/retarget/retarget_function.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/renderers.h"
#include "lfd/display/placement.h"

namespace lfd {
namespace {

std::vector<SpringProblem> Problems(int n, int count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> k(0.001, 1.0);
  std::vector<SpringProblem> out;
  for (int i = 0; i < count; ++i) {
    SpringProblem p;
    p.rest_lengths.assign(static_cast<size_t>(n), 2000.0 / n);  // a deep scene's even clusters
    for (int c = 0; c < n; ++c) p.stiffness.push_back(k(rng) * k(rng));
    p.total = 1000.0;
    p.min_length = 0.25 * p.total / n;
    out.push_back(p);
  }
  return out;
}

void BM_SpringSolverExact(benchmark::State& state) {
  const auto problems = Problems(static_cast<int>(state.range(0)), 64);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SolveSprings(problems[i++ % problems.size()]).lengths.data());
  }
  state.SetLabel("exact KKT breakpoints");
}
BENCHMARK(BM_SpringSolverExact)->Arg(16)->Arg(64)->Unit(benchmark::kMicrosecond);

void BM_SpringSolverActiveSet(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto problems = Problems(n, 64);
  size_t i = 0;
  double iterations = 0;
  for (auto _ : state) {
    const SpringProblem& p = problems[i++ % problems.size()];
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd c(n);
    for (int k = 0; k < n; ++k) {
      G(k, k) = p.stiffness[static_cast<size_t>(k)];
      c(k) = -p.stiffness[static_cast<size_t>(k)] * p.rest_lengths[static_cast<size_t>(k)];
    }
    const ActiveSetQpResult r = SolveQpActiveSet(
        G, c, Eigen::MatrixXd::Ones(1, n), Eigen::VectorXd::Constant(1, p.total), Eigen::MatrixXd::Identity(n, n),
        Eigen::VectorXd::Constant(n, p.min_length), Eigen::VectorXd::Constant(n, p.total / n));
    iterations += r.iterations;
    benchmark::DoNotOptimize(r.x.data());
  }
  state.counters["iterations"] = iterations / static_cast<double>(state.iterations());
  state.SetLabel("general primal active-set QP (dense KKT per iteration)");
}
BENCHMARK(BM_SpringSolverActiveSet)->Arg(16)->Arg(64)->Unit(benchmark::kMicrosecond);

// One front-end frame: saliency of three lfd72 module views (800×600, ray-traced once outside
// the clock) and the adaptive solve.
void BM_RetargetFrame(benchmark::State& state) {
  const Display d = LoadDisplayPreset("lfd72");
  const Scene scene = MakeBuiltinScene("default");
  const Sim3d placed = PlacedFromWorld(scene, d);
  const auto [far, near] = RoiDepthRange(scene.roi, placed);
  const RetargetRanges ranges = MakeRetargetRanges(d, far, near);
  const RayTracer tracer(scene, placed);
  std::vector<SaliencyView> views;
  for (int m : SaliencyModules(d)) {
    RenderedImage r = RenderModule(tracer, d, m);
    views.push_back({r.colour, r.depth});
  }
  const RetargetOptions options;
  for (auto _ : state) {
    const DepthSaliency s = MeasureSaliency(views, ranges.scene_far, ranges.scene_near, d.observer().z(), options.saliency);
    const RetargetResult r = MakeRetarget(RetargetMode::kAdaptive, d, ranges, s, options);
    benchmark::DoNotOptimize(r.retarget.map().ys().data());
  }
  state.SetLabel("saliency of 3 × 800×600 views + adaptive solve");
}
BENCHMARK(BM_RetargetFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
