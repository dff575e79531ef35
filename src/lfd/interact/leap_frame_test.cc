#include "lfd/interact/leap_frame.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "lfd/interact/leap_recording.h"
#include "lfd/interact/leap_testing.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

// Every recording of ../shared/data/leap parses, and says what it holds.
TEST(LeapRecording, EveryRecordingInTheSharedDataParses) {
  const auto root = LeapData();
  LFD_REQUIRE_TEST_DATA(root);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(root / "recordings")) {
    const LeapRecording r = ReadLeapRecording(e.path());
    const LeapRecordingInfo info = DescribeLeapRecording(r);
    const std::string name = e.path().filename().string();
    EXPECT_GT(info.frames, 50) << name;
    EXPECT_GT(info.duration_s, 0.5) << name;
    EXPECT_GE(info.max_hands, 1) << name;
    // The metadata's count is the recording's before cropping (confidence2-49fps: 368 of which
    // 171 were kept), so it bounds the frames rather than equals them.
    if (r.metadata.contains("frames")) EXPECT_LE(info.frames, r.metadata["frames"].get<int>()) << name;
    ++files;
  }
  EXPECT_EQ(files, 13);
  const LeapRecording packed = ReadLeapRecording(root / "recordings" / "pinch-57fps.json");
  EXPECT_EQ(packed.format, "leapjs-playback-packed");
  ASSERT_EQ(packed.frames.size(), 133u);
  EXPECT_EQ(packed.frames[0].id, 171719);
  ASSERT_EQ(packed.frames[0].hands.size(), 1u);
  EXPECT_EQ(packed.frames[0].hands[0].type, "right");
  EXPECT_NEAR(packed.frames[0].hands[0].palm_position.y(), 166.016, 1e-9);
  EXPECT_EQ(DescribeLeapRecording(ReadLeapRecording(root / "recordings" / "three-claps.json")).max_hands, 2);
  const LeapRecording old = ReadLeapRecording(root / "leapjs" / "hands.json");  // the older protocol, a bare list
  EXPECT_EQ(old.format, "frame-list");
  EXPECT_EQ(old.frames.size(), 744u);
  EXPECT_NEAR(DescribeLeapRecording(old).duration_s, 8.8, 0.3);
  // The wrist's turning, from the data: rollAndPitchCropped pitches and rolls (and yaws about as
  // much as it pitches), a pinch holds the wrist still.
  const LeapRecordingInfo rp = DescribeLeapRecording(ReadLeapRecording(root / "recordings" / "rollAndPitchCropped.json"));
  EXPECT_GT(rp.wrist_turn_deg.x(), 150.0);  // pitch
  EXPECT_GT(rp.wrist_turn_deg.z(), 80.0);   // roll
  const LeapRecordingInfo still = DescribeLeapRecording(ReadLeapRecording(root / "recordings" / "pinch.json"));
  EXPECT_LT(still.wrist_turn_deg.maxCoeff(), 30.0);
  const std::optional<LeapFrame> one = ParseLeapMessage(ReadTextFile(root / "leapjs" / "frame.json"));
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->hands.size(), 2u);
}

class LeapRecordingFile : public testing::TempDirTest {};

TEST_F(LeapRecordingFile, OwnRecordingsRoundTrip) {
  const std::filesystem::path& dir = dir_;
  LeapFrame f;
  f.id = 7;
  f.timestamp_us = 1'000'000;
  LeapHand h;
  h.id = 3;
  h.type = "left";
  h.palm_position = {1, 200, -3};
  h.palm_normal = {0, -1, 0};
  h.direction = {0, 0, -1};
  h.grab_strength = 0.5;
  f.hands.push_back(h);
  LeapPointable p;
  p.id = 30;
  p.hand_id = 3;
  p.type = 1;
  p.tip_position = {10, 220, -40};
  p.direction = {0, 0, -1};
  f.pointables.push_back(p);
  LeapFrame g = f;
  g.id = 8;
  g.timestamp_us = 1'500'000;
  WriteLeapRecording(dir / "r.jsonl", {f, g});
  const LeapRecording r = ReadLeapRecording(dir / "r.jsonl");
  EXPECT_EQ(r.format, "lfd-leap-recording");
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.frames[1].id, 8);
  EXPECT_EQ(r.frames[0].hands[0].palm_position, h.palm_position);
  EXPECT_EQ(r.frames[0].hands[0].type, "left");
  EXPECT_EQ(r.frames[0].pointables[0].tip_position, p.tip_position);
  EXPECT_NEAR(DescribeLeapRecording(r).duration_s, 0.5, 1e-12);
}

// A recording is read only from a regular file of at most 512 MB, checked before reading:
// /dev/zero and a (sparse) file one byte over are refused by name at once.
TEST_F(LeapRecordingFile, SpecialAndOversizedFilesAreRefusedBeforeReading) {
  EXPECT_THAT(testing::InputErrorMessage([] { ReadLeapRecording("/dev/zero"); }), HasSubstr("/dev/zero: is a character device"));
  const std::filesystem::path big = dir_ / "big.json";
  { std::ofstream(big) << "[]"; }
  std::filesystem::resize_file(big, (uint64_t{512} << 20) + 1);  // sparse: no disk used
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadLeapRecording(big); }),
              HasSubstr("536870913 bytes, more than the 536870912 bytes (512.0 MiB) a Leap recording may have"));
}

// Malformed stream messages are refused by name; the caller logs them and goes on.
TEST(LeapFrame, MalformedMessagesAreRefusedByName) {
  auto error = [](const std::string& text) {
    return testing::InputErrorMessage([&] { ParseLeapMessage(text); });
  };
  const std::string hand = R"({"id": 1, "palmPosition": [0, 200, 0], "palmNormal": [0, -1, 0], "direction": [0, 0, -1]})";
  EXPECT_FALSE(ParseLeapMessage(R"({"serviceVersion": "2.3.1", "version": 6})").has_value());  // the greeting
  EXPECT_TRUE(ParseLeapMessage(R"({"id": 5, "timestamp": 10, "hands": [)" + hand + "]}").has_value());
  EXPECT_THAT(error("{not json"), HasSubstr("not JSON"));
  EXPECT_THAT(error("[1, 2]"), HasSubstr("a JSON object"));
  EXPECT_THAT(error(R"({"id": 5, "hands": []})"), HasSubstr("timestamp: missing"));
  EXPECT_THAT(error(R"({"id": "five", "timestamp": 1})"), HasSubstr("id: expected an integer"));
  EXPECT_THAT(error(R"({"id": 5, "timestamp": 1, "hands": [{"id": 1, "palmPosition": [0, "NaN", 0]}]})"),
              HasSubstr("hands[0].palmPosition: expected [x, y, z] of numbers"));
  EXPECT_THAT(error(R"({"id": 5, "timestamp": 1, "hands": [{"id": 1, "palmPosition": [0, 1e300, 0]}]})"),
              HasSubstr("hands[0].palmPosition: expected [x, y, z] of finite numbers"));
  EXPECT_THAT(error(R"({"id": 5, "timestamp": 1, "hands": [{"id": 1, "palmPosition": [0, 1, 0]}]})"),
              HasSubstr("hands[0].palmNormal: missing"));
  EXPECT_THAT(error(R"({"id": 5, "timestamp": 1, "hands": {"id": 1}})"), HasSubstr("hands: expected a list"));
  EXPECT_THAT(error(R"({"id": 5, "timestamp": 1, "pointables": [{"id": 1, "tipPosition": [0, 0], "direction": [0, 0, 1]}]})"),
              HasSubstr("pointables[0].tipPosition: expected [x, y, z]"));
  std::string many = R"({"id": 5, "timestamp": 1, "hands": [)";
  for (int i = 0; i < 1000; ++i) many += (i ? "," : "") + hand;
  EXPECT_THAT(error(many + "]}"), HasSubstr("at most 16 hands"));
  EXPECT_THAT(error(R"({"id": 5, "timestamp": 1, "pad": ")" + std::string(10 << 20, 'x') + "\"}"),
              HasSubstr("more than the 1048576 a frame may have"));
  EXPECT_THAT(error(R"({"id": 5, "timestamp": 1, "hands": [{"id": 1, "type": "middle", "palmPosition": [0, 1, 0]}]})"),
              HasSubstr("hands[0].type"));
}

TEST(LeapRecording, BrokenFilesNameTheFrame) {
  auto error = [](const std::string& text) {
    return testing::InputErrorMessage([&] { ParseLeapRecording(text, "r.json"); });
  };
  EXPECT_THAT(error(R"({"frames": [{"id": 1, "timestamp": 0}, {"id": 2}]})"), HasSubstr("r.json frame 1: timestamp: missing"));
  EXPECT_THAT(error(R"({"metadata": {"formatVersion": 2}, "frames": [["id", "timestamp"], [1]]})"),
              HasSubstr("r.json frame 1: expected a list of 2 values"));
  EXPECT_THAT(error(R"({"nothing": 1})"), HasSubstr("expected a leapjs-playback recording"));
  EXPECT_THAT(error("{\"format\": \"lfd-leap-recording\", \"version\": 1}\n{\"id\": 1}\n"), HasSubstr("r.json line 2: timestamp"));
  EXPECT_THAT(error("{\"format\": \"lfd-leap-recording\", \"version\": 9}\n"), HasSubstr("line 1"));
}


// A negative first timestamp or one that goes back made `lfd interact info` report nonsense
// rates ("12630.02 s, 0.0 frames/s", "50000 frames/s") and exit 0: each is refused, in every
// format, naming the frame (index or line) and both timestamps.
TEST(LeapRecording, TimestampsStartAtZeroOrLaterAndIncrease) {
  auto error = [](const std::string& text) {
    return testing::InputErrorMessage([&] { ParseLeapRecording(text, "r.json"); });
  };
  EXPECT_THAT(error(R"({"frames": [{"id": 1, "timestamp": -12630006689}, {"id": 2, "timestamp": 0}]})"),
              HasSubstr("r.json frame 0: timestamp: expected the device's clock in µs, an integer within 0…9007199254740992, got -12630006689"));
  EXPECT_THAT(error(R"({"frames": [{"id": 1, "timestamp": 0}, {"id": 2, "timestamp": 40}, {"id": 3, "timestamp": 20}]})"),
              HasSubstr("r.json frame 2: timestamp 20 µs is not after the previous frame's 40 µs; expected timestamps that increase"));
  EXPECT_THAT(error(R"([{"id": 1, "timestamp": 5}, {"id": 2, "timestamp": 5}])"), HasSubstr("r.json frame 1: timestamp 5 µs is not after"));
  EXPECT_THAT(error(R"({"metadata": {"formatVersion": 2}, "frames": [["id", "timestamp"], [1, 100], [2, 50]]})"),
              HasSubstr("r.json frame 2: timestamp 50 µs is not after the previous frame's 100 µs"));
  const std::string header = "{\"format\": \"lfd-leap-recording\", \"version\": 1}\n";
  EXPECT_THAT(error(header + "{\"id\": 1, \"timestamp\": 9}\n\n{\"id\": 2, \"timestamp\": 3}\n"),
              HasSubstr("r.json line 4: timestamp 3 µs is not after the previous frame's 9 µs"));
  EXPECT_THAT(error(header + "{\"id\": 1, \"timestamp\": 1e300}\n"), HasSubstr("r.json line 2: timestamp"));
  // In order from 0: read, and described from the first frame to the last.
  const LeapRecording ok = ParseLeapRecording(R"([{"id": 1, "timestamp": 0}, {"id": 2, "timestamp": 20000}, {"id": 3, "timestamp": 40000}])", "r.json");
  const LeapRecordingInfo info = DescribeLeapRecording(ok);
  EXPECT_DOUBLE_EQ(info.duration_s, 0.04);
  EXPECT_DOUBLE_EQ(info.frame_rate, 50.0);
  // A live service message is held to the same clock.
  EXPECT_THAT(testing::InputErrorMessage([] { ParseLeapMessage(R"({"id": 5, "timestamp": -1})"); }), HasSubstr("timestamp: expected"));
}

}  // namespace
}  // namespace lfd
