#include "lfd/cluster/frame_transport.h"

#include "lfd/cluster/zmq_context.h"
#include "lfd/util/error.h"
#include "lfd/util/log.h"

namespace lfd {
namespace {

bool IsMulticast(const std::string& endpoint) { return endpoint.rfind("norm://", 0) == 0; }

}  // namespace

std::string StreamTopic(const std::string& stream) { return stream + "\n"; }

struct FramePublisher::Impl {
  zmq::socket_t socket{ZmqContext(), zmq::socket_type::pub};
};

FramePublisher::FramePublisher(const std::string& endpoint, const FramePublisherOptions& o)
    : impl_(std::make_unique<Impl>()) {
  LFD_REQUIRE(o.send_high_water_mark >= 1, "frame publisher: send_high_water_mark {} must be ≥ 1",
              o.send_high_water_mark);
  try {
    impl_->socket.set(zmq::sockopt::sndhwm, o.send_high_water_mark);
    impl_->socket.set(zmq::sockopt::linger, 0);
    if (o.norm_rate_kbps > 0) impl_->socket.set(zmq::sockopt::rate, o.norm_rate_kbps);
    if (IsMulticast(endpoint)) {
      impl_->socket.connect(endpoint);
    } else {
      impl_->socket.bind(endpoint);
    }
  } catch (const zmq::error_t& e) {
    ThrowInputError("frame publisher {}: {}", endpoint, e.what());
  }
}

FramePublisher::~FramePublisher() = default;

bool FramePublisher::PublishRaw(const std::string& stream, const std::string& bytes) {
  const std::string topic = StreamTopic(stream);
  // Both parts or neither: a topic part is only sent when the payload can follow.
  const auto a = impl_->socket.send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
  if (!a) {
    ++dropped_;
    return false;
  }
  impl_->socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
  ++sent_;
  return true;
}

bool FramePublisher::Publish(const FrameMessage& m) { return PublishRaw(m.stream, EncodeFrameMessage(m)); }

struct FrameSubscriber::Impl {
  zmq::socket_t socket{ZmqContext(), zmq::socket_type::sub};
  std::string endpoint;
};

FrameSubscriber::FrameSubscriber(const std::string& endpoint, const std::string& stream)
    : FrameSubscriber(endpoint, std::vector<std::string>{stream}) {}

FrameSubscriber::FrameSubscriber(const std::string& endpoint, const std::vector<std::string>& streams,
                                 int receive_high_water_mark)
    : impl_(std::make_unique<Impl>()) {
  impl_->endpoint = endpoint;
  LFD_REQUIRE(receive_high_water_mark >= 1, "frame subscriber: receive_high_water_mark {} must be ≥ 1",
              receive_high_water_mark);
  try {
    impl_->socket.set(zmq::sockopt::linger, 0);
    impl_->socket.set(zmq::sockopt::rcvhwm, receive_high_water_mark);
    for (const std::string& stream : streams) impl_->socket.set(zmq::sockopt::subscribe, StreamTopic(stream));
    impl_->socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    ThrowInputError("frame subscriber {}: {}", endpoint, e.what());
  }
}

FrameSubscriber::~FrameSubscriber() = default;

std::optional<FrameMessage> FrameSubscriber::Receive(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() < 0) return std::nullopt;
    zmq::pollitem_t item{impl_->socket.handle(), 0, ZMQ_POLLIN, 0};
    if (zmq::poll(&item, 1, left) == 0) return std::nullopt;
    zmq::message_t topic, payload;
    if (!impl_->socket.recv(topic, zmq::recv_flags::dontwait)) continue;
    // A message must be exactly [topic, payload].
    if (!topic.more()) {
      ++rejected_;
      last_error_ = fmt::format("frame message on {}: a single part, expected a topic and a payload", impl_->endpoint);
      spdlog::error("{}", last_error_);
      continue;
    }
    if (!impl_->socket.recv(payload, zmq::recv_flags::none)) continue;
    // Drain and refuse messages of more than two parts.
    bool extra = false;
    for (bool more = payload.more(); more;) {
      zmq::message_t part;
      if (!impl_->socket.recv(part, zmq::recv_flags::none)) break;
      more = part.more();
      extra = true;
    }
    try {
      if (extra) ThrowInputError("frame message on {}: more than two parts", impl_->endpoint);
      FrameMessage m = DecodeFrameMessage(std::string_view(static_cast<const char*>(payload.data()), payload.size()));
      ++received_;
      return m;
    } catch (const InputError& e) {
      ++rejected_;
      last_error_ = e.what();
      spdlog::error("{} (on {}; still receiving)", last_error_, impl_->endpoint);
    }
  }
}

std::optional<FrameMessage> FrameSubscriber::ReceiveNewest(
    std::chrono::milliseconds timeout, const std::function<void(const FrameMessage&)>& passed_over) {
  std::optional<FrameMessage> newest = Receive(timeout);
  if (!newest) return newest;
  while (std::optional<FrameMessage> next = Receive(std::chrono::milliseconds(0))) {
    ++skipped_;
    if (passed_over) passed_over(*newest);
    newest = std::move(next);
  }
  return newest;
}

}  // namespace lfd
