#include "lfd/cluster/live_run.h"

#include <algorithm>
#include <memory>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/geometry/transform_json.h"
#include "lfd/util/error.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"
#include "lfd/util/timer.h"

namespace lfd {
namespace {

int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

nlohmann::json Stage(std::vector<double> v) {
  if (v.empty()) return {{"median_ms", nullptr}, {"p99_ms", nullptr}};
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))]; };
  return {{"median_ms", at(0.5)}, {"p99_ms", at(0.99)}};
}

}  // namespace

void FrontEndOptions::Check() const {
  coding.Check();
  LFD_REQUIRE(count >= 0, "front end: count {} must be ≥ 0", count);
  LFD_REQUIRE(std::isfinite(fps) && fps >= 0.0 && fps <= 1000.0, "front end: fps {} must be 0 … 1000", fps);
}

nlohmann::json FrontEndReport::ToJson() const {
  return {{"sent", sent}, {"dropped", dropped}, {"seconds", seconds}, {"fps", seconds > 0 ? sent / seconds : 0.0}};
}

FrontEndReport RunFrontEnd(const CaptureFolder& capture, FramePublisher& publisher, const FrontEndOptions& o,
                           const std::atomic<bool>* stop, ControlServer* control) {
  o.Check();
  FrontEndReport r;
  CaptureFrameReader reader(capture);
  const int total = o.count > 0 ? o.count : capture.frames;
  const auto period = o.fps > 0 ? std::chrono::nanoseconds(static_cast<int64_t>(1e9 / o.fps)) : std::chrono::nanoseconds(0);
  Timer timer;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < total && !(stop && stop->load()); ++i) {
    const int64_t t = SteadyNs();
    const std::vector<cv::Mat> cameras = reader.Read(i % capture.frames);
    if (publisher.Publish(EncodeMultiviewFrame(capture.rig, cameras, static_cast<uint64_t>(i), t, o.coding))) {
      ++r.sent;
    } else {
      ++r.dropped;
    }
    next += period;
    if (control) {
      do {
        control->Serve(std::chrono::duration_cast<std::chrono::milliseconds>(next - std::chrono::steady_clock::now()));
      } while (std::chrono::steady_clock::now() < next);
    } else {
      std::this_thread::sleep_until(next);
    }
  }
  r.seconds = timer.ElapsedSeconds();
  return r;
}

nlohmann::json NodeConfiguration(const JsonValue& display_json, const Rig& rig, const Sim3d& display_from_world) {
  return {{"display", display_json.raw()}, {"rig", RigToJson(rig)}, {"display_from_world", Sim3ToJson(display_from_world)}};
}

NodeSetup NodeSetupFromConfiguration(const nlohmann::json& c) {
  const JsonValue j = JsonValue::Parse(c.dump(), "control channel configuration");
  return {DisplayFromJson(j.Get("display")), RigFromJson(j.Get("rig")), Sim3FromJson(j.Get("display_from_world"))};
}

nlohmann::json NodeReport::ToJson() const {
  return {{"received", received},
          {"rendered", rendered},
          {"skipped", skipped},
          {"rejected", rejected},
          {"failed", failed},
          {"late", late},
          {"frames", {first_frame, last_frame}},
          {"seconds", seconds},
          {"fps", seconds > 0 ? rendered / seconds : 0.0},
          {"latency", Stage(latency_ms)},
          {"decode", Stage(decode_ms)},
          {"convert", Stage(convert_ms)},
          {"present", Stage(present_ms)}};
}

NodeReport RunNode(const RenderNode& node, FrameSubscriber& sub, const NodeRunOptions& o, const std::atomic<bool>* stop) {
  NodeReport r;
  Timer timer;
  bool first = true;
  while (!(stop && stop->load()) && (o.frames == 0 || r.rendered < static_cast<uint64_t>(o.frames))) {
    const std::optional<FrameMessage> m = o.newest ? sub.ReceiveNewest(o.idle_timeout) : sub.Receive(o.idle_timeout);
    if (!m) break;  // idle: the stream ended
    if (first) {
      r.first_frame = m->frame_id;
      first = false;
    }
    r.last_frame = m->frame_id;
    if (o.deadline.count() > 0 &&
        SteadyNs() - m->capture_time_ns > std::chrono::duration_cast<std::chrono::nanoseconds>(o.deadline).count()) {
      ++r.late;
      continue;
    }
    try {
      NodeFrameTimings t;
      const std::vector<cv::Mat> modules = node.Render(*m, &t);
      Timer present;
      for (size_t k = 0; k < modules.size() && !o.out.empty(); ++k) {
        WritePng(o.out / fmt::format("module_{:03d}.png", node.first_module() + static_cast<int>(k)), modules[k]);
      }
      r.decode_ms.push_back(1e3 * t.decode_s);
      r.convert_ms.push_back(1e3 * t.convert_s);
      r.present_ms.push_back(1e3 * present.ElapsedSeconds());
      r.latency_ms.push_back(1e-6 * static_cast<double>(SteadyNs() - m->capture_time_ns));
      ++r.rendered;
    } catch (const InputError& e) {
      ++r.failed;  // a frame that decodes but does not fit: logged, the node goes on
      spdlog::error("node frames {}…: frame {} not rendered: {}", node.first_module(), m->frame_id, e.what());
    }
  }
  r.received = sub.received();
  r.skipped = sub.skipped();
  r.rejected = sub.rejected();
  r.seconds = timer.ElapsedSeconds();
  return r;
}

nlohmann::json RunCluster(const Display& d, const CaptureFolder& capture, const Sim3d& display_from_world,
                          const ClusterRunOptions& o) {
  LFD_REQUIRE(o.nodes >= 1 && o.nodes <= d.num_nodes(), "cluster run: {} nodes, display {} has {}", o.nodes, d.name(),
              d.num_nodes());
  const std::string endpoint = o.endpoint.empty() ? fmt::format("ipc:///tmp/lfd-cluster-{}", ::getpid()) : o.endpoint;
  FramePublisherOptions po;
  po.send_high_water_mark = 16;
  FramePublisher pub(endpoint, po);
  std::vector<std::unique_ptr<RenderNode>> nodes;
  std::vector<std::unique_ptr<FrameSubscriber>> subs;
  for (int k = 0; k < o.nodes; ++k) {
    nodes.push_back(std::make_unique<RenderNode>(d, k, capture.rig, display_from_world));
    subs.push_back(std::make_unique<FrameSubscriber>(endpoint, "display"));
  }
  std::vector<NodeReport> reports(static_cast<size_t>(o.nodes));
  std::vector<std::thread> threads;
  for (int k = 0; k < o.nodes; ++k) {
    NodeRunOptions no;
    no.idle_timeout = o.idle_timeout;
    no.newest = false;
    if (!o.out.empty()) {
      no.out = o.out / fmt::format("node_{}", k);
      std::filesystem::create_directories(no.out);
    }
    threads.emplace_back([&, k, no] { reports[static_cast<size_t>(k)] = RunNode(*nodes[k], *subs[k], no); });
  }
  // PUB/SUB subscriptions take a moment to reach the publisher (ZeroMQ's slow joiner).
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const FrontEndReport front = RunFrontEnd(capture, pub, o.front_end);
  for (std::thread& t : threads) t.join();
  nlohmann::json j = {{"endpoint", endpoint}, {"front_end", front.ToJson()}, {"nodes", nlohmann::json::array()}};
  uint64_t lost = 0;
  for (int k = 0; k < o.nodes; ++k) {
    const NodeReport& r = reports[static_cast<size_t>(k)];
    nlohmann::json rj = r.ToJson();
    const uint64_t seen = r.rendered + r.failed;
    rj["node"] = k;
    rj["lost"] = front.sent > seen ? front.sent - seen : 0;
    lost += rj["lost"].get<uint64_t>();
    j["nodes"].push_back(rj);
  }
  j["lost"] = lost;
  return j;
}

}  // namespace lfd
