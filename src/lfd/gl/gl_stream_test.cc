#include "lfd/gl/gl_stream.h"

#include "lfd/gl/gl_replay.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

// A frame as glxgears makes its first one: a list compiled, then called under a rotation.
GlStreamWriter Gears() {
  GlStreamWriter w;
  w.Add(GlOp::kFrameBegin, {0});
  w.Add(GlOp::kNewList, {1, 0x1300});
  w.Add(GlOp::kBegin, {0x0008});
  w.Add(GlOp::kNormal, {}, {0, 0, 1});
  w.Add(GlOp::kVertex, {}, {1, 2, 3, 1});
  w.Add(GlOp::kEnd);
  w.Add(GlOp::kEndList);
  w.Add(GlOp::kViewport, {static_cast<uint32_t>(-5), 0, 300, 300});
  w.Add(GlOp::kPushMatrix);
  w.Add(GlOp::kRotate, {}, {20, 1, 0, 0});
  w.Add(GlOp::kCallList, {1});
  w.Add(GlOp::kPopMatrix);
  w.AddUnsupported("glFogfv");
  w.Add(GlOp::kFrameEnd);
  w.Add(GlOp::kFrameBegin, {1});
  w.Add(GlOp::kCallList, {1});
  w.Add(GlOp::kFrameEnd);
  return w;
}

std::string Text(const GlStreamWriter& w) { return std::string(w.bytes().begin(), w.bytes().end()); }

TEST(GlStream, RoundTripsFramesListsAndUnsupportedCalls) {
  const std::vector<GlFrame> frames = ParseGlStream(Text(Gears()), "gears.lfdgl");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].index, 1u);
  ASSERT_EQ(frames[0].commands.size(), 12u);
  EXPECT_EQ(frames[0].commands[3].op, GlOp::kVertex);
  EXPECT_EQ(frames[0].commands[3].f[2], 3.0);
  EXPECT_EQ(static_cast<int32_t>(frames[0].commands[6].u[0]), -5);
  EXPECT_EQ(frames[0].commands[11].data, "glFogfv");
  EXPECT_EQ(frames[1].commands[0].u[0], 1u);  // the list defined in frame 0 is used in frame 1
}

// Every prefix is refused (a stream truncated anywhere), and so is every broken rule.
TEST(GlStream, BadStreamsAreRefusedByName) {
  const std::string good = Text(Gears());
  // The only prefixes that are streams: the header alone, and the cut right after frame 0.
  const size_t frame0_end = good.find(std::string("\x02\x00\x00\x00\x00\x00\x00\x00", 8), 8) + 8;
  for (size_t n = 0; n < good.size(); ++n) {
    bool ok = true;
    try {
      ParseGlStream(good.substr(0, n), "cut.lfdgl");
    } catch (const InputError&) {
      ok = false;
    }
    EXPECT_EQ(ok, n == 8 || n == frame0_end) << "a stream cut after " << n << " bytes";
  }
  const auto refused = [](const std::string& bytes, const std::string& says) {
    try {
      ParseGlStream(bytes, "bad.lfdgl");
      ADD_FAILURE() << "accepted; expected: " << says;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(says));
      EXPECT_THAT(e.what(), HasSubstr("bad.lfdgl"));
    }
  };
  refused("not a stream at all", "not an lfd OpenGL stream");
  std::string v2 = good;
  v2[6] = 2;
  refused(v2, "stream version 2");
  refused(good.substr(0, good.size() - 8), "ends inside frame 1");
  GlStreamWriter undefined;
  undefined.Add(GlOp::kFrameBegin, {0});
  undefined.Add(GlOp::kCallList, {7});
  undefined.Add(GlOp::kFrameEnd);
  refused(Text(undefined), "glCallList(7): list 7 was never defined");
  GlStreamWriter unbalanced;
  unbalanced.Add(GlOp::kFrameBegin, {0});
  unbalanced.Add(GlOp::kPopMatrix);
  refused(Text(unbalanced), "glPopMatrix of an empty stack");
  GlStreamWriter open_begin;
  open_begin.Add(GlOp::kFrameBegin, {0});
  open_begin.Add(GlOp::kBegin, {4});
  open_begin.Add(GlOp::kFrameEnd);
  refused(Text(open_begin), "the frame ends inside glBegin");
  std::string unknown = good;
  unknown[8] = 99;  // the first record's op
  refused(unknown, "unknown op 99");
  std::string size = good;
  size[8 + 4] = 3;  // frame begin with a 3-byte payload
  refused(size, "payload of 3 bytes; expected 4");
  GlStreamWriter nan;
  nan.Add(GlOp::kFrameBegin, {0});
  nan.Add(GlOp::kTranslate, {}, {0, std::nan(""), 0});
  nan.Add(GlOp::kFrameEnd);
  refused(Text(nan), "not finite");
  GlStreamWriter outside;
  outside.Add(GlOp::kVertex, {}, {0, 0, 0, 1});
  refused(Text(outside), "outside a frame");
}

}  // namespace
// A frame sent on its own with the state the stream built up before it replays to the same
// triangles as the whole stream: what the live stream's late-joining nodes rely on.
// A stream file has the bound its limits give, checked before reading: /dev/zero (which grew
// without end) and a file over max_bytes are refused by name before anything is read.
class GlStreamFile : public testing::TempDirTest {};

TEST_F(GlStreamFile, SpecialAndOversizedFilesAreRefusedBeforeReading) {
  EXPECT_THAT(testing::InputErrorMessage([] { ReadGlStream("/dev/zero"); }), ::testing::HasSubstr("/dev/zero: is a character device"));
  const std::string file = (dir_ / "s.lfdgl").string();
  WriteFileAtomic(file, Text(Gears()));
  EXPECT_FALSE(ReadGlStream(file).empty());
  GlStreamLimits small;
  small.max_bytes = 100;
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadGlStream(file, small); }), ::testing::HasSubstr("an OpenGL stream may have"));
}

TEST(GlReplay, AFrameWithItsStateSnapshotReplaysLikeTheWholeStream) {
  GlStreamWriter w;
  w.Add(GlOp::kFrameBegin, {0});
  w.Add(GlOp::kMatrixMode, {0x1701});
  w.Add(GlOp::kFrustum, {}, {-1, 1, -1, 1, 5, 60});
  w.Add(GlOp::kMatrixMode, {0x1700});
  w.Add(GlOp::kTranslate, {}, {0, 0, -40});
  w.Add(GlOp::kEnable, {0x0B50});  // lighting
  w.Add(GlOp::kEnable, {0x4000});  // light 0
  w.Add(GlOp::kLight, {0x4000, 0x1203}, {5, 5, 10, 0});
  w.Add(GlOp::kNewList, {1, 0x1300});
  w.Add(GlOp::kMaterial, {0x0404, 0x1602}, {0.8, 0.1, 0, 1});
  w.Add(GlOp::kBegin, {0x0007});
  w.Add(GlOp::kNormal, {}, {0, 0, 1});
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) w.Add(GlOp::kVertex, {}, {x, y, 0, 1});
  w.Add(GlOp::kEnd);
  w.Add(GlOp::kEndList);
  w.Add(GlOp::kFrameEnd);
  for (uint32_t f = 1; f <= 2; ++f) {
    w.Add(GlOp::kFrameBegin, {f});
    w.Add(GlOp::kClear, {0x4100});
    w.Add(GlOp::kPushMatrix);
    w.Add(GlOp::kRotate, {}, {30.0 * f, 0, 1, 0});
    w.Add(GlOp::kCallList, {1});
    w.Add(GlOp::kPopMatrix);
    w.Add(GlOp::kFrameEnd);
  }
  const std::vector<GlFrame> frames = ParseGlStream(Text(w), "live.lfdgl");
  GlStateTracker tracker;
  tracker.Advance(frames[0]);
  tracker.Advance(frames[1]);
  GlStreamWriter alone;
  alone.Add(GlOp::kFrameBegin, {2});
  tracker.WriteState(&alone);
  for (const GlCommand& c : frames[2].commands) alone.AddCommand(c);
  alone.Add(GlOp::kFrameEnd);
  const EyeFrame a = ReplayEyeFrame(frames, 2);
  const EyeFrame b = ReplayEyeFrame(ParseGlStream(Text(alone), "alone.lfdgl"), 0);
  ASSERT_EQ(a.triangles.size(), 2u);
  ASSERT_EQ(b.triangles.size(), a.triangles.size());
  for (size_t t = 0; t < a.triangles.size(); ++t) {
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_LT((a.triangles[t].eye[k] - b.triangles[t].eye[k]).norm(), 1e-12);
      EXPECT_LT((a.triangles[t].colour[k] - b.triangles[t].colour[k]).norm(), 1e-6);
    }
  }
  EXPECT_EQ(a.projection, b.projection);
  EXPECT_GT(a.triangles[0].colour[0].x(), 0.3f);  // lit
}

}  // namespace lfd
