#include "lfd/cluster/live_run.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <optional>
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
  LFD_REQUIRE(nodes >= 0, "front end: nodes {} must be ≥ 0", nodes);
  LFD_REQUIRE(wait_for_nodes >= 0, "front end: wait_for_nodes {} must be ≥ 0", wait_for_nodes);
}

nlohmann::json FrontEndReport::ToJson() const {
  nlohmann::json per_stream = nlohmann::json::object();
  double total = 0;
  for (const auto& [stream, b] : bytes) {
    per_stream[stream] = sent > 0 ? b / static_cast<double>(sent) : 0.0;
    total += b;
  }
  const double per_frame = sent > 0 ? total / static_cast<double>(sent) : 0.0;
  nlohmann::json j = {{"sent", sent},
                      {"dropped", dropped},
                      {"seconds", seconds},
                      {"fps", seconds > 0 ? sent / seconds : 0.0},
                      {"session", fmt::format("{:016x}", session)},
                      {"joins", joins},
                      {"keyframes_forced", keyframes_forced},
                      {"streams", bytes.size()},
                      {"bytes_per_frame", per_stream},
                      {"bytes_per_frame_total", per_frame},
                      {"mbps", seconds > 0 ? total * 8.0 / seconds / 1e6 : 0.0},
                      {"read", Stage(read_ms)},
                      {"retarget", Stage(retarget_ms)},
                      {"code", Stage(code_ms)}};
  if (!nodes.is_null()) j["nodes"] = nodes;
  return j;
}

FrontEndReport RunFrontEnd(FrameSource& source, const Display* display, const Sim3d& display_from_world,
                           FramePublisher& publisher, const FrontEndOptions& o, const std::atomic<bool>* stop,
                           ControlServer* control) {
  o.Check();
  LFD_REQUIRE(o.wait_for_nodes == 0 || control != nullptr, "front end: waiting for nodes needs the control channel");
  LFD_REQUIRE(!o.retarget || o.coding.reduction == StreamReduction::kNone,
              "front end: retargeting is for all-in-focus nodes, which read whole cameras: use reduction none");
  FrontEndReport r;
  r.session = NewStreamSession();
  std::vector<std::unique_ptr<StreamEncoder>> encoders;
  for (const StreamPlan& plan : PlanStreams(display, source.rig(), display_from_world, o.coding.reduction, o.nodes)) {
    r.bytes[plan.stream] = 0.0;
    encoders.push_back(std::make_unique<StreamEncoder>(source.rig(), plan, o.coding, r.session));
  }
  auto stopped = [&] { return stop && stop->load(); };
  if (o.wait_for_nodes > 0) {
    const auto until = std::chrono::steady_clock::now() + o.wait_timeout;
    while (control->joined() < o.wait_for_nodes && std::chrono::steady_clock::now() < until && !stopped()) {
      control->Serve(std::chrono::milliseconds(50));
    }
    LFD_REQUIRE(control->joined() >= o.wait_for_nodes, "front end: {} of {} nodes joined within {} ms",
                control->joined(), o.wait_for_nodes, o.wait_timeout.count());
    // A node joins once its subscriber is connecting; its subscription reaches the publisher a
    // moment later (ZeroMQ's slow joiner). The first frame is a keyframe anyway.
    const auto settle = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
    while (std::chrono::steady_clock::now() < settle) control->Serve(std::chrono::milliseconds(20));
    r.joins += control->TakeJoins().size();
  }
  const int total = o.count > 0 ? o.count : source.frames();  // 0: a live source, until stopped
  RetargetSmoother smoother(o.retarget ? o.retarget->options.max_change_mm_per_frame : 0.0);
  // Its plans are built once, before the first frame's clock starts.
  std::optional<CaptureRetargeter> retargeter;
  if (o.retarget && !o.retarget->given) retargeter.emplace(o.retarget->geometry, o.retarget->sweep);
  const auto period = o.fps > 0 ? std::chrono::nanoseconds(static_cast<int64_t>(1e9 / o.fps)) : std::chrono::nanoseconds(0);
  Timer timer;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; (total == 0 || i < total) && !stopped(); ++i) {
    Timer stage;
    const std::vector<cv::Mat> cameras = source.Read(i);
    r.read_ms.push_back(1e3 * stage.ElapsedSeconds());
    // The capture time: when the frame is in the front end's memory, as a camera delivers it
    // (reading a capture folder's files stands in for the cameras; its time is read_ms).
    const int64_t t = SteadyNs();
    std::string retarget_json;
    if (o.retarget) {
      stage.Restart();
      const FrontEndRetarget& rt = *o.retarget;
      const DepthRetarget f =
          rt.given ? *rt.given
                   : smoother.Next(retargeter->Retarget(rt.mode, cameras, rt.options).retarget);
      retarget_json = f.ToJson().dump();
      r.retarget_ms.push_back(1e3 * stage.ElapsedSeconds());
    }
    stage.Restart();
    std::vector<FrameMessage> messages;
    for (auto& e : encoders) {
      messages.push_back(e->Encode(cameras, static_cast<uint64_t>(i), t));
      messages.back().retarget_json = retarget_json;
    }
    r.code_ms.push_back(1e3 * stage.ElapsedSeconds());
    bool all = true;
    for (const FrameMessage& m : messages) {
      const std::string bytes = EncodeFrameMessage(m);
      if (publisher.PublishRaw(m.stream, bytes)) {
        r.bytes[m.stream] += static_cast<double>(bytes.size());
      } else {
        all = false;
      }
    }
    ++(all ? r.sent : r.dropped);
    next += period;
    if (control) {
      do {
        control->Serve(std::chrono::duration_cast<std::chrono::milliseconds>(next - std::chrono::steady_clock::now()));
      } while (std::chrono::steady_clock::now() < next);
      // A node that joined starts at the next frame: a keyframe on its stream.
      for (const int node : control->TakeJoins()) {
        ++r.joins;
        const std::string stream = NodeStreamName(o.coding.reduction, node);
        for (auto& e : encoders) {
          if (e->stream() == stream) {
            e->ForceKeyframe();
            ++r.keyframes_forced;
          }
        }
      }
    } else {
      std::this_thread::sleep_until(next);
    }
  }
  r.seconds = timer.ElapsedSeconds();
  if (control) r.nodes = control->NodesJson(std::chrono::milliseconds(3000));
  return r;
}

nlohmann::json NodeConfiguration(const JsonValue& display_json, const Rig& rig, const Sim3d& display_from_world,
                                 bool retarget_placement) {
  return {{"display", display_json.raw()},
          {"rig", RigToJson(rig)},
          {"display_from_world", Sim3ToJson(display_from_world)},
          {"placement", retarget_placement ? "retarget" : "capture"}};
}

NodeSetup NodeSetupFromConfiguration(const nlohmann::json& c) {
  const JsonValue j = JsonValue::Parse(c.dump(), "control channel configuration");
  j.ExpectOnlyKeys({"display", "rig", "display_from_world", "placement"});
  bool placed = false;
  if (j.Has("placement")) {
    const std::string p = j.Get("placement").AsString();
    if (p != "capture" && p != "retarget") j.Get("placement").Fail("\"capture\" or \"retarget\"");
    placed = p == "retarget";
  }
  return {DisplayFromJson(j.Get("display")), RigFromJson(j.Get("rig")), Sim3FromJson(j.Get("display_from_world")), placed};
}

nlohmann::json NodeReport::ToJson() const {
  return {{"received", received},
          {"rendered", rendered},
          {"skipped", skipped},
          {"rejected", rejected},
          {"failed", failed},
          {"late", late},
          {"waiting_for_keyframe", waiting},
          {"sessions", sessions},
          {"retargeted", retargeted},
          {"frames", {first_frame, last_frame}},
          {"seconds", seconds},
          {"fps", seconds > 0 ? rendered / seconds : 0.0},
          {"latency", Stage(latency_ms)},
          {"receive", Stage(receive_ms)},
          {"decode", Stage(decode_ms)},
          {"convert", Stage(convert_ms)},
          {"barrier", Stage(barrier_ms)},
          {"barrier_timeouts", barrier_timeouts},
          {"present", Stage(present_ms)}};
}

std::vector<std::string> NodeStreams(int node) { return {"display", NodeStreamName(StreamReduction::kNode, node)}; }

NodeReport RunNode(RenderNode& node, FrameSubscriber& sub, const NodeRunOptions& o, const std::atomic<bool>* stop,
                   Heartbeat* heartbeat) {
  NodeReport r;
  Timer timer;
  bool first = true;
  auto refused = [&](const FrameMessage& m, const InputError& e) {
    ++r.failed;  // a frame that decodes but does not fit: logged, the node goes on
    spdlog::error("node (modules {}…{}): frame {} not rendered: {}", node.first_module(), node.last_module() - 1,
                  m.frame_id, e.what());
  };
  // Frames passed over (behind, or late) still go through an H.264 stream's decoder.
  auto absorb = [&](const FrameMessage& m) {
    try {
      node.Absorb(m);
    } catch (const InputError& e) {
      refused(m, e);
    }
  };
  while (!(stop && stop->load()) && (o.frames == 0 || r.rendered < static_cast<uint64_t>(o.frames))) {
    const std::chrono::milliseconds wait =
        first && o.first_frame_timeout.count() > 0 ? o.first_frame_timeout : o.idle_timeout;
    const std::optional<FrameMessage> m = o.newest ? sub.ReceiveNewest(wait, absorb) : sub.Receive(wait);
    if (!m) break;  // idle: the stream ended
    const int64_t received_ns = SteadyNs();
    if (first) {
      r.first_frame = m->frame_id;
      first = false;
    }
    r.last_frame = m->frame_id;
    if (o.deadline.count() > 0 &&
        SteadyNs() - m->capture_time_ns > std::chrono::duration_cast<std::chrono::nanoseconds>(o.deadline).count()) {
      ++r.late;
      absorb(*m);
      continue;
    }
    try {
      NodeFrameTimings t;
      const std::optional<std::vector<cv::Mat>> modules = node.Render(*m, &t);
      if (!modules) continue;  // an H.264 stream before its keyframe
      Timer present;
      if (o.barrier) {
        if (!o.barrier->Wait(m->frame_id, o.barrier_timeout)) ++r.barrier_timeouts;
        r.barrier_ms.push_back(1e3 * present.ElapsedSeconds());
        present.Restart();
      }
      for (Presenter* p : o.presenters) p->Present(*m, node.first_module(), *modules);
      r.receive_ms.push_back(1e-6 * static_cast<double>(received_ns - m->capture_time_ns));
      r.decode_ms.push_back(1e3 * t.decode_s);
      r.convert_ms.push_back(1e3 * t.convert_s);
      r.present_ms.push_back(1e3 * present.ElapsedSeconds());
      r.latency_ms.push_back(1e-6 * static_cast<double>(SteadyNs() - m->capture_time_ns));
      ++r.rendered;
    } catch (const InputError& e) {
      refused(*m, e);
    }
    if (heartbeat) {
      heartbeat->Update({{"received", sub.received()}, {"rendered", r.rendered}, {"skipped", sub.skipped()},
                         {"rejected", sub.rejected()}, {"failed", r.failed}, {"late", r.late},
                         {"last_frame", r.last_frame}});
    }
  }
  r.received = sub.received();
  r.skipped = sub.skipped();
  r.rejected = sub.rejected();
  r.waiting = node.decoder().waiting();
  r.sessions = node.decoder().sessions();
  r.retargeted = node.retargeted();
  r.seconds = timer.ElapsedSeconds();
  return r;
}

nlohmann::json RunCluster(const Display& d, FrameSource& source, const Sim3d& display_from_world,
                          const ClusterRunOptions& o) {
  LFD_REQUIRE(o.nodes >= 1 && o.nodes <= d.num_nodes(), "cluster run: {} nodes; expected 1 … {}, the nodes display {} has",
              o.nodes, d.num_nodes(), d.name());
  const std::string endpoint = o.endpoint.empty() ? fmt::format("ipc:///tmp/lfd-cluster-{}", ::getpid()) : o.endpoint;
  FramePublisherOptions po;
  po.send_high_water_mark = 16;
  FramePublisher pub(endpoint, po);
  std::vector<std::unique_ptr<RenderNode>> nodes;
  std::vector<std::unique_ptr<FrameSubscriber>> subs;
  for (int k = 0; k < o.nodes; ++k) {
    nodes.push_back(std::make_unique<RenderNode>(d, k, source.rig(), display_from_world, o.node));
    subs.push_back(std::make_unique<FrameSubscriber>(endpoint, NodeStreams(k)));
  }
  const std::string barrier_endpoint = fmt::format("ipc:///tmp/lfd-cluster-{}-barrier", ::getpid());
  std::optional<SwapBarrierCoordinator> coordinator;
  std::vector<std::unique_ptr<SwapBarrier>> barriers;
  if (o.swap_barrier) {
    coordinator.emplace(barrier_endpoint, o.nodes, std::chrono::milliseconds(200));
    for (int k = 0; k < o.nodes; ++k) barriers.push_back(std::make_unique<SwapBarrier>(barrier_endpoint, k));
  }
  // ZeroMQ's slow joiner: a subscription takes a moment to reach the publisher, longer on a
  // loaded machine, and a node that misses the first frames of an H.264 stream loses the GOP.
  // Probe each node's stream (subscribed last) until every subscriber has heard its probe, then
  // drain the probes, before any node runs.
  {
    std::vector<bool> heard(static_cast<size_t>(o.nodes), false);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::count(heard.begin(), heard.end(), false) > 0 && std::chrono::steady_clock::now() < until) {
      for (int k = 0; k < o.nodes; ++k) {
        FrameMessage probe;
        probe.frame_id = UINT64_MAX;
        probe.stream = NodeStreams(k).back();
        if (!heard[static_cast<size_t>(k)]) pub.Publish(probe);
      }
      for (int k = 0; k < o.nodes; ++k) {
        if (!heard[static_cast<size_t>(k)] && subs[static_cast<size_t>(k)]->Receive(std::chrono::milliseconds(20))) heard[static_cast<size_t>(k)] = true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (auto& sub : subs) {
      while (sub->Receive(std::chrono::milliseconds(0))) {
      }
    }
  }
  std::vector<NodeReport> reports(static_cast<size_t>(o.nodes));
  std::vector<LastFramePresenter> last(static_cast<size_t>(o.nodes));
  std::vector<std::unique_ptr<FolderPresenter>> folders;
  std::vector<std::thread> threads;
  std::atomic<bool> stop_nodes{false};  // the front end failed: the nodes stop, then its error goes on
  for (int k = 0; k < o.nodes; ++k) {
    NodeRunOptions no;
    no.idle_timeout = o.idle_timeout;
    no.first_frame_timeout = std::max(o.idle_timeout, std::chrono::milliseconds(60000));  // the front end's set-up
    no.newest = false;
    if (o.swap_barrier) no.barrier = barriers[static_cast<size_t>(k)].get();
    if (o.assembled) no.presenters.push_back(&last[static_cast<size_t>(k)]);
    if (!o.out.empty()) {
      const std::filesystem::path folder = o.out / fmt::format("node_{}", k);
      std::filesystem::create_directories(folder);
      folders.push_back(std::make_unique<FolderPresenter>(folder));
      no.presenters.push_back(folders.back().get());
    }
    threads.emplace_back(
        [&, k, no] { reports[static_cast<size_t>(k)] = RunNode(*nodes[k], *subs[k], no, &stop_nodes); });
  }
  FrontEndOptions fo = o.front_end;
  fo.nodes = o.nodes;  // per-node streams for the nodes that run
  FrontEndReport front;
  try {
    front = RunFrontEnd(source, &d, display_from_world, pub, fo);
  } catch (...) {
    stop_nodes = true;
    for (std::thread& t : threads) t.join();
    throw;
  }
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
  if (o.assembled) {
    o.assembled->clear();
    for (int m = 0; m < d.num_modules(); ++m) {
      o.assembled->push_back(cv::Mat::zeros(d.module(m).height(), d.module(m).width(), CV_8UC3));
    }
    for (const LastFramePresenter& p : last) {
      for (size_t k = 0; k < p.modules().size(); ++k) p.modules()[k].copyTo((*o.assembled)[static_cast<size_t>(p.first_module()) + k]);
    }
  }
  if (coordinator) j["swap_barrier"] = {{"released", coordinator->released()}, {"timed_out", coordinator->timed_out()}};
  return j;
}

}  // namespace lfd
