#include "lfd/cluster/frame_message.h"

#include <gtest/gtest.h>

#include <random>

#include "lfd/util/error.h"

namespace lfd {
namespace {

FrameMessage Sample() {
  FrameMessage m;
  m.frame_id = 1234567890123ull;
  m.capture_time_ns = -42;  // any steady-clock value, negative included
  m.stream = "node/3";
  m.layout_json = R"({"cameras": 2})";
  m.retarget_json = R"({"placed_z": [-1, 1], "display_z": [-1, 1], "centre": [0, 0, 2500]})";
  m.parts = {{0, FrameCodec::kJpeg, std::string("\xff\xd8jpeg bytes\0\x01", 14)}, {17, FrameCodec::kRaw, std::string(300, 'x')}};
  return m;
}

std::string ErrorOf(std::string_view bytes, const FrameMessageLimits& limits = {}) {
  try {
    DecodeFrameMessage(bytes, limits);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(FrameMessage, RoundTripsEveryField) {
  const FrameMessage m = Sample();
  const FrameMessage back = DecodeFrameMessage(EncodeFrameMessage(m));
  EXPECT_EQ(back.frame_id, m.frame_id);
  EXPECT_EQ(back.capture_time_ns, m.capture_time_ns);
  EXPECT_EQ(back.stream, m.stream);
  EXPECT_EQ(back.layout_json, m.layout_json);
  EXPECT_EQ(back.retarget_json, m.retarget_json);
  ASSERT_EQ(back.parts.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.parts[i].camera, m.parts[i].camera);
    EXPECT_EQ(back.parts[i].codec, m.parts[i].codec);
    EXPECT_EQ(back.parts[i].bytes, m.parts[i].bytes);
  }
  EXPECT_EQ(DecodeFrameMessage(EncodeFrameMessage(FrameMessage())).parts.size(), 0u);  // empty frame
}

TEST(FrameMessage, EveryTruncationIsRefusedByName) {
  const std::string bytes = EncodeFrameMessage(Sample());
  for (size_t n = 0; n < bytes.size(); ++n) {
    const std::string e = ErrorOf(std::string_view(bytes).substr(0, n));
    EXPECT_EQ(e.rfind("frame message", 0), 0u) << n << ": " << e;
    EXPECT_NE(e.find("truncated"), std::string::npos) << n << ": " << e;
  }
  EXPECT_NE(ErrorOf(bytes + "x").find("after the checksum"), std::string::npos);
}

TEST(FrameMessage, EveryFlippedByteIsCaught) {
  const std::string bytes = EncodeFrameMessage(Sample());
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x5a);
    const std::string e = ErrorOf(bad);
    EXPECT_EQ(e.rfind("frame message", 0), 0u) << "byte " << i << ": " << e;
  }
  std::string bad = bytes;
  bad[bytes.size() - 20] ^= 1;  // inside the last part's payload: only the checksum sees it
  EXPECT_NE(ErrorOf(bad).find("checksum"), std::string::npos) << ErrorOf(bad);
  EXPECT_NE(ErrorOf(bad).find("frame 1234567890123"), std::string::npos);
}

TEST(FrameMessage, WrongMagicVersionAndOversizedAreNamed) {
  std::string bytes = EncodeFrameMessage(Sample());
  std::string v = bytes;
  v[4] = 9;
  EXPECT_NE(ErrorOf(v).find("version: 9, this reader reads version 1"), std::string::npos) << ErrorOf(v);
  EXPECT_NE(ErrorOf("GIF89a........").find("magic"), std::string::npos);
  FrameMessageLimits small;
  small.max_message_bytes = 100;
  EXPECT_NE(ErrorOf(bytes, small).find("more than the limit"), std::string::npos);
  small = {};
  small.max_json_bytes = 10;
  EXPECT_NE(ErrorOf(bytes, small).find("layout"), std::string::npos);
  small = {};
  small.max_parts = 1;
  EXPECT_NE(ErrorOf(bytes, small).find("parts"), std::string::npos);
  // A part declaring 4 GB in a small message: refused before any allocation.
  FrameMessage m;
  m.parts = {{0, FrameCodec::kRaw, "abc"}};
  std::string huge = EncodeFrameMessage(m);
  const size_t len_at = huge.size() - 4 - 3 - 4;
  for (int k = 0; k < 4; ++k) huge[len_at + k] = '\xff';
  EXPECT_NE(ErrorOf(huge).find("part bytes"), std::string::npos) << ErrorOf(huge);
}

// Random bytes, and a good message with random bytes changed: each one that differs from the
// good message is refused with an InputError naming the frame message (a change the structure
// checks miss, the checksum catches); any other exception fails the test as it escapes.
TEST(FrameMessage, RandomGarbageIsRefusedByNameAndNothingElseEscapes) {
  std::mt19937 rng(5);
  const std::string good = EncodeFrameMessage(Sample());
  int refused = 0, unchanged = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string b = trial % 2 ? good : std::string(rng() % 200, '\0');
    for (int k = 0; k < 1 + static_cast<int>(rng() % 8); ++k) {
      if (!b.empty()) b[rng() % b.size()] = static_cast<char>(rng());
    }
    if (b == good) {  // every random byte happened to be the one it replaced
      ++unchanged;
      EXPECT_EQ(DecodeFrameMessage(b).frame_id, Sample().frame_id);
      continue;
    }
    const std::string e = ErrorOf(b);
    EXPECT_EQ(e.rfind("frame message", 0), 0u) << "trial " << trial << " was " << (e == "no error" ? "accepted" : e);
    ++refused;
  }
  EXPECT_EQ(refused + unchanged, 2000);
  EXPECT_GT(refused, 1900);
}

}  // namespace
}  // namespace lfd
