#include "lfd/interact/leap_service.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "lfd/interact/leap_replay_server.h"
#include "lfd/interact/synthetic_hands.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

using ::testing::Contains;

std::vector<LeapFrame> Recording(double seconds = 2.0) {
  HandScript s;
  HandKey a, b;
  b.t = seconds;
  b.palm = {100, 250, 20};
  s.keys = {a, b};
  return SynthesizeHands({s});
}

std::string Url(int port) { return "ws://127.0.0.1:" + std::to_string(port) + "/v6.json"; }

// Polls until `done`, for `seconds` at most: a deadline, generous because the suite runs tests
// side by side on two cores, often beside other builds.
template <typename F>
bool Eventually(F done, int seconds = 60) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

TEST(LeapService, ReceivesTheServicesFramesInOrderAndAsksForThemInTheBackground) {
  LeapReplayOptions so;
  so.port = 0;
  so.rate_hz = 300;
  LeapReplayServer server(Recording(), so);
  LeapServiceOptions co;
  co.url = Url(server.port());
  LeapServiceClient client(co);
  ASSERT_TRUE(client.WaitForFrames(300, 60.0)) << client.stats().last_error;
  std::vector<LeapFrame> frames;
  client.TakeFrames(&frames);
  ASSERT_GE(frames.size(), 300u);
  for (size_t i = 1; i < frames.size(); ++i) ASSERT_EQ(frames[i].id, frames[i - 1].id + 1);
  ASSERT_EQ(frames[0].hands.size(), 1u);
  const LeapServiceStats s = client.stats();
  EXPECT_EQ(s.protocol_version, 6);
  EXPECT_EQ(s.service_version, "lfd-replay");
  EXPECT_EQ(s.malformed, 0);
  EXPECT_EQ(s.connects, 1);
  EXPECT_TRUE(Eventually([&] { return server.received().size() >= 3; }));
  EXPECT_THAT(server.received(), Contains(R"({"background": true})"));
  EXPECT_THAT(server.received(), Contains(R"({"focused": true})"));
}

// Malformed JSON, wrong types, NaN, 5,000 hands, a 2 MB message, a missing timestamp, binary,
// an array, an empty message: each refused and counted, the same connection goes on.
TEST(LeapService, GarbageIsRefusedAndTheStreamGoesOn) {
  LeapReplayOptions so;
  so.port = 0;
  so.rate_hz = 300;
  so.garbage_every = 20;  // every kind in 0.6 s
  // Over the 1 MB frame limit, as the default 10 MB is; under ASan beside other tests a 10 MB
  // message took over 20 s to cross, and this test waited on two of them.
  so.oversized_bytes = size_t{2} << 20;
  LeapReplayServer server(Recording(), so);
  LeapServiceOptions co;
  co.url = Url(server.port());
  LeapServiceClient client(co);
  ASSERT_TRUE(Eventually([&] { return client.stats().malformed >= 18; })) << client.stats().last_error;  // every kind twice
  const LeapServiceStats s = client.stats();
  EXPECT_EQ(s.connects, 1);
  EXPECT_EQ(s.disconnects, 0);
  EXPECT_GE(s.frames, 19 * s.malformed - 20);  // the frames between kept coming
  EXPECT_FALSE(s.last_error.empty());
  std::vector<LeapFrame> frames;
  client.TakeFrames(&frames);
  for (const LeapFrame& f : frames) EXPECT_EQ(f.hands.size(), 1u);
}

// A replay that waits for its client streams from the recording's first frame whenever the
// client comes (a test's client on a loaded machine connects late; the stream does not start
// without it).
TEST(LeapService, AReplayWaitingForItsClientSendsItTheFirstFrameFirst) {
  const std::vector<LeapFrame> recording = Recording();
  LeapReplayOptions so;
  so.port = 0;
  so.rate_hz = 500;
  so.loop = false;
  so.wait_for_client = true;
  LeapReplayServer server(recording, so);
  LeapServiceOptions co;
  co.url = Url(server.port());
  co.queue_frames = recording.size();
  LeapServiceClient client(co);
  ASSERT_TRUE(client.WaitForFrames(static_cast<int64_t>(recording.size()), 60.0)) << client.stats().last_error;
  std::vector<LeapFrame> frames;
  client.TakeFrames(&frames);
  ASSERT_EQ(frames.size(), recording.size());
  for (size_t i = 0; i < frames.size(); ++i) ASSERT_EQ(frames[i].id, recording[i].id) << i;
}

TEST(LeapService, ReconnectsWithBackoffWhenTheServiceGoesAwayAndComesBack) {
  LeapReplayOptions so;
  so.port = 0;
  so.rate_hz = 200;
  auto server = std::make_unique<LeapReplayServer>(Recording(), so);
  so.port = server->port();
  LeapServiceOptions co;
  co.url = Url(so.port);
  co.reconnect_max_s = 0.2;
  LeapServiceClient client(co);
  ASSERT_TRUE(client.WaitForFrames(20, 60.0)) << client.stats().last_error;
  server.reset();  // the service goes away
  ASSERT_TRUE(Eventually([&] { return !client.stats().connected && client.stats().failed_connects >= 2; }));
  // What arrived before the service went away is still there for the consumer, taken without waiting.
  std::vector<LeapFrame> taken;
  EXPECT_GE(client.TakeFrames(&taken), 20u);
  const int64_t before = client.stats().frames;
  server = std::make_unique<LeapReplayServer>(Recording(), so);  // and comes back
  ASSERT_TRUE(client.WaitForFrames(before + 20, 60.0)) << client.stats().last_error;
  const LeapServiceStats s = client.stats();
  EXPECT_EQ(s.connects, 2);
  EXPECT_EQ(s.disconnects, 1);
  EXPECT_TRUE(s.connected);
}

TEST(LeapService, StartsBeforeTheServiceAndDropsTheOldestWhenNotTaken) {
  // A free port with nobody on it yet.
  int port = 0;
  {
    LeapReplayOptions probe;
    probe.port = 0;
    port = LeapReplayServer(Recording(0.1), probe).port();
  }
  LeapServiceOptions co;
  co.url = Url(port);
  co.queue_frames = 10;
  co.reconnect_max_s = 0.1;
  LeapServiceClient client(co);
  ASSERT_TRUE(Eventually([&] { return client.stats().failed_connects >= 1; }));
  EXPECT_FALSE(client.TakeNewest());
  LeapReplayOptions so;
  so.port = port;
  so.rate_hz = 500;
  LeapReplayServer server(Recording(), so);
  ASSERT_TRUE(client.WaitForFrames(100, 60.0)) << client.stats().last_error;
  std::vector<LeapFrame> frames;
  EXPECT_LE(client.TakeFrames(&frames), 10u);
  EXPECT_GE(client.stats().dropped, 80);
  for (size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].id, frames[i - 1].id);
}

TEST(LeapService, OptionsAreChecked) {
  LeapServiceOptions o;
  o.url = "http://127.0.0.1:6437/";
  EXPECT_THROW(LeapServiceClient{o}, InputError);
  o = {};
  o.reconnect_min_s = 0;
  EXPECT_THROW(LeapServiceClient{o}, InputError);
  EXPECT_THROW(LeapReplayServer({}, {}), InputError);
  LeapReplayOptions so;
  so.address = "not an address";
  EXPECT_THROW(LeapReplayServer(Recording(0.1), so), InputError);
}

}  // namespace
}  // namespace lfd
