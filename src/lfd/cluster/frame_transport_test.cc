#include "lfd/cluster/frame_transport.h"
#include "lfd/cluster/transport_testing.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>
#include <vector>

#include "lfd/util/error.h"

namespace lfd {
namespace {

using std::chrono::milliseconds;

FrameMessage Frame(uint64_t id, const std::string& stream = "display") {
  FrameMessage m;
  m.frame_id = id;
  m.stream = stream;
  m.parts = {{0, FrameCodec::kJpeg, std::string(1000 + id % 7, static_cast<char>(id))}};
  return m;
}

using lfd::testing::IpcEndpoint;

void Join(FramePublisher& pub, FrameSubscriber& sub, const std::string& stream = "display") {
  lfd::testing::JoinStream(pub, sub, Frame(~uint64_t{0}, stream));
}

// The next frame that is not a join probe.
std::optional<FrameMessage> ReceiveFrame(FrameSubscriber& sub, milliseconds timeout) {
  while (true) {
    auto m = sub.Receive(timeout);
    if (!m || m->frame_id != ~uint64_t{0}) return m;
  }
}

TEST(FrameTransport, EveryFrameArrivesInOrderOverTcpAndIpc) {
  for (const std::string& endpoint : {std::string("tcp://127.0.0.1:47311"), IpcEndpoint("order")}) {
    FramePublisherOptions o;
    o.send_high_water_mark = 1000;
    FramePublisher pub(endpoint, o);
    FrameSubscriber sub(endpoint, "display");
    Join(pub, sub);
    for (uint64_t i = 0; i < 300; ++i) ASSERT_TRUE(pub.Publish(Frame(i)));
    for (uint64_t i = 0; i < 300; ++i) {
      const auto m = ReceiveFrame(sub, milliseconds(2000));
      ASSERT_TRUE(m.has_value()) << endpoint << ": frame " << i << " lost";
      EXPECT_EQ(m->frame_id, i);
    }
    EXPECT_EQ(sub.rejected(), 0u);
  }
}

TEST(FrameTransport, StreamsAreSeparateAndNode1IsNotNode10) {
  const std::string endpoint = IpcEndpoint("streams");
  FramePublisher pub(endpoint);
  FrameSubscriber one(endpoint, "node/1");
  Join(pub, one, "node/1");
  pub.Publish(Frame(10, "node/10"));
  pub.Publish(Frame(1, "node/1"));
  const auto m = one.Receive(milliseconds(2000));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->frame_id, 1u);
  EXPECT_EQ(m->stream, "node/1");
  EXPECT_FALSE(one.Receive(milliseconds(100)).has_value());
}

TEST(FrameTransport, MalformedMessagesAreRejectedAndReceivingGoesOn) {
  const std::string endpoint = IpcEndpoint("bad");
  FramePublisherOptions o;
  o.send_high_water_mark = 100;
  FramePublisher pub(endpoint, o);
  FrameSubscriber sub(endpoint, "display");
  Join(pub, sub);
  std::string corrupt = EncodeFrameMessage(Frame(5));
  corrupt[corrupt.size() / 2] ^= 0x10;
  std::string wrong_version = EncodeFrameMessage(Frame(6));
  wrong_version[4] = 2;
  pub.PublishRaw("display", "garbage");
  pub.PublishRaw("display", corrupt);
  pub.PublishRaw("display", wrong_version);
  pub.PublishRaw("display", EncodeFrameMessage(Frame(7)).substr(0, 30));  // truncated
  pub.Publish(Frame(8));
  const auto m = sub.Receive(milliseconds(2000));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->frame_id, 8u);
  EXPECT_EQ(sub.rejected(), 4u);
  EXPECT_NE(sub.last_error().find("truncated"), std::string::npos) << sub.last_error();
}

TEST(FrameTransport, APublisherNeverBlocksOnASlowSubscriber) {
  const std::string endpoint = IpcEndpoint("slow");
  FramePublisherOptions o;
  o.send_high_water_mark = 2;
  FramePublisher pub(endpoint, o);
  // Joins, then does not read while 60 frames go; its own queue holds 2 (with ZeroMQ's default
  // of 1000 a subscriber's I/O thread could take in all 60 where sending is slow, as under ASan).
  FrameSubscriber sub(endpoint, std::vector<std::string>{"display"}, 2);
  Join(pub, sub);
  // 4 MB frames fill the pipe at once; encoded before the clock (the test is of sending).
  FrameMessage big = Frame(1);
  big.parts[0].bytes.assign(size_t{4} << 20, 'x');
  std::vector<std::string> encoded;
  for (uint64_t i = 0; i < 60; ++i) {
    big.frame_id = i;
    encoded.push_back(EncodeFrameMessage(big));
  }
  const auto start = std::chrono::steady_clock::now();
  for (const std::string& e : encoded) pub.PublishRaw("display", e);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
  // ZeroMQ dropped what the slow subscriber had no room for; it sees gaps, not a stall.
  uint64_t got = 0, last = 0;
  while (const auto m = sub.Receive(milliseconds(300))) {
    if (m->frame_id == ~uint64_t{0}) continue;
    ++got;
    last = m->frame_id;
  }
  EXPECT_GT(got, 0u);
  EXPECT_LT(got, 60u);
  EXPECT_GT(last, 0u);
}

TEST(FrameTransport, ANodeBehindSkipsToTheNewestFrameAndCountsWhatItSkipped) {
  const std::string endpoint = IpcEndpoint("newest");
  FramePublisherOptions o;
  o.send_high_water_mark = 100;
  FramePublisher pub(endpoint, o);
  FrameSubscriber sub(endpoint, "display");
  Join(pub, sub);
  // Twenty frames sent at once reach the subscriber's queue in one burst or in a few — how many
  // are queued when it looks is up to the machine, so nothing waits for "all of them" by the
  // clock. Each call returns the newest queued and passes over (counts, hands on) the rest,
  // until frame 19: every frame is returned or passed over exactly once, in order, and skipped()
  // counts the passed ones. A round in which every frame came on its own is sent again, until
  // one shows a skip.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  for (uint64_t base = 0;; base += 20) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no call ever found more than one frame queued";
    for (uint64_t i = 0; i < 20; ++i) pub.Publish(Frame(base + i));
    std::vector<uint64_t> seen;  // passed over and returned, in the order the subscriber had them
    uint64_t returned = 0;
    const uint64_t skipped_before = sub.skipped();
    while (seen.empty() || seen.back() != base + 19) {
      const auto m = sub.ReceiveNewest(milliseconds(60000), [&](const FrameMessage& p) { seen.push_back(p.frame_id); });
      ASSERT_TRUE(m.has_value()) << "frame " << base + 19 << " never came";
      seen.push_back(m->frame_id);
      ++returned;
    }
    std::vector<uint64_t> sent(20);
    for (uint64_t i = 0; i < 20; ++i) sent[i] = base + i;
    ASSERT_EQ(seen, sent);
    EXPECT_EQ(sub.skipped() - skipped_before, 20 - returned);
    if (returned < 20) break;
  }
}

// A node killed mid-stream and started again: the new subscriber hears the stream from where
// it joins, without the front end doing anything.
TEST(FrameTransport, ARestartedSubscriberRejoinsTheStream) {
  const std::string endpoint = IpcEndpoint("node-restart");
  FramePublisherOptions o;
  o.send_high_water_mark = 100;
  FramePublisher pub(endpoint, o);
  uint64_t id = 0;
  {
    FrameSubscriber first(endpoint, "display");
    Join(pub, first);
    for (int i = 0; i < 5; ++i) pub.Publish(Frame(id++));
    EXPECT_TRUE(ReceiveFrame(first, milliseconds(2000)).has_value());
  }  // killed, with frames still queued for it
  for (int i = 0; i < 5; ++i) pub.Publish(Frame(id++));  // sent to nobody
  FrameSubscriber second(endpoint, "display");
  Join(pub, second);
  const uint64_t from = id;
  for (int i = 0; i < 10; ++i) pub.Publish(Frame(id++));
  for (uint64_t k = from; k < id; ++k) {
    const auto m = ReceiveFrame(second, milliseconds(2000));
    ASSERT_TRUE(m.has_value()) << "frame " << k;
    EXPECT_EQ(m->frame_id, k);
  }
}

// The front end restarted on the same endpoint: a subscriber that stayed up reconnects by itself
// (ZeroMQ reconnects connect-side sockets) and hears the new stream, frame ids starting again.
TEST(FrameTransport, ASubscriberResumesOnARestartedPublisher) {
  const std::string endpoint = IpcEndpoint("frontend-restart");
  FramePublisherOptions o;
  o.send_high_water_mark = 100;
  FrameSubscriber sub(endpoint, "display");
  {
    FramePublisher pub(endpoint, o);
    Join(pub, sub);
    pub.Publish(Frame(1));
    EXPECT_TRUE(ReceiveFrame(sub, milliseconds(2000)).has_value());
  }  // the front end is gone
  EXPECT_FALSE(sub.Receive(milliseconds(100)).has_value());
  FramePublisher again(endpoint, o);
  Join(again, sub);  // the subscriber reconnects on its own
  for (uint64_t i = 0; i < 10; ++i) again.Publish(Frame(i));
  for (uint64_t i = 0; i < 10; ++i) {
    const auto m = ReceiveFrame(sub, milliseconds(2000));
    ASSERT_TRUE(m.has_value()) << "frame " << i;
    EXPECT_EQ(m->frame_id, i);
  }
}

TEST(FrameTransport, BadEndpointsAreNamed) {
  try {
    FramePublisher pub("carrier-pigeon://roof");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("carrier-pigeon://roof"), std::string::npos);
  }
}

}  // namespace
}  // namespace lfd

namespace lfd {
namespace {

// NORM reliable multicast (norm://): run by tests/netns_multicast.sh inside a network namespace
// with multicast on its loopback; LFD_NORM_ENDPOINT names the group. Skipped elsewhere.
TEST(FrameTransportNorm, EveryFrameArrivesOverReliableMulticast) {
  const char* endpoint = std::getenv("LFD_NORM_ENDPOINT");
  if (!endpoint) GTEST_SKIP() << "run through tests/netns_multicast.sh (needs a network namespace)";
  FramePublisherOptions o;
  o.send_high_water_mark = 1000;
  FramePublisher pub(endpoint, o);
  FrameSubscriber sub(endpoint, "display");
  Join(pub, sub);
  for (uint64_t i = 0; i < 50; ++i) {
    ASSERT_TRUE(pub.Publish(Frame(i)));
    std::this_thread::sleep_for(milliseconds(5));
  }
  for (uint64_t i = 0; i < 50; ++i) {
    const auto m = ReceiveFrame(sub, milliseconds(5000));
    ASSERT_TRUE(m.has_value()) << endpoint << ": frame " << i << " lost";
    EXPECT_EQ(m->frame_id, i);
  }
}

}  // namespace
}  // namespace lfd
