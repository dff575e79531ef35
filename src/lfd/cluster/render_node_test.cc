#include "lfd/cluster/render_node.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <zlib.h>

#include "lfd/capture/rig_json.h"
#include "lfd/cluster/frame_transport.h"
#include "lfd/cluster/live_run.h"
#include "lfd/cluster/node_testing.h"
#include "lfd/cluster/transport_testing.h"
#include "lfd/display/display_json.h"
#include "lfd/retarget/retarget_function.h"
#include "lfd/util/error.h"
#include "lfd/util/log.h"
#include "lfd/util/testing.h"
#include "lfd/util/timer.h"

namespace lfd {
namespace {

using std::chrono::milliseconds;

using Tiny = lfd::testing::TinyNode;
using lfd::testing::RandomCameras;

TEST(RenderNode, EveryFrameOverIpcRendersExactlyWhatDirectConversionGives) {
  const Tiny t;
  const int node = 1;
  RenderNode render_node(t.display, node, t.rig, t.display_from_world);
  // The reference: the same conversion without any transport.
  const ConversionTable table = ConversionTable::Build({&t.display, &t.rig, t.display_from_world},
                                                       render_node.first_module(), render_node.last_module());
  const GatherPlan direct(table, t.rig);
  const std::string endpoint = lfd::testing::IpcEndpoint("node");
  FramePublisherOptions po;
  po.send_high_water_mark = 100;
  FramePublisher pub(endpoint, po);
  FrameSubscriber sub(endpoint, "display");
  FrameCodingOptions lossless;
  lossless.codec = FrameCodec::kPng;
  lfd::testing::JoinStream(pub, sub, EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 0), ~uint64_t{0}, 0, lossless));
  const int frames = 20;
  for (int f = 0; f < frames; ++f) pub.Publish(EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, f), f, f, lossless));
  int rendered = 0;
  for (int f = 0; f < frames; ++f) {
    const auto m = sub.Receive(milliseconds(2000));
    ASSERT_TRUE(m.has_value()) << "frame " << f << " lost";
    ASSERT_EQ(m->frame_id, static_cast<uint64_t>(f));
    NodeFrameTimings timings;
    Timer wall;
    const std::vector<cv::Mat> modules = *render_node.Render(*m, &timings);
    const double wall_s = wall.ElapsedSeconds();
    const std::vector<cv::Mat> cams = RandomCameras(t.rig, f);
    ASSERT_EQ(modules.size(), 2u);
    double lit = 0;
    for (int k = 0; k < 2; ++k) {
      cv::Mat expected;
      direct.Convert(render_node.first_module() + k, cams, &expected);
      EXPECT_EQ(cv::norm(modules[static_cast<size_t>(k)], expected, cv::NORM_INF), 0.0) << "frame " << f << " module " << k;
      lit += cv::countNonZero(expected.reshape(1)) / static_cast<double>(expected.total() * 3);
    }
    EXPECT_GT(lit / 2, 0.3) << "the modules should read the cameras, not be black";
    // Both stages were timed (a PNG frame takes time to decode), and within the call's own time.
    EXPECT_GT(timings.decode_s, 0.0);
    EXPECT_GT(timings.convert_s, 0.0);
    EXPECT_LE(timings.decode_s + timings.convert_s, wall_s);
    ++rendered;
  }
  EXPECT_EQ(rendered, frames);
  EXPECT_EQ(sub.rejected(), 0u);
}

TEST(RenderNode, FramesPastTheDeadlineAreNeverShown) {
  const Tiny t;
  RenderNode node(t.display, 0, t.rig, t.display_from_world);
  const std::string endpoint = lfd::testing::IpcEndpoint("late");
  FramePublisherOptions po;
  po.send_high_water_mark = 100;
  FramePublisher pub(endpoint, po);
  FrameSubscriber sub(endpoint, "display");
  const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch()).count();
  lfd::testing::JoinStream(pub, sub, EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 0), 1000, now, FrameCodingOptions()));
  // Three frames captured a second ago, then two fresh ones.
  for (int f = 0; f < 3; ++f) pub.Publish(EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, f), f, now - 1'000'000'000, FrameCodingOptions()));
  const int64_t fresh = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::steady_clock::now().time_since_epoch()).count();
  for (int f = 3; f < 5; ++f) pub.Publish(EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, f), f, fresh, FrameCodingOptions()));
  NodeRunOptions o;
  o.newest = false;
  o.idle_timeout = milliseconds(500);
  o.deadline = milliseconds(400);
  const NodeReport r = RunNode(node, sub, o);
  EXPECT_EQ(r.late, 3u);
  EXPECT_EQ(r.rendered, 2u);
}

// A node set up from the control channel's configuration alone renders what one set up from
// the files does.
TEST(RenderNode, TheControlChannelsConfigurationIsEnough) {
  const Tiny t;
  const NodeSetup setup = NodeSetupFromConfiguration(NodeConfiguration(t.display_json, t.rig, t.display_from_world));
  RenderNode from_files(t.display, 2, t.rig, t.display_from_world);
  RenderNode from_control(setup.display, 2, setup.rig, setup.display_from_world);
  const FrameMessage m = EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 5), 5, 0, FrameCodingOptions());
  const auto a = *from_files.Render(m), b = *from_control.Render(m);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(cv::norm(a[k], b[k], cv::NORM_INF), 0.0);
  EXPECT_THROW(NodeSetupFromConfiguration({{"display", 3}}), InputError);
}

// An all-in-focus node converts through the retargeting function its frames carry: exactly
// what the converter given that function directly makes.
TEST(RenderNode, AllInFocusNodesConvertThroughTheFramesRetargeting) {
  const Tiny t;
  RenderNodeOptions o;
  o.all_in_focus = true;
  o.placed_for_retarget = true;
  RenderNode node(t.display, 1, t.rig, t.display_from_world, o);
  const RetargetResult linear =
      MakeRetarget(RetargetMode::kLinear, t.display, MakeRetargetRanges(t.display, -300.0, 300.0), std::nullopt, {});
  FrameMessage m = EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 2), 2, 0, FrameCodingOptions{FrameCodec::kPng, 90});
  m.retarget_json = linear.retarget.ToJson().dump();
  const std::vector<cv::Mat> modules = *node.Render(m);
  EXPECT_EQ(node.retargeted(), 1u);
  AllInFocusConverter direct({&t.display, &t.rig, t.display_from_world}, node.first_module(), node.last_module(), {});
  direct.SetRetarget(linear.retarget);
  direct.Prepare(RandomCameras(t.rig, 2));
  for (int k = 0; k < 2; ++k) {
    DepthSweepResult r;
    direct.Convert(node.first_module() + k, &r);
    EXPECT_EQ(cv::norm(modules[static_cast<size_t>(k)], r.colour, cv::NORM_INF), 0.0) << "module " << k;
  }
  // A node placed as the capture, not as the front end's retargeting, refuses such frames by name.
  RenderNodeOptions unplaced;
  unplaced.all_in_focus = true;
  RenderNode wrong(t.display, 1, t.rig, t.display_from_world, unplaced);
  try {
    wrong.Render(m);
    ADD_FAILURE() << "rendered a retargeted frame in the wrong placement";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--control"), std::string::npos) << e.what();
  }
  // A broken function is named.
  m.retarget_json = "{\"format\": 3}";
  EXPECT_THROW(node.Render(m), InputError);
}

TEST(RenderNode, AFrameWithoutTheRigsCamerasIsRefusedByName) {
  const Tiny t;
  RenderNode node(t.display, 0, t.rig, t.display_from_world);
  FrameMessage m = EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 3), 3, 0, FrameCodingOptions());
  m.parts.pop_back();
  EXPECT_THROW(node.Render(m), InputError);
  EXPECT_THROW(RenderNode(t.display, 9, t.rig, t.display_from_world), InputError);
}


// A node goes on past frames it cannot show — a whole-cameras layout with unknown keys and sizes
// [[1e308,-1]] (rendered before), a PNG part declaring 100000×100000 (a raw OpenCV assertion
// before, naming no camera) — each counted as failed and logged by name, libpng silent, and
// renders the good frame after them.
TEST(RenderNode, ANodeRefusesBadLayoutsAndOversizedPartsByNameAndGoesOn) {
  const Tiny t;
  RenderNode node(t.display, 1, t.rig, t.display_from_world);
  const std::string endpoint = lfd::testing::IpcEndpoint("bad-layouts");
  FramePublisherOptions po;
  po.send_high_water_mark = 100;
  FramePublisher pub(endpoint, po);
  FrameSubscriber sub(endpoint, "display");
  const FrameCodingOptions png{FrameCodec::kPng, 90};
  lfd::testing::JoinStream(pub, sub, EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 0), ~uint64_t{0}, 0, png));
  FrameMessage bad_layout = EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 1), 1, 0, png);
  bad_layout.layout_json = R"({"kind": "cameras", "rig": "tiny", "sizes": [[1e308, -1]], "wat": true})";
  FrameMessage huge = EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 2), 2, 0, png);
  std::string& bytes = huge.parts[1].bytes;
  for (int k = 0; k < 4; ++k) bytes[16 + static_cast<size_t>(k)] = bytes[20 + static_cast<size_t>(k)] = static_cast<char>(100000u >> (24 - 8 * k));
  const uint32_t crc = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(bytes.data() + 12), 17));
  for (int k = 0; k < 4; ++k) bytes[29 + static_cast<size_t>(k)] = static_cast<char>(crc >> (24 - 8 * k));
  pub.Publish(bad_layout);
  pub.Publish(huge);
  pub.Publish(EncodeMultiviewFrame(t.rig, RandomCameras(t.rig, 3), 3, 0, png));
  NodeRunOptions o;
  o.frames = 1;
  o.newest = false;  // every frame, so that each bad one is seen
  o.idle_timeout = milliseconds(60000);
  InitLogging(Verbosity::kNormal);  // the node's log to stderr, as lfd node has it
  ::testing::internal::CaptureStderr();
  const NodeReport r = RunNode(node, sub, o);
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.failed, 2u) << log;
  EXPECT_EQ(r.rendered, 1u);
  EXPECT_EQ(r.last_frame, 3u);
  EXPECT_NE(log.find("frame 1 layout: wat: unknown field"), std::string::npos) << log;
  EXPECT_NE(log.find("frame 2: camera cam001 png part declares a 100000×100000 image, expected 64×48"), std::string::npos) << log;
  EXPECT_EQ(log.find("libpng"), std::string::npos) << log;
}

}  // namespace
}  // namespace lfd
