#pragma once
// Test helpers for the cluster's ZeroMQ tests (not part of the library).

#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "lfd/cluster/frame_transport.h"

namespace lfd::testing {

// An ipc:// endpoint of this test process's own.
inline std::string IpcEndpoint(const std::string& name) {
  return "ipc://" +
         (std::filesystem::temp_directory_path() / ("lfd-test-" + name + "-" + std::to_string(::getpid()))).string();
}

// PUB/SUB joins take a moment (ZeroMQ's slow joiner): publish `probe` until the subscriber has
// one, then drain what else arrived, so the test's own frames start on an empty queue.
inline void JoinStream(FramePublisher& pub, FrameSubscriber& sub, const FrameMessage& probe) {
  for (int i = 0; i < 200; ++i) {
    pub.Publish(probe);
    if (sub.Receive(std::chrono::milliseconds(20))) {
      while (sub.Receive(std::chrono::milliseconds(50))) {
      }
      return;
    }
  }
  FAIL() << "the subscriber never joined";
}

}  // namespace lfd::testing
