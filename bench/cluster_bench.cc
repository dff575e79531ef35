// The live cluster's per-frame work (docs/cluster.md, docs/performance.md), on node 8 of lfd72
// (modules 34–37) and the 18 linear18 cameras of `default`: the front end's coding of one
// frame for four nodes' streams, and one node's decoding + conversion of its stream — whole
// cameras as JPEG (the peer: the thesis' front end, 4.5.1) against the reduced streams.
#include <benchmark/benchmark.h>

#include <memory>

#include "bench/node_capture.h"
#include "lfd/cluster/render_node.h"
#include "lfd/cluster/stream_coding.h"

namespace lfd::bench {
namespace {

const NodeCapture& Capture() {
  static const NodeCapture capture;
  return capture;
}

constexpr int kNode = 8;  // modules 34–37

StreamCodingOptions Coding(StreamReduction reduction, FrameCodec codec) {
  StreamCodingOptions o;
  o.reduction = reduction;
  o.codec = codec;
  o.h264.preset = "veryfast";
  return o;
}

// Coding one frame: every stream (one for whole cameras or the display, one per node for
// nodes 6–9 — four nodes' worth) from the cameras, as the front end does.
void BM_FrontEndCodeFrame(benchmark::State& state, StreamReduction reduction, FrameCodec codec) {
  const NodeCapture& c = Capture();
  std::vector<StreamPlan> plans = PlanStreams(&c.display, c.rig, c.geometry.display_from_world, reduction, 10);
  if (reduction == StreamReduction::kNode) plans.erase(plans.begin(), plans.begin() + 6);  // nodes 6–9
  std::vector<std::unique_ptr<StreamEncoder>> encoders;
  for (const StreamPlan& p : plans) encoders.push_back(std::make_unique<StreamEncoder>(c.rig, p, Coding(reduction, codec), 1));
  uint64_t frame = 0;
  double bytes = 0;
  for (auto _ : state) {
    for (auto& e : encoders) {
      const FrameMessage m = e->Encode(c.cameras, frame, 0);
      for (const FramePart& p : m.parts) bytes += static_cast<double>(p.bytes.size());
    }
    ++frame;
  }
  state.counters["KB_per_frame"] = bytes / 1e3 / static_cast<double>(frame);
  state.counters["streams"] = static_cast<double>(encoders.size());
}
BENCHMARK_CAPTURE(BM_FrontEndCodeFrame, whole_jpeg, StreamReduction::kNone, FrameCodec::kJpeg)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FrontEndCodeFrame, display_jpeg, StreamReduction::kDisplay, FrameCodec::kJpeg)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FrontEndCodeFrame, four_nodes_jpeg, StreamReduction::kNode, FrameCodec::kJpeg)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FrontEndCodeFrame, four_nodes_h264, StreamReduction::kNode, FrameCodec::kH264)->Unit(benchmark::kMillisecond);

// One node's frame: decode its stream's message and convert its four modules. The messages
// are coded once (H.264: a stream of 30 frames, decoded in order, looped at keyframes).
void BM_NodeFrame(benchmark::State& state, StreamReduction reduction, FrameCodec codec) {
  const NodeCapture& c = Capture();
  const std::vector<StreamPlan> plans = PlanStreams(&c.display, c.rig, c.geometry.display_from_world, reduction, 10);
  const StreamPlan& plan = reduction == StreamReduction::kNode ? plans[kNode] : plans[0];
  StreamCodingOptions o = Coding(reduction, codec);
  o.h264.gop = 30;
  StreamEncoder encoder(c.rig, plan, o, 1);
  std::vector<FrameMessage> messages;
  for (int f = 0; f < (codec == FrameCodec::kH264 ? 30 : 1); ++f) messages.push_back(encoder.Encode(c.cameras, f, 0));
  RenderNode node(c.display, kNode, c.rig, c.geometry.display_from_world);
  size_t i = 0;
  for (auto _ : state) {
    FrameMessage m = messages[i % messages.size()];
    m.frame_id = i++;  // in order; every 30th a keyframe
    const auto modules = node.Render(m);
    benchmark::DoNotOptimize(modules);
  }
  double bytes = 0;
  for (const FrameMessage& m : messages) bytes += static_cast<double>(EncodeFrameMessage(m).size());
  state.counters["KB_per_frame"] = bytes / 1e3 / static_cast<double>(messages.size());  // H.264: over a GOP
}
BENCHMARK_CAPTURE(BM_NodeFrame, whole_jpeg, StreamReduction::kNone, FrameCodec::kJpeg)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NodeFrame, node_jpeg, StreamReduction::kNode, FrameCodec::kJpeg)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_NodeFrame, node_h264, StreamReduction::kNode, FrameCodec::kH264)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lfd::bench

BENCHMARK_MAIN();
