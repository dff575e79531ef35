#pragma once
// Frame messages over ZeroMQ PUB/SUB (thesis 4.5.1: one send reaches every render node):
// tcp://, ipc:// and norm:// (NORM reliable multicast, built into Debian's libzmq) endpoints.
// The publisher never blocks on a slow or dead subscriber: past a subscriber's high-water mark
// ZeroMQ drops frames for that subscriber alone, which it sees as gaps in the frame ids. A
// subscriber rejects a malformed message with a logged error naming what was wrong and keeps
// receiving.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lfd/cluster/frame_message.h"

namespace lfd {

struct FramePublisherOptions {
  int send_high_water_mark = 4;  // frames queued per subscriber before new ones are dropped
  int norm_rate_kbps = 0;        // norm:// only: the NORM sender rate (0: ZeroMQ's default)
};

class FramePublisher {
 public:
  // Binds (tcp://, ipc://) or connects (norm://, where every peer joins the group) `endpoint`.
  // InputError naming the endpoint when ZeroMQ refuses it.
  explicit FramePublisher(const std::string& endpoint, const FramePublisherOptions& options = {});
  ~FramePublisher();
  // Sends the message to subscribers of message.stream, never blocking. False (and counted in
  // dropped()) only when the socket refused it outright.
  bool Publish(const FrameMessage& message);
  // The same for bytes that are already an encoded message (or, in tests, are not).
  bool PublishRaw(const std::string& stream, const std::string& bytes);
  uint64_t sent() const { return sent_; }
  uint64_t dropped() const { return dropped_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t sent_ = 0, dropped_ = 0;
};

class FrameSubscriber {
 public:
  // Connects (tcp://, ipc://) or joins (norm://) `endpoint` and subscribes to `stream`.
  FrameSubscriber(const std::string& endpoint, const std::string& stream);
  // The same for several streams (a node hears "display" and its own "node/K", whichever the
  // front end sends); `receive_high_water_mark`: messages queued here before ZeroMQ drops new
  // ones (its default, 1000).
  FrameSubscriber(const std::string& endpoint, const std::vector<std::string>& streams,
                  int receive_high_water_mark = 1000);
  ~FrameSubscriber();
  // The next valid message within `timeout`; nullopt on timeout. A malformed message is
  // logged, counted in rejected() and skipped.
  std::optional<FrameMessage> Receive(std::chrono::milliseconds timeout);
  // Waits for a message as Receive does, then takes every one already queued and returns the
  // newest: a node that fell behind drops to the newest frame. The ones passed over are
  // counted in skipped() and, when given, handed to `passed_over` in order (an H.264 stream's
  // decoder must see every frame).
  std::optional<FrameMessage> ReceiveNewest(std::chrono::milliseconds timeout,
                                            const std::function<void(const FrameMessage&)>& passed_over = {});
  uint64_t received() const { return received_; }
  uint64_t skipped() const { return skipped_; }
  uint64_t rejected() const { return rejected_; }
  const std::string& last_error() const { return last_error_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t received_ = 0, rejected_ = 0, skipped_ = 0;
  std::string last_error_;
};

// The ZeroMQ topic of a stream: its name and a newline, so "node/1" does not match "node/10".
std::string StreamTopic(const std::string& stream);

}  // namespace lfd
