#include "lfd/cluster/stream_coding.h"

#include <gtest/gtest.h>

#include <functional>

#include <opencv2/imgproc.hpp>
#include <zlib.h>

#include "lfd/cluster/node_testing.h"

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using Tiny = lfd::testing::TinyNode;
using lfd::testing::RandomCameras;

// Frames of one scene, slowly brightening: random frames would each be a scene cut, which x264
// codes as a keyframe.
std::vector<cv::Mat> Video(const Rig& rig, int frame) {
  std::vector<cv::Mat> out = RandomCameras(rig, 0);
  for (cv::Mat& im : out) im += cv::Scalar::all(frame);
  return out;
}

size_t Bytes(const FrameMessage& m) { return EncodeFrameMessage(m).size(); }

// Lossless reduced streams convert to exactly what the whole cameras do: every pixel a node's
// modules read is sent (masks hold the whole bilinear footprint).
TEST(StreamCoding, ReducedStreamsConvertExactlyAndCarryLess) {
  const Tiny t;
  StreamCodingOptions o;
  o.codec = FrameCodec::kPng;
  const std::vector<cv::Mat> cams = RandomCameras(t.rig, 3);
  StreamEncoder whole(t.rig, PlanStreams(&t.display, t.rig, t.display_from_world, StreamReduction::kNone, 0)[0], o, 1);
  const size_t whole_bytes = Bytes(whole.Encode(cams, 0, 0));
  o.reduction = StreamReduction::kNode;
  std::vector<StreamPlan> plans = PlanStreams(&t.display, t.rig, t.display_from_world, StreamReduction::kNode, 0);
  ASSERT_EQ(plans.size(), 4u);
  o.reduction = StreamReduction::kDisplay;
  const size_t display_bytes =
      Bytes(StreamEncoder(t.rig, PlanStreams(&t.display, t.rig, t.display_from_world, StreamReduction::kDisplay, 0)[0], o, 1)
                .Encode(cams, 0, 0));
  EXPECT_LT(display_bytes, whole_bytes);
  o.reduction = StreamReduction::kNode;
  for (int node = 0; node < 4; ++node) {
    ASSERT_EQ(plans[static_cast<size_t>(node)].stream, NodeStreamName(StreamReduction::kNode, node));
    StreamEncoder enc(t.rig, plans[static_cast<size_t>(node)], o, 1);
    const FrameMessage m = enc.Encode(cams, 7, 0);
    EXPECT_EQ(m.stream, "node/" + std::to_string(node));
    EXPECT_LT(Bytes(m), display_bytes) << "node " << node;
    StreamDecoder dec(t.rig);
    const std::optional<std::vector<cv::Mat>> back = dec.Decode(DecodeFrameMessage(EncodeFrameMessage(m)));
    ASSERT_TRUE(back.has_value());
    const auto [first, last] = t.display.ModulesOfNode(node);
    const ConversionTable table = ConversionTable::Build({&t.display, &t.rig, t.display_from_world}, first, last);
    const GatherPlan plan(table, t.rig);
    for (int module = first; module < last; ++module) {
      cv::Mat from_whole, from_stream;
      plan.Convert(module, cams, &from_whole);
      plan.Convert(module, *back, &from_stream);
      EXPECT_EQ(cv::norm(from_whole, from_stream, cv::NORM_INF), 0.0) << "node " << node << " module " << module;
    }
  }
}

TEST(StreamCoding, AnH264StreamIsJoinedAtItsKeyframeAndRejoinedAfterAGap) {
  const Tiny t;
  StreamCodingOptions o;
  o.reduction = StreamReduction::kNode;
  o.codec = FrameCodec::kH264;
  o.h264.gop = 4;
  const StreamPlan plan = PlanStreams(&t.display, t.rig, t.display_from_world, StreamReduction::kNode, 0)[1];
  StreamEncoder enc(t.rig, plan, o, 42);
  std::vector<FrameMessage> messages;
  for (int f = 0; f < 12; ++f) messages.push_back(enc.Encode(Video(t.rig, f), f, 0));
  // From the start: every frame.
  StreamDecoder all(t.rig);
  for (const FrameMessage& m : messages) EXPECT_TRUE(all.Decode(m).has_value()) << m.frame_id;
  EXPECT_EQ(all.waiting(), 0u);
  // Joined at frame 2: waits for frame 4.
  StreamDecoder late(t.rig);
  for (int f = 2; f < 12; ++f) EXPECT_EQ(late.Decode(messages[static_cast<size_t>(f)]).has_value(), f >= 4) << f;
  EXPECT_EQ(late.waiting(), 2u);
  // Frame 6 lost: 7 cannot be decoded, 8 (a keyframe) can.
  StreamDecoder gap(t.rig);
  for (int f = 0; f < 12; ++f) {
    if (f == 6) continue;
    EXPECT_EQ(gap.Decode(messages[static_cast<size_t>(f)]).has_value(), f != 7) << f;
  }
  // Frames passed over but absorbed keep the decoder in step.
  StreamDecoder behind(t.rig);
  for (int f = 0; f < 12; ++f) {
    if (f % 3 != 2) {
      behind.Absorb(messages[static_cast<size_t>(f)]);
    } else {
      EXPECT_TRUE(behind.Decode(messages[static_cast<size_t>(f)]).has_value()) << f;
    }
  }
  EXPECT_EQ(behind.waiting(), 0u);
  // A restarted front end (a new session, frame ids from 0 again): heard as a new stream.
  StreamEncoder restarted(t.rig, plan, o, 43);
  EXPECT_TRUE(all.Decode(restarted.Encode(Video(t.rig, 0), 0, 0)).has_value());
  EXPECT_EQ(all.sessions(), 2u);
  // A forced keyframe lets a node that joins mid-GOP start at once.
  StreamDecoder joining(t.rig);
  enc.ForceKeyframe();
  EXPECT_TRUE(joining.Decode(enc.Encode(Video(t.rig, 12), 12, 0)).has_value());
}

TEST(StreamCoding, BrokenStreamMessagesAreRefusedByName) {
  const Tiny t;
  StreamCodingOptions o;
  o.reduction = StreamReduction::kNode;
  const StreamPlan plan = PlanStreams(&t.display, t.rig, t.display_from_world, StreamReduction::kNode, 0)[0];
  StreamEncoder enc(t.rig, plan, o, 5);
  const FrameMessage good = enc.Encode(RandomCameras(t.rig, 0), 9, 0);
  auto refused = [&](FrameMessage m, const std::string& what) {
    StreamDecoder dec(t.rig);
    try {
      dec.Decode(m);
      ADD_FAILURE() << what << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  FrameMessage m = good;
  m.layout_json = "{not json";
  refused(m, "frame 9 layout");
  m = good;
  m.parts.pop_back();
  refused(m, "no region for camera");
  m = good;
  m.parts.push_back(m.parts[0]);
  refused(m, "sent twice");
  m = good;
  m.parts[0].bytes = "garbage";
  refused(m, "does not decode");
  m = good;
  m.layout_json.replace(m.layout_json.find("\"kind\":\"packed\""), 15, "\"kind\":\"magic\"");
  refused(m, "kind");
  // A layout for another rig.
  Rig other = t.rig;
  other.cameras.pop_back();
  StreamDecoder dec(other);
  EXPECT_THROW(dec.Decode(good), InputError);
  // h264 needs a reduced stream.
  StreamCodingOptions h;
  h.codec = FrameCodec::kH264;
  EXPECT_THROW(h.Check(), InputError);
  EXPECT_THROW(ParseStreamReduction("half"), InputError);
}


// Every field of a stream message's layout is checked, for whole cameras and packed frames
// alike, before the decoder keeps anything of it (a refused message is no new session), and a
// packed region's PNG declaring 100000×100000 is named by its camera.
TEST(StreamCoding, LayoutsAreCheckedWholeBeforeAnythingIsKept) {
  const Tiny t;
  StreamCodingOptions o;
  o.codec = FrameCodec::kPng;
  StreamEncoder whole(t.rig, PlanStreams(&t.display, t.rig, t.display_from_world, StreamReduction::kNone, 0)[0], o, 0xab);
  o.reduction = StreamReduction::kNode;
  StreamEncoder packed(t.rig, PlanStreams(&t.display, t.rig, t.display_from_world, StreamReduction::kNode, 0)[1], o, 0xab);
  const FrameMessage cameras = whole.Encode(RandomCameras(t.rig, 1), 4, 0), regions = packed.Encode(RandomCameras(t.rig, 1), 5, 0);
  StreamDecoder dec(t.rig);
  auto refused = [&](const FrameMessage& m) { return lfd::testing::InputErrorMessage([&] { dec.Decode(m); }); };
  auto edited = [](FrameMessage m, const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(m.layout_json);
    edit(j);
    m.layout_json = j.dump();
    return m;
  };
  // Whole cameras: the frame, unknown keys and sizes [[1e308,-1]].
  EXPECT_NE(refused(edited(cameras, [](nlohmann::json& j) { j["sizes"] = {{1e308, -1}}; j["extra"] = 1; })).find("frame 4 layout: extra: unknown field"),
            std::string::npos);
  EXPECT_NE(refused(edited(cameras, [](nlohmann::json& j) { j["sizes"][0] = {1e308, -1}; })).find("frame 4 layout: sizes[0][0]: expected an integer"),
            std::string::npos);
  EXPECT_NE(refused(edited(cameras, [](nlohmann::json& j) { j["session"] = "not hex at all!!"; })).find("frame 4 layout: session: expected a session id"),
            std::string::npos);
  // Packed: unknown keys, an unknown codec, parts of another codec than the layout says.
  EXPECT_NE(refused(edited(regions, [](nlohmann::json& j) { j["pack"]["scale"] = 2; })).find("pack.scale: unknown field"), std::string::npos);
  EXPECT_NE(refused(edited(regions, [](nlohmann::json& j) { j["codec"] = "gif"; })).find("codec: expected \"raw\", \"jpeg\", \"png\" or \"h264\""),
            std::string::npos);
  EXPECT_NE(refused(edited(regions, [](nlohmann::json& j) { j["codec"] = "jpeg"; })).find("part 0 is png, the layout says codec jpeg"),
            std::string::npos);
  EXPECT_NE(refused(edited(regions, [](nlohmann::json& j) { j["pack"]["width"] = 1e308; })).find("pack.width"), std::string::npos);
  EXPECT_EQ(dec.sessions(), 0u) << "a refused message was kept as a session";
  // A region's PNG declaring 100000×100000 (its IHDR CRC made right), named by camera.
  FrameMessage huge = regions;
  std::string& png = huge.parts[0].bytes;
  for (int k = 0; k < 4; ++k) png[16 + static_cast<size_t>(k)] = png[20 + static_cast<size_t>(k)] = static_cast<char>(100000u >> (24 - 8 * k));
  const uint32_t crc = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(png.data() + 12), 17));
  for (int k = 0; k < 4; ++k) png[29 + static_cast<size_t>(k)] = static_cast<char>(crc >> (24 - 8 * k));
  const std::string camera = t.rig.cameras[regions.parts[0].camera].name;
  EXPECT_NE(refused(huge).find("frame 5: camera " + camera + " region png part declares a 100000×100000 image"), std::string::npos)
      << refused(huge);
  // The good ones still decode.
  EXPECT_TRUE(dec.Decode(cameras).has_value());
  EXPECT_TRUE(dec.Decode(regions).has_value());
  EXPECT_EQ(dec.sessions(), 1u);
}

}  // namespace
}  // namespace lfd
