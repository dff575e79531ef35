#include "lfd/serve/http_server.h"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <initializer_list>
#include <list>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "lfd/util/error.h"

namespace lfd {

void HttpLimits::Check() const {
  LFD_REQUIRE(max_connections >= 1 && max_connections <= 1024, "serve: max_connections {}; expected 1…1024", max_connections);
  const std::initializer_list<std::pair<const char*, int>> waits = {
      {"idle_ms", idle_ms}, {"request_ms", request_ms}, {"read_ms", read_ms}, {"write_ms", write_ms}};
  for (const auto& [name, ms] : waits) {
    LFD_REQUIRE(ms >= 1 && ms <= 600000, "serve: {} {}; expected 1…600000 (ms)", name, ms);
  }
  LFD_REQUIRE(keep_alive_requests >= 1 && keep_alive_requests <= 100000, "serve: keep_alive_requests {}; expected 1…100000",
              keep_alive_requests);
  LFD_REQUIRE(max_header_bytes >= 1024 && max_header_bytes <= (1u << 20), "serve: max_header_bytes {}; expected 1024…1048576",
              max_header_bytes);
  LFD_REQUIRE(max_body_bytes <= (1u << 20), "serve: max_body_bytes {}; expected 0…1048576", max_body_bytes);
  LFD_REQUIRE(max_drained_bytes >= max_body_bytes && max_drained_bytes <= (1u << 30),
              "serve: max_drained_bytes {}; expected max_body_bytes ({})…1073741824", max_drained_bytes, max_body_bytes);
}

namespace {

using Clock = std::chrono::steady_clock;

// A chunked body's framing (sizes, CRLFs) on top of max_body_bytes of content.
constexpr size_t kChunkFraming = 1024;

template <typename F>
auto RetryOnEintr(F f) {
  for (;;) {
    const auto r = f();
    if (r >= 0 || errno != EINTR) return r;
  }
}

int Poll(pollfd* fds, nfds_t n, int timeout_ms) { return RetryOnEintr([&] { return ::poll(fds, n, timeout_ms); }); }

// What went wrong with a request, for the error's message (httplib itself says 400 or 413).
struct HttpRequestTrouble {
  bool headers_too_large = false;  // line and headers past max_header_bytes
  bool body_too_large = false;     // a body past max_body_bytes (chunked, or without a length)
  bool timed_out = false;          // not whole within request_ms, or a read waited read_ms
};

// A connection a worker holds; `reclaimed` once the listening thread closed it for a newcomer.
struct Connection {
  int fd = -1;
  bool reclaimed = false;
  bool busy = false;  // in a request
  std::list<Connection*>::iterator idle_at;
};

// httplib's Stream over one connection, kept across its requests (httplib's SocketStream, one
// per request, drops the bytes of a pipelined request it had buffered). Every wait also wakes
// when the server stops.
class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(int fd, const HttpLimits& limits, int wake) : fd_(fd), wake_(wake), limits_(limits), buffer_(4096) {}

  void StartRequest() {
    deadline_ = Clock::now() + std::chrono::milliseconds(limits_.request_ms);
    budget_ = limits_.max_header_bytes;
    in_body_ = false;
    body_ended_ = false;
    trouble_ = {};
    close_after_ = false;
    wrote_ = false;
  }
  // The headers are in: what the body may take.
  void StartBody(const httplib::Request& req) {
    in_body_ = true;
    budget_ = limits_.max_body_bytes + kChunkFraming;
    const bool declared = req.has_header("Content-Length"), chunked = req.has_header("Transfer-Encoding");
    const uint64_t length = declared ? req.get_header_value<uint64_t>("Content-Length") : 0;  // as httplib reads it
    if (declared && length > limits_.max_body_bytes) {
      // httplib answers 413 and reads the declared body to drop it: let it, up to a point.
      if (length <= limits_.max_drained_bytes) {
        budget_ = static_cast<size_t>(length);
      } else {
        budget_ = 0;
      }
      close_after_ = true;
    }
    // A body httplib will not read (a GET's) would be taken for the next request.
    const bool reads_body = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" || req.method == "DELETE" ||
                            req.method == "PRI";
    if (!reads_body && (chunked || length > 0)) close_after_ = true;
    // A request with neither has no body (RFC 9112 6.3), where httplib would wait for the
    // connection to close (`curl -X POST` hung until the read timeout).
    if (!declared && !chunked) body_ended_ = true;
  }
  bool Buffered() const { return offset_ < filled_; }
  const HttpRequestTrouble& trouble() const { return trouble_; }
  bool InTrouble() const { return trouble_.headers_too_large || trouble_.body_too_large || trouble_.timed_out; }
  bool close_after() const { return close_after_ || InTrouble(); }
  void CloseAfter() { close_after_ = true; }
  bool wrote() const { return wrote_; }
  const HttpLimits& limits() const { return limits_; }

  using httplib::Stream::write;
  bool is_readable() const override { return Buffered() || WaitReadable(); }

  bool is_writable() const override {
    pollfd p[2] = {{fd_, POLLOUT, 0}, {wake_, POLLIN, 0}};
    if (Poll(p, 2, limits_.write_ms) <= 0 || p[1].revents != 0) return false;
    return (p[0].revents & POLLOUT) != 0 && (p[0].revents & (POLLERR | POLLNVAL)) == 0;
  }

  ssize_t read(char* ptr, size_t size) override {
    if (body_ended_) return 0;
    if (!Buffered()) {
      if (budget_ == 0) {
        (in_body_ ? trouble_.body_too_large : trouble_.headers_too_large) = true;
        return -1;
      }
      if (!WaitReadable()) return -1;
      const ssize_t got = RetryOnEintr([&] { return ::recv(fd_, buffer_.data(), std::min(buffer_.size(), budget_), 0); });
      if (got <= 0) return got;
      budget_ -= static_cast<size_t>(got);
      offset_ = 0;
      filled_ = static_cast<size_t>(got);
    }
    const size_t n = std::min(size, filled_ - offset_);
    std::memcpy(ptr, buffer_.data() + offset_, n);
    offset_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    wrote_ = true;
    // The socket's SO_SNDTIMEO (write_ms) bounds a send that finds the buffer full again.
    return RetryOnEintr([&] { return ::send(fd_, ptr, size, MSG_NOSIGNAL); });
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override { Address(true, ip, port); }
  void get_local_ip_and_port(std::string& ip, int& port) const override { Address(false, ip, port); }
  socket_t socket() const override { return fd_; }

 private:
  // Waits for bytes within the read timeout and the request's deadline.
  bool WaitReadable() const {
    const auto now = Clock::now();
    if (now >= deadline_) {
      trouble_.timed_out = true;
      return false;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline_ - now).count() + 1;
    pollfd p[2] = {{fd_, POLLIN, 0}, {wake_, POLLIN, 0}};
    const int n = Poll(p, 2, static_cast<int>(std::min<int64_t>(limits_.read_ms, left)));
    if (n == 0) trouble_.timed_out = true;
    return n > 0 && p[1].revents == 0 && p[0].revents != 0;  // POLLHUP too: recv then says 0
  }

  void Address(bool peer, std::string& ip, int& port) const {
    sockaddr_storage address{};
    socklen_t length = sizeof(address);
    auto* a = reinterpret_cast<sockaddr*>(&address);
    if ((peer ? ::getpeername(fd_, a, &length) : ::getsockname(fd_, a, &length)) != 0) return;
    char host[NI_MAXHOST], service[NI_MAXSERV];
    if (::getnameinfo(a, length, host, sizeof(host), service, sizeof(service), NI_NUMERICHOST | NI_NUMERICSERV) == 0) {
      ip = host;
      port = std::atoi(service);
    }
  }

  int fd_, wake_;
  const HttpLimits& limits_;
  std::vector<char> buffer_;
  size_t offset_ = 0, filled_ = 0;
  Clock::time_point deadline_;
  size_t budget_ = 0;
  bool in_body_ = false, body_ended_ = false, close_after_ = false, wrote_ = false;
  mutable HttpRequestTrouble trouble_;
};

// The request this thread handles (its stream), and whether the listening thread is refusing
// the connection it hands over.
thread_local ConnectionStream* t_stream = nullptr;
thread_local bool t_refuse = false;

// An answer written without httplib: to a connection refused on the listening thread (which
// must not wait: the socket's buffer takes it whole), or when httplib wrote none.
void WriteRaw(int fd, int status, const char* reason, const std::string& error, int flags) {
  const std::string body = nlohmann::json{{"error", error}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::string reply = fmt::format(
      "HTTP/1.1 {} {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n{}\r\n{}", status, reason,
      body.size(), status == 503 ? "Retry-After: 1\r\n" : "", body);
  for (size_t sent = 0; sent < reply.size();) {
    const ssize_t n = RetryOnEintr([&] { return ::send(fd, reply.data() + sent, reply.size() - sent, MSG_NOSIGNAL | flags); });
    if (n <= 0) return;
    sent += static_cast<size_t>(n);
  }
}

// Closing a socket with bytes unread resets the connection, and the client, still sending,
// may lose the answer it was sent: so first say no more, then read what still comes for a
// little while (Apache's lingering close).
void LingeringClose(int fd, int wake) {
  ::shutdown(fd, SHUT_WR);
  const auto until = Clock::now() + std::chrono::seconds(1);
  char scratch[4096];
  for (size_t drained = 0; drained < (1u << 20) && Clock::now() < until;) {
    pollfd p[2] = {{fd, POLLIN, 0}, {wake, POLLIN, 0}};
    if (Poll(p, 2, 100) <= 0 || p[1].revents != 0) return;
    const ssize_t n = RetryOnEintr([&] { return ::recv(fd, scratch, sizeof(scratch), 0); });
    if (n <= 0) return;
    drained += static_cast<size_t>(n);
  }
}

std::string TroubleMessage(const HttpRequestTrouble& t, const HttpLimits& l, const httplib::Request& req, int* status) {
  if (t.timed_out) {
    *status = 408;
    return fmt::format("the request did not arrive whole within {} s (or its client sent nothing for {} s): the server's limit "
                       "(docs/api.md, Limits)",
                       l.request_ms / 1000.0, l.read_ms / 1000.0);
  }
  *status = 413;
  if (t.headers_too_large) {
    return fmt::format("the request is too large: its line and headers are over {} bytes, the server's limit (docs/api.md, Limits)",
                       l.max_header_bytes);
  }
  const std::string length = req.get_header_value("Content-Length");
  return fmt::format("the request is too large: its body is {} bytes, at most {} (docs/api.md, Limits); the API takes "
                     "parameters only, in the query string or as a form body",
                     length.empty() ? "over " + std::to_string(l.max_body_bytes) : fmt::format("{:.20}", length), l.max_body_bytes);
}

}  // namespace

struct LimitedHttpServer::Budget {
  explicit Budget(const HttpLimits& l) : limits(l) {
    LFD_REQUIRE(::pipe2(wake, O_CLOEXEC | O_NONBLOCK) == 0, "serve: cannot make a pipe: {}", std::strerror(errno));
  }
  ~Budget() {
    Stop();
    ::close(wake[0]);
    ::close(wake[1]);
  }

  // A new listen (cpp-httplib makes the queue once its loop runs): the pipe empty again.
  void Restart() {
    std::lock_guard<std::mutex> lock(mutex);
    stopping = false;
    char drain[64];
    while (::read(wake[0], drain, sizeof(drain)) > 0) {
    }
    ++listens;
    changed.notify_all();
  }

  // Under `mutex`: closes the oldest connection waiting for a request (its worker still holds
  // the fd open: it leaves `idle` under the mutex before closing it). False when none is.
  bool ReclaimOldest() {
    for (auto it = idle.begin(); it != idle.end(); ++it) {
      Connection* c = *it;
      pollfd p{c->fd, POLLIN, 0};
      if (Poll(&p, 1, 0) != 0) continue;  // its request (or its end) is arriving: not idle now
      ::shutdown(c->fd, SHUT_RDWR);
      c->reclaimed = true;
      idle.erase(it);
      ++reclaiming;
      ++counts.reclaimed;
      return true;
    }
    return false;
  }

  // Under `mutex`, for a newcomer: room within the budget (counting the connections closing
  // for earlier newcomers out), else the oldest idle connection's, else — while some
  // connection is only waiting for a worker or closing, not in a request — a short wait in
  // the queue (at most as many again). False: every connection is in the middle of a request.
  bool Admit() {
    const int max = limits.max_connections;
    if (counts.open - reclaiming < max) return true;
    if (ReclaimOldest()) return true;
    return counts.open - busy > 0 && counts.open < 2 * max;
  }

  // Waits for a request on `c` (idle, so reclaimable meanwhile); false when there will be none.
  bool AwaitRequest(Connection& c, const ConnectionStream& stream) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (c.busy) --busy;
      c.busy = false;
      if (stopping) return false;
      if (!stream.Buffered()) {
        c.idle_at = idle.insert(idle.end(), &c);
        // Over the budget (newcomers let in while others closed): the oldest idle go first.
        while (counts.open - reclaiming > limits.max_connections && ReclaimOldest()) {
        }
        changed.notify_all();
      }
    }
    bool ready = true;  // pipelined: the next request is already here
    if (!stream.Buffered()) {
      pollfd p[2] = {{c.fd, POLLIN, 0}, {wake[0], POLLIN, 0}};
      const int n = Poll(p, 2, limits.idle_ms);  // a reclaim (shutdown) wakes it too
      ready = n > 0 && p[1].revents == 0 && p[0].revents != 0;
    }
    std::lock_guard<std::mutex> lock(mutex);
    if (c.reclaimed) return false;
    if (!stream.Buffered()) idle.erase(c.idle_at);
    if (!ready || stopping) return false;
    c.busy = true;
    ++busy;
    return true;
  }

  void Closed(const Connection& c) {
    std::lock_guard<std::mutex> lock(mutex);
    --counts.open;
    if (c.busy) --busy;
    if (c.reclaimed) --reclaiming;
    changed.notify_all();
  }

  // Under `lock` (of `mutex`), on the listening thread: Admit, or — while connections it could
  // replace are still closing or not yet taken by a free worker (a loaded machine's workers lag
  // behind the listening thread) — Admit once they have, waiting at most `patience`. False:
  // nothing is about to make room, or nothing did in time.
  bool AdmitWhenRoom(std::unique_lock<std::mutex>& lock, std::chrono::milliseconds patience) {
    const auto until = std::chrono::steady_clock::now() + patience;
    for (;;) {
      if (stopping) return false;
      if (Admit()) return true;
      // Waiting helps only while a reclaimed connection is closing or a queued one is about to
      // be taken by a free worker (and become reclaimable); otherwise refuse now.
      if (reclaiming == 0 && (free_workers == 0 || jobs.empty())) return false;
      if (changed.wait_until(lock, until) == std::cv_status::timeout) return !stopping && Admit();
    }
  }

  void Work() {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      work.wait(lock, [&] { return !jobs.empty() || stopping; });
      if (jobs.empty()) break;  // stopping, and every connection handed over is closed
      std::function<void()> job = std::move(jobs.front());
      jobs.pop_front();
      --free_workers;
      lock.unlock();
      job();
      lock.lock();
      ++free_workers;
    }
    --free_workers;
  }

  void Stop() {
    std::vector<std::thread> done;
    {
      std::lock_guard<std::mutex> lock(mutex);
      stopping = true;
      done.swap(threads);
    }
    const char byte = 1;
    [[maybe_unused]] const ssize_t n = ::write(wake[1], &byte, 1);  // wakes every wait; full is as good
    work.notify_all();
    changed.notify_all();
    for (std::thread& t : done) t.join();
  }

  HttpLimits limits;
  mutable std::mutex mutex;
  std::condition_variable work;
  // A connection closed or began waiting for a request: room, or one to reclaim, for a newcomer.
  std::condition_variable changed;
  std::deque<std::function<void()>> jobs;  // connections waiting for a worker
  std::vector<std::thread> threads;
  int free_workers = 0;  // threads not serving a connection (those starting included)
  int listens = 0;       // listen loops started
  int busy = 0;          // connections in the middle of a request
  int reclaiming = 0;    // … closed by ReclaimOldest, their workers not done yet
  bool stopping = false;
  std::list<Connection*> idle;  // waiting for a request, oldest first
  HttpConnectionCounts counts;
  int wake[2] = {-1, -1};  // written when the server stops
};

class LimitedHttpServer::Queue final : public httplib::TaskQueue {
 public:
  explicit Queue(std::shared_ptr<Budget> budget) : b_(std::move(budget)) { b_->Restart(); }

  // On the listening thread, per accepted connection.
  void enqueue(std::function<void()> fn) override {
    {
      std::unique_lock<std::mutex> lock(b_->mutex);
      if (b_->AdmitWhenRoom(lock, std::chrono::milliseconds(2000))) {
        ++b_->counts.open;
        ++b_->counts.accepted;
        b_->jobs.push_back(std::move(fn));
        if (b_->free_workers < static_cast<int>(b_->jobs.size()) &&
            static_cast<int>(b_->threads.size()) < b_->limits.max_connections) {
          ++b_->free_workers;
          b_->threads.emplace_back([b = b_.get()] { b->Work(); });
        }
        b_->work.notify_one();
        return;
      }
      ++b_->counts.refused;
    }
    // fn is process_and_close_socket(sock): with t_refuse it answers 503 at once, here.
    t_refuse = true;
    fn();
    t_refuse = false;
  }

  void shutdown() override { b_->Stop(); }

 private:
  std::shared_ptr<Budget> b_;
};

LimitedHttpServer::LimitedHttpServer(const HttpLimits& limits) {
  limits.Check();
  budget_ = std::make_shared<Budget>(limits);
  new_task_queue = [budget = budget_] { return new Queue(budget); };
  // httplib sets these on each accepted socket (SO_RCVTIMEO, SO_SNDTIMEO) and announces the
  // keep-alive ones in its Keep-Alive header.
  set_read_timeout(limits.read_ms / 1000, (limits.read_ms % 1000) * 1000);
  set_write_timeout(limits.write_ms / 1000, (limits.write_ms % 1000) * 1000);
  set_keep_alive_timeout(std::max(1, limits.idle_ms / 1000));
  set_keep_alive_max_count(static_cast<size_t>(limits.keep_alive_requests));
  set_payload_max_length(limits.max_body_bytes);
  // A client that asks first (curl does for a large body) hears the 413 before it sends the body.
  // (httplib 0.11 answers any status but 100 and 417 with res.status, not the one returned.)
  set_expect_100_continue_handler([max = limits.max_body_bytes](const httplib::Request& req, httplib::Response& res) {
    if (req.get_header_value<uint64_t>("Content-Length") <= max) return 100;
    res.status = 413;
    return 413;
  });
}

LimitedHttpServer::~LimitedHttpServer() { budget_->Stop(); }

bool LimitedHttpServer::WaitUntilListening(std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(budget_->mutex);
  return budget_->changed.wait_for(lock, timeout, [&] { return budget_->listens > 0; });
}

HttpConnectionCounts LimitedHttpServer::connections() const {
  std::lock_guard<std::mutex> lock(budget_->mutex);
  HttpConnectionCounts c = budget_->counts;
  c.idle = static_cast<int>(budget_->idle.size());
  c.busy = budget_->busy;
  return c;
}

void LimitedHttpServer::WidenBacklog() {
  const socket_t sock = svr_sock_;
  if (sock != INVALID_SOCKET) ::listen(sock, SOMAXCONN);  // on a listening socket: a new backlog
}

std::optional<std::pair<int, std::string>> LimitedHttpServer::LimitRefusal(const httplib::Request& req, int status) {
  if (!t_stream) return std::nullopt;
  const HttpRequestTrouble& t = t_stream->trouble();
  if (status != 413 && !t_stream->InTrouble()) return std::nullopt;
  int refusal = 413;
  HttpRequestTrouble shown = t;
  if (status == 413) shown = {};  // httplib's own 413: the declared body (however its drain ended)
  std::string message = TroubleMessage(shown, t_stream->limits(), req, &refusal);
  t_stream->CloseAfter();
  return std::pair{refusal, std::move(message)};
}

bool LimitedHttpServer::process_and_close_socket(socket_t sock) {
  Budget& b = *budget_;
  if (t_refuse) {
    WriteRaw(sock, 503, "Service Unavailable",
             fmt::format("the server is busy: all {} connections it takes at once are in the middle of requests (docs/api.md, "
                         "Limits); try again",
                         b.limits.max_connections),
             MSG_DONTWAIT);
    // What the client already sent, so that closing does not reset the connection under the 503.
    char drain[4096];
    for (int i = 0; i < 16 && ::recv(sock, drain, sizeof(drain), MSG_DONTWAIT) > 0; ++i) {
    }
    ::shutdown(sock, SHUT_RDWR);
    ::close(sock);
    return false;
  }
  Connection c;
  c.fd = sock;
  ConnectionStream stream(sock, b.limits, b.wake[0]);
  bool ret = false;
  for (int left = b.limits.keep_alive_requests; left > 0 && svr_sock_ != INVALID_SOCKET; --left) {
    if (!b.AwaitRequest(c, stream)) break;
    stream.StartRequest();
    bool closed = false;
    t_stream = &stream;
    ret = process_request(stream, left == 1, closed, [&stream](httplib::Request& req) { stream.StartBody(req); });
    if (!stream.wrote() && stream.InTrouble()) {
      // A request line that never ended (or never came whole): httplib gives up without a word.
      int status = 0;
      const std::string message = TroubleMessage(stream.trouble(), b.limits, httplib::Request(), &status);
      WriteRaw(sock, status, status == 408 ? "Request Timeout" : "Payload Too Large", message, 0);
    }
    t_stream = nullptr;
    if (!ret || closed || stream.close_after()) break;
  }
  if (stream.close_after()) LingeringClose(sock, b.wake[0]);
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  b.Closed(c);
  return ret;
}

}  // namespace lfd
