// Plain light field conversion (issue 5): one render node's work — 4 lfd72 modules of
// 800×600 from the 18 linear18 cameras (640×480) — by our table gather, by our on-the-fly
// path, and by a straightforward OpenCV implementation of the same conversion (per module,
// cv::remap from each of the two cameras plus a weighted add), in one run. Also the table
// build time for the whole of lfd72.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "bench/node_capture.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

using bench::kFirst;
using bench::kLast;

struct Fixture : bench::NodeCapture {
  ConversionTable table = ConversionTable::Build(geometry, kFirst, kLast);
  // The OpenCV baseline's inputs: per module, two maps into the cameras stacked vertically and
  // the two weight images.
  struct RemapModule {
    cv::Mat map_x[2], map_y[2], weight[2];
  };
  std::vector<RemapModule> remap;
  Fixture() {
    const int h = rig.cameras[0].height;
    for (int m = kFirst; m < kLast; ++m) {
      RemapModule r;
      const int w = table.width(m), hh = table.height(m);
      for (int k = 0; k < 2; ++k) {
        r.map_x[k].create(hh, w, CV_32F);
        r.map_y[k].create(hh, w, CV_32F);
        r.weight[k].create(hh, w, CV_32F);
      }
      const auto& entries = table.entries(m);
      for (int y = 0; y < hh; ++y) {
        for (int x = 0; x < w; ++x) {
          const ConversionEntry& e = entries[static_cast<size_t>(y) * w + x];
          for (int k = 0; k < 2; ++k) {
            // OpenCV's pixel centres are integers: lfd position − ½.
            r.map_x[k].at<float>(y, x) = e.empty() ? -10.f : e.u[k] / 16.0f - 0.5f;
            r.map_y[k].at<float>(y, x) = e.empty() ? -10.f : e.v[k] / 16.0f - 0.5f + e.camera[k] * h;
            const float w0 = e.weight0 / 65535.0f;
            r.weight[k].at<float>(y, x) = e.empty() ? 0.f : (k == 0 ? w0 : 1.0f - w0);
          }
        }
      }
      remap.push_back(std::move(r));
    }
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_NodeConversionTable(benchmark::State& state) {
  Fixture& f = Get();
  // A node keeps its four module images from frame to frame.
  std::vector<cv::Mat> out(kLast - kFirst);
  for (auto _ : state) {
    for (int m = kFirst; m < kLast; ++m) {
      ConvertModule(f.table, m, f.cameras, &out[static_cast<size_t>(m - kFirst)]);
      benchmark::DoNotOptimize(out[static_cast<size_t>(m - kFirst)].data);
    }
  }
}

void BM_NodeConversionPlan(benchmark::State& state) {
  Fixture& f = Get();
  const GatherPlan plan(f.table, f.rig);
  std::vector<cv::Mat> out(kLast - kFirst);
  for (auto _ : state) {
    for (int m = kFirst; m < kLast; ++m) {
      plan.Convert(m, f.cameras, &out[static_cast<size_t>(m - kFirst)]);
      benchmark::DoNotOptimize(out[static_cast<size_t>(m - kFirst)].data);
    }
  }
}

void BM_NodeConversionTableFreshImages(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    for (int m = kFirst; m < kLast; ++m) benchmark::DoNotOptimize(ConvertModule(f.table, m, f.cameras).data);
  }
}

void BM_NodeConversionOnTheFly(benchmark::State& state) {
  Fixture& f = Get();
  const EntryComputer computer(f.geometry);
  for (auto _ : state) {
    for (int m = kFirst; m < kLast; ++m) {
      benchmark::DoNotOptimize(ConvertModuleOnTheFly(computer, f.display, m, f.cameras).data);
    }
  }
}

void BM_NodeConversionOpenCvRemap(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    cv::Mat stacked;
    cv::vconcat(f.cameras, stacked);  // once per frame for the node
    for (const auto& r : f.remap) {
      cv::Mat a, b, out;
      cv::remap(stacked, a, r.map_x[0], r.map_y[0], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      cv::remap(stacked, b, r.map_x[1], r.map_y[1], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      cv::blendLinear(a, b, r.weight[0], r.weight[1], out);
      benchmark::DoNotOptimize(out.data);
    }
  }
}

void BM_BuildTableWholeDisplay(benchmark::State& state) {
  Fixture& f = Get();
  for (auto _ : state) {
    const ConversionTable t = ConversionTable::Build(f.geometry, 0, f.display.num_modules());
    benchmark::DoNotOptimize(t.bytes());
    state.counters["table_MB"] = static_cast<double>(t.bytes()) / 1e6;
  }
}

BENCHMARK(BM_NodeConversionTable)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NodeConversionPlan)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NodeConversionTableFreshImages)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NodeConversionOnTheFly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_NodeConversionOpenCvRemap)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildTableWholeDisplay)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace lfd

BENCHMARK_MAIN();
