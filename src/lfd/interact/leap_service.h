#pragma once
// A client of the Leap service's WebSocket stream (../shared/data/leap/leapjs/PROTOCOL.md):
// connects to ws://127.0.0.1:6437/v6.json, asks for frames in the background and takes focus,
// parses every message (leap_frame.h: malformed ones are logged, counted and skipped, the
// stream goes on), and keeps the newest frames for the renderer, which takes them without ever
// waiting on the network. When the service goes away — or never was there — it reconnects with
// exponential backoff. Everything runs on one thread of its own.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lfd/interact/leap_frame.h"

namespace lfd {

struct LeapServiceOptions {
  std::string url = "ws://127.0.0.1:6437/v6.json";
  bool background = true;   // {"background": true}: frames whichever client has focus
  bool focused = true;      // {"focused": true}: take focus from other clients
  double reconnect_min_s = 0.05;  // the first retry's wait; doubling …
  double reconnect_max_s = 2.0;   // … up to this
  size_t queue_frames = 1024;     // frames kept for the consumer; beyond, the oldest are dropped (counted)
  // WebSocket messages beyond this close the connection (then reconnect); those below it but
  // beyond limits.max_message_bytes are refused as frames and the stream goes on.
  size_t max_transport_message_bytes = size_t{16} << 20;
  LeapLimits limits;
  void Check() const;
};

struct LeapServiceStats {
  int64_t messages = 0;    // WebSocket messages received
  int64_t frames = 0;      // of them, frames
  int64_t malformed = 0;   // refused (logged)
  int64_t dropped = 0;     // frames the consumer did not take before the queue filled
  int64_t connects = 0, disconnects = 0, failed_connects = 0;
  bool connected = false;
  int protocol_version = 0;     // from the service's greeting ({"version": 6, …}); 0 before
  std::string service_version;  // "serviceVersion", when sent
  std::string last_error;       // the latest malformed message's or connection's error
};

class LeapServiceClient {
 public:
  explicit LeapServiceClient(const LeapServiceOptions& options = {});
  ~LeapServiceClient();  // closes the connection and joins the thread
  LeapServiceClient(const LeapServiceClient&) = delete;
  LeapServiceClient& operator=(const LeapServiceClient&) = delete;

  // Never blocks on the network: moves every queued frame (oldest first) into *out; returns how many.
  size_t TakeFrames(std::vector<LeapFrame>* out);
  // The newest frame, dropping older ones (not counted as dropped); nullopt when none is queued.
  std::optional<LeapFrame> TakeNewest();
  // Blocks until `frames` frames have been received since construction, or the timeout
  // passes; for tools and tests, not for renderers.
  bool WaitForFrames(int64_t frames, double timeout_s) const;
  LeapServiceStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lfd
