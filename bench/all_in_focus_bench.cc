// All-in-focus conversion (issue 10): one render node's work — 4 lfd72 modules of 800×600 from
// the 18 linear18 cameras (640×480) — per stage and whole; the brute-force reference with the
// same cost (a full-resolution sweep of every plane); and OpenCV's StereoSGBM on the adjacent
// camera pairs (peer b), in one run.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <optional>

#include "bench/node_capture.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/lightfield/sweep_kernels.h"
#include "lfd/retarget/capture_retarget.h"
#include "lfd/util/timer.h"

namespace lfd {
namespace {

using bench::kFirst;
using bench::kLast;
using Fixture = bench::NodeCapture;

Fixture& Get() {
  static Fixture f;
  return f;
}

AllInFocusOptions BruteForce() {
  AllInFocusOptions o;
  o.sweep.levels = 1;
  o.sweep.finest_level = 0;
  return o;
}

// Per frame: every camera's Gaussian, luminance and census pyramids (shared by the node's modules).
void BM_AllInFocusPyramids(benchmark::State& state) {
  Fixture& f = Get();
  AllInFocusConverter converter(f.geometry, kFirst, kFirst + 1, AllInFocusOptions());
  for (auto _ : state) converter.Prepare(f.cameras);
}
BENCHMARK(BM_AllInFocusPyramids)->Unit(benchmark::kMillisecond)->UseRealTime();

// One module's sweep and colour on prepared pyramids; arg 1: the brute-force reference.
void BM_AllInFocusModule(benchmark::State& state) {
  Fixture& f = Get();
  AllInFocusConverter converter(f.geometry, kFirst, kFirst + 1, state.range(0) ? BruteForce() : AllInFocusOptions());
  converter.PlanAll();  // the static part, once per node
  converter.Prepare(f.cameras);
  DepthSweepResult result;
  for (auto _ : state) {
    converter.Convert(kFirst, &result);
    benchmark::DoNotOptimize(result.colour.data);
  }
}
BENCHMARK(BM_AllInFocusModule)->ArgName("brute_force")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The colour step alone (four cameras' bilinear samples at a given depth per ray), one module.
void BM_AllInFocusColour(benchmark::State& state) {
  Fixture& f = Get();
  AllInFocusConverter converter(f.geometry, kFirst, kFirst + 1, AllInFocusOptions());
  converter.PlanAll();
  converter.Prepare(f.cameras);
  DepthSweepResult result;
  converter.Convert(kFirst, &result);
  cv::Mat colour;
  for (auto _ : state) {
    converter.ColourAtDepth(kFirst, result.depth, &colour);
    benchmark::DoNotOptimize(colour.data);
  }
}
BENCHMARK(BM_AllInFocusColour)->Unit(benchmark::kMillisecond)->UseRealTime();

// The cost kernel alone (arg: 0 portable, 1 AVX2, 2 AVX-512): sixteen neighbouring rays, each
// seen by four neighbouring cameras at neighbouring pixels, swept over 128 planes (each plane
// shifts the cameras' pixels as a disparity would) on the node's level-0 images. Its
// candidates per second are the rate the whole sweep would reach with no bookkeeping.
void BM_SweepCostKernel(benchmark::State& state) {
  const SweepIsa isa = static_cast<SweepIsa>(state.range(0));
  if (isa > BestSweepIsa()) {
    state.SkipWithError("this processor lacks the instruction set");
    return;
  }
  Fixture& f = Get();
  CameraPyramids pyramids;
  pyramids.Build(f.rig, f.cameras, DepthSweepOptions());
  const SweepImages& images = pyramids.images(0);
  const SweepCostTables tables(1.0, 10.0, 1.0, 16.0);
  SweepLanes lanes;
  lanes.slots = 4;
  for (int l = 0; l < kSweepLanes; ++l) {
    lanes.Clear(l);
    for (int s = 0; s < 4; ++s) {
      const float u = 200.0f + l + 3.0f * s, v = 240.0f;
      const float a[3] = {u, v, 1.0f}, step[3] = {40.0f * (s - 1.5f), 0.0f, 0.0f};
      lanes.Set(l, s, 7 + s, 1.0f - 0.2f * s, a, step);
    }
  }
  SweepLanesLayout layout;
  layout.Fill(lanes, images);
  alignas(64) float cost[kSweepLanes];
  int64_t candidates = 0;
  for (auto _ : state) {
    for (int k = 0; k < 128; ++k) {
      for (int l = 0; l < kSweepLanes; ++l) lanes.t[l] = k / 127.0f;
      SweepCosts(isa, lanes, layout, images, tables, 0xffff, cost);
      benchmark::DoNotOptimize(cost[0]);
    }
    candidates += 128 * kSweepLanes;
  }
  state.counters["candidates_per_s"] = benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SweepCostKernel)->ArgName("isa")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// A node's frame: pyramids once, then its four modules (the 5 frames/s target: ≤ 200 ms).
// A node's frames with `options`; the first frame (the scene's depth range and the plans, once
// per node) before the clock.
void RunNode(benchmark::State& state, const AllInFocusOptions& options) {
  Fixture& f = Get();
  AllInFocusConverter converter(f.geometry, kFirst, kLast, options);
  converter.PlanAll();
  converter.Prepare(f.cameras);
  DepthSweepResult result;
  DepthSweepTimings timings;
  double pyramids_s = 0, rays = 0, interpolated = 0;
  for (auto _ : state) {
    Timer timer;
    converter.Prepare(f.cameras);
    pyramids_s += timer.ElapsedSeconds();
    for (int m = kFirst; m < kLast; ++m) {
      converter.Convert(m, &result, &timings);
      benchmark::DoNotOptimize(result.colour.data);
      rays += static_cast<double>(result.depth.total());
      interpolated += static_cast<double>(result.interpolated_rays);
    }
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  // The per-stage split (ms per frame), like the thesis' GPU split (4.5.2).
  const double n = static_cast<double>(state.iterations());
  state.counters["pyramids_ms"] = 1e3 * pyramids_s / n;
  for (int l = 0; l < converter.options().sweep.levels; ++l)
    state.counters["level" + std::to_string(l) + "_ms"] = 1e3 * timings.level_s[l] / n;
  state.counters["subplane_colour_ms"] = 1e3 * timings.final_s / n;
  // Candidates (ray × depth plane) a frame and per second of the frame: how far the kernel's
  // rate (BM_SweepCostKernel) is from the whole sweep's; the kernel's calls a frame and how
  // many of each call's sixteen lanes had a candidate, per level.
  SweepWork work = timings.final_work;
  for (int l = 0; l < converter.options().sweep.levels; ++l) {
    const SweepWork& w = timings.level_work[l];
    work += w;
    state.counters["level" + std::to_string(l) + "_lanes_busy"] =
        static_cast<double>(w.candidates) / std::max<double>(1.0, static_cast<double>(w.kernel_calls));
  }
  state.counters["candidates_per_frame"] = static_cast<double>(work.candidates) / n;
  state.counters["kernel_calls_per_frame"] = static_cast<double>(work.kernel_calls) / n;
  state.counters["candidates_per_s"] = benchmark::Counter(static_cast<double>(work.candidates), benchmark::Counter::kIsRate);
  state.counters["planes"] = converter.planes();
  state.counters["interpolated_share"] = interpolated / rays;  // smooth_interpolation: rays not searched
  state.counters["depth_min_mm"] = converter.depth_min_mm();
}

void BM_AllInFocusNode(benchmark::State& state) { RunNode(state, AllInFocusOptions()); }
BENCHMARK(BM_AllInFocusNode)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The same with the display's comfortable range in planes evenly in z (the sweep before issue
// 27's scene range and inverse depth), in the same run for the ratio.
void BM_AllInFocusNodeDisplayRange(benchmark::State& state) {
  AllInFocusOptions o;
  o.scene_range = false;
  o.inverse_depth = false;
  RunNode(state, o);
}
BENCHMARK(BM_AllInFocusNodeDisplayRange)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The same with level 0 interpolating where the coarse level agrees (smooth_interpolation).
void BM_AllInFocusNodeInterpolated(benchmark::State& state) {
  AllInFocusOptions o;
  o.sweep.smooth_interpolation = true;
  RunNode(state, o);
}
BENCHMARK(BM_AllInFocusNodeInterpolated)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// The front end's adaptive retargeting function from one frame's cameras (thesis 4.5.1), the
// `default` capture placed at the screen-filling scale: arg 1, CaptureRetargeter (three
// quarter-size views from half-size cameras, plans kept; what lfd frontend and cluster run
// use); arg 0, the three full-resolution module sweeps with plans made per frame
// (RetargetFromCapture, a still's analysis).
void BM_FrontEndRetarget(benchmark::State& state) {
  Fixture& f = Get();
  const CaptureRetargetGeometry g = MakeCaptureRetargetGeometry(f.display, f.rig, f.scene.roi,
                                                                f.scene.behind_screen_fraction,
                                                                f.scene.placement_pitch_deg);
  const RetargetOptions options;
  std::optional<CaptureRetargeter> quick;
  if (state.range(0)) quick.emplace(g, DepthSweepOptions());
  for (auto _ : state) {
    const RetargetResult r = quick ? quick->Retarget(RetargetMode::kAdaptive, f.cameras, options)
                                   : RetargetFromCapture(RetargetMode::kAdaptive, g, f.cameras, DepthSweepOptions(), options);
    benchmark::DoNotOptimize(r.retarget.map().ys().data());
  }
}
BENCHMARK(BM_FrontEndRetarget)->ArgName("quick")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same node frame through a retargeting function (the front end's adaptive one for this
// capture, placed as lfd frontend --retarget places it): the radial form's plans are built
// once, and a new function per frame costs only its σ per plane.
void BM_AllInFocusNodeRetargeted(benchmark::State& state) {
  Fixture& f = Get();
  const CaptureRetargetGeometry g = MakeCaptureRetargetGeometry(f.display, f.rig, f.scene.roi,
                                                                f.scene.behind_screen_fraction,
                                                                f.scene.placement_pitch_deg);
  CaptureRetargeter retargeter(g, DepthSweepOptions());
  const DepthRetarget function = retargeter.Retarget(RetargetMode::kAdaptive, f.cameras, RetargetOptions()).retarget;
  AllInFocusConverter converter({&f.display, &f.rig, g.placed_from_world}, kFirst, kLast, AllInFocusOptions());
  converter.SetRetarget(function);
  converter.PlanAll();
  DepthSweepResult result;
  for (auto _ : state) {
    converter.SetRetarget(function);  // what a node does with each frame's function
    converter.Prepare(f.cameras);
    for (int m = kFirst; m < kLast; ++m) {
      converter.Convert(m, &result);
      benchmark::DoNotOptimize(result.colour.data);
    }
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AllInFocusNodeRetargeted)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// Peer (b): OpenCV's semi-global matcher on the 17 adjacent camera pairs of the rig, set up as
// its documentation suggests for speed (MODE_SGBM_3WAY, grey images, a matcher made once).
void BM_StereoSgbmAdjacentPairs(benchmark::State& state) {
  Fixture& f = Get();
  std::vector<cv::Mat> gray(f.cameras.size());
  for (size_t i = 0; i < f.cameras.size(); ++i) cv::cvtColor(f.cameras[i], gray[i], cv::COLOR_BGR2GRAY);
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 0, 10, 100, 2,
                                                        cv::StereoSGBM::MODE_SGBM_3WAY);
  cv::Mat disparity;
  for (auto _ : state) {
    for (size_t i = 0; i + 1 < gray.size(); ++i) {
      sgbm->compute(gray[i], gray[i + 1], disparity);
      benchmark::DoNotOptimize(disparity.data);
    }
  }
}
BENCHMARK(BM_StereoSgbmAdjacentPairs)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
