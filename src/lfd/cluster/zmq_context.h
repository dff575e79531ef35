#pragma once
// The process's one ZeroMQ context: every socket of the frame stream and the control channel
// shares its I/O thread.

#include <zmq.hpp>

namespace lfd {

zmq::context_t& ZmqContext();

}  // namespace lfd
