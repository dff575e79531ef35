#pragma once
// A stand-in for the Leap service: a WebSocket server that greets each client as the service
// does ({"serviceVersion", "version": 6}) and sends it a recording's frames at their own pace or
// a fixed rate, looped — optionally with garbage mixed in (malformed JSON, wrong types, NaN,
// huge arrays, a 10 MB message, binary frames) to prove a client survives it. For trying
// interactive commands without a device (`lfd interact serve-recording`) and for the client's
// tests.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lfd/interact/leap_frame.h"

namespace lfd {

struct LeapReplayOptions {
  int port = 6437;          // 0: any free port (see port())
  std::string address = "127.0.0.1";
  double rate_hz = 0.0;     // 0: the frames' own timestamps
  bool loop = true;         // after the last frame, the first again (ids and timestamps keep rising)
  // The real service streams whether or not anyone listens; with this the stream starts when the
  // first client connects, so that it hears the recording from its first frame however long it
  // took to start (a test's client on a loaded machine).
  bool wait_for_client = false;
  int garbage_every = 0;    // > 0: after every this many frames, one garbage message (cycling through kinds)
  // The oversized garbage message's size: past the client's 1 MB frame limit (LeapFrameLimits)
  // and, by default, far past it. Tests under sanitizers use less: a 10 MB message costs them
  // tens of seconds beside other tests.
  size_t oversized_bytes = size_t{10} << 20;
  void Check() const;
};

class LeapReplayServer {
 public:
  // InputError when there are no frames or the port cannot be bound.
  LeapReplayServer(std::vector<LeapFrame> frames, const LeapReplayOptions& options = {});
  ~LeapReplayServer();
  LeapReplayServer(const LeapReplayServer&) = delete;
  LeapReplayServer& operator=(const LeapReplayServer&) = delete;

  int port() const;
  int64_t frames_sent() const;   // frame messages, all clients together
  int64_t garbage_sent() const;
  int clients() const;           // connected now
  // What clients sent (their focus/background requests), newest last, at most 100.
  std::vector<std::string> received() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The garbage the server mixes in, one kind per index (cycling): what a broken service or a
// hostile peer could send.
std::string LeapGarbageMessage(int64_t index, size_t oversized_bytes = size_t{10} << 20);

}  // namespace lfd
