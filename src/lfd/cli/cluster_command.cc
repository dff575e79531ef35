// lfd frontend | node | cluster run: the live system (docs/cluster.md).
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "lfd/cli/commands.h"
#include "lfd/cluster/live_run.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/log.h"

namespace lfd::cli {
namespace {

FrameCodec ParseCodec(const std::string& s) {
  if (s == "jpeg") return FrameCodec::kJpeg;
  if (s == "png") return FrameCodec::kPng;
  return FrameCodec::kRaw;
}

struct FrontEndArgs {
  std::string capture, endpoint, codec = "jpeg", display, control;
  int count = 0, quality = 90;
  double fps = 15.0;
  bool json = false;
};

struct NodeArgs {
  std::string display, capture, endpoint, out, control;
  int node = 0, frames = 0, idle_ms = 3000, deadline_ms = 0;
  bool all_frames = false, json = false;
};

struct ClusterArgs {
  std::string display, capture, endpoint, codec = "jpeg", out;
  int nodes = 4, count = 0, quality = 90, idle_ms = 2000;
  double fps = 15.0;
  bool json = false;
};

void AddCodingOptions(CLI::App* c, std::string* codec, int* quality) {
  c->add_option("--codec", *codec, "Per-camera coding")->check(CLI::IsMember({"jpeg", "png", "raw"}))->capture_default_str();
  c->add_option("--jpeg-quality", *quality, "JPEG quality")->check(CLI::Range(1, 100))->capture_default_str();
}

}  // namespace

void AddClusterCommands(CLI::App& app) {
  auto f = std::make_shared<FrontEndArgs>();
  CLI::App* fe = app.add_subcommand("frontend", "Publish a capture's frames to render nodes (live)");
  fe->add_option("--capture", f->capture, "Capture folder")->required();
  fe->add_option("--endpoint", f->endpoint, "ZeroMQ endpoint: tcp://HOST:PORT, ipc://PATH or norm://GROUP:PORT")->required();
  fe->add_option("--count", f->count, "Frames to send, the capture looped (default: each frame once)")->check(CLI::NonNegativeNumber);
  fe->add_option("--fps", f->fps, "Send rate (0: as fast as possible)")->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  AddCodingOptions(fe, &f->codec, &f->quality);
  auto* control = fe->add_option("--control", f->control,
                                 "Serve the nodes' configuration (display, rig, placement) here: tcp:// or ipc://");
  fe->add_option("--display", f->display, "Display preset or JSON file (with --control)")->needs(control);
  fe->add_flag("--json", f->json, "Print the report as JSON");
  fe->callback([f] {
    const CaptureFolder capture = OpenCapture(f->capture);
    FramePublisher pub(f->endpoint);
    std::optional<ControlServer> server;
    if (!f->control.empty()) {
      if (f->display.empty()) throw UsageError("frontend --control needs --display");
      server.emplace(f->control, NodeConfiguration(LoadDisplayJson(f->display), capture.rig,
                                                   CaptureDisplayFromWorld(capture, LoadDisplay(f->display))));
    }
    FrontEndOptions o;
    o.count = f->count;
    o.fps = f->fps;
    o.coding.codec = ParseCodec(f->codec);
    o.coding.jpeg_quality = f->quality;
    const FrontEndReport r = RunFrontEnd(capture, pub, o, nullptr, server ? &*server : nullptr);
    std::printf("%s\n", f->json ? r.ToJson().dump(2).c_str()
                                : fmt::format("sent {} frames in {:.1f} s ({:.1f} fps), {} refused", r.sent, r.seconds,
                                              r.seconds > 0 ? r.sent / r.seconds : 0.0, r.dropped)
                                      .c_str());
  });

  auto n = std::make_shared<NodeArgs>();
  CLI::App* nd = app.add_subcommand("node", "Receive frames and render one node's modules (live)");
  nd->add_option("--display", n->display, "Display preset or JSON file (without --control)");
  nd->add_option("--node", n->node, "Render node index")->check(CLI::NonNegativeNumber)->required();
  nd->add_option("--capture", n->capture, "Capture folder for the rig and its placement (without --control)");
  nd->add_option("--control", n->control, "Fetch display, rig and placement from the front end's control channel");
  nd->add_option("--endpoint", n->endpoint, "ZeroMQ endpoint of the front end")->required();
  nd->add_option("--frames", n->frames, "Stop after rendering N frames (default: when idle)")->check(CLI::NonNegativeNumber);
  nd->add_option("--idle-ms", n->idle_ms, "Stop when nothing arrives for this long")->check(CLI::Range(1, 3600000))->capture_default_str();
  nd->add_option("--out", n->out, "Present to this folder: the newest frame's module_NNN.png");
  nd->add_option("--deadline-ms", n->deadline_ms, "Never show frames older than this at receipt (0: no deadline)")
      ->check(CLI::NonNegativeNumber);
  nd->add_flag("--all-frames", n->all_frames, "Render every frame instead of skipping to the newest when behind");
  nd->add_flag("--json", n->json, "Print the report as JSON");
  nd->callback([n] {
    if (n->control.empty() == (n->display.empty() || n->capture.empty())) {
      throw UsageError("node: give --control, or --display and --capture");
    }
    std::optional<NodeSetup> setup;
    if (!n->control.empty()) {
      setup = NodeSetupFromConfiguration(
          ControlRequest(n->control, {{"type", "config"}, {"node", n->node}}, std::chrono::seconds(10))["configuration"]);
    } else {
      const Display d = LoadDisplay(n->display);
      const CaptureFolder capture = OpenCapture(n->capture);
      setup = NodeSetup{d, capture.rig, CaptureDisplayFromWorld(capture, d)};
    }
    const RenderNode node(setup->display, n->node, setup->rig, setup->display_from_world);
    FrameSubscriber sub(n->endpoint, "display");
    std::optional<StagingFolder> staging;
    NodeRunOptions o;
    o.frames = n->frames;
    o.idle_timeout = std::chrono::milliseconds(n->idle_ms);
    o.newest = !n->all_frames;
    o.deadline = std::chrono::milliseconds(n->deadline_ms);
    if (!n->out.empty()) {
      staging.emplace(n->out);
      o.out = staging->path();
    }
    const NodeReport r = RunNode(node, sub, o);
    if (staging) staging->Commit();
    std::printf("%s\n", n->json ? r.ToJson().dump(2).c_str()
                                : fmt::format("node {}: received {}, rendered {}, skipped {}, rejected {}, failed {}",
                                              n->node, r.received, r.rendered, r.skipped, r.rejected, r.failed)
                                      .c_str());
  });

  CLI::App* cluster = app.add_subcommand("cluster", "The live system on one machine");
  cluster->require_subcommand(1);
  auto c = std::make_shared<ClusterArgs>();
  CLI::App* run = cluster->add_subcommand("run", "A front end and N render nodes (threads) over one endpoint");
  run->add_option("--display", c->display, "Display preset or JSON file")->required();
  run->add_option("--capture", c->capture, "Capture folder")->required();
  run->add_option("--nodes", c->nodes, "Nodes 0 … N−1")->check(CLI::PositiveNumber)->capture_default_str();
  run->add_option("--count", c->count, "Frames to send, the capture looped (default: each frame once)")->check(CLI::NonNegativeNumber);
  run->add_option("--fps", c->fps, "Send rate")->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  run->add_option("--endpoint", c->endpoint, "ZeroMQ endpoint (default: an ipc:// path of this run's own)");
  run->add_option("--out", c->out, "Folder: node_K/module_NNN.png of the newest frame each node rendered");
  AddCodingOptions(run, &c->codec, &c->quality);
  run->add_flag("--json", c->json, "Print the report as JSON");
  run->callback([c] {
    const Display d = LoadDisplay(c->display);
    const CaptureFolder capture = OpenCapture(c->capture);
    std::optional<StagingFolder> staging;
    if (!c->out.empty()) staging.emplace(c->out);
    ClusterRunOptions o;
    o.nodes = c->nodes;
    o.endpoint = c->endpoint;
    o.front_end.count = c->count;
    o.front_end.fps = c->fps;
    o.front_end.coding.codec = ParseCodec(c->codec);
    o.front_end.coding.jpeg_quality = c->quality;
    o.idle_timeout = std::chrono::milliseconds(c->idle_ms);
    if (staging) o.out = staging->path();
    const nlohmann::json j = RunCluster(d, capture, CaptureDisplayFromWorld(capture, d), o);
    if (staging) staging->Commit();
    if (c->json) {
      std::printf("%s\n", j.dump(2).c_str());
      return;
    }
    std::printf("front end: sent %llu frames in %.1f s\n",
                static_cast<unsigned long long>(j["front_end"]["sent"].get<uint64_t>()),
                j["front_end"]["seconds"].get<double>());
    for (const auto& r : j["nodes"]) {
      std::printf("node %d: rendered %llu, lost %llu, latency median %.1f ms, p99 %.1f ms\n", r["node"].get<int>(),
                  static_cast<unsigned long long>(r["rendered"].get<uint64_t>()),
                  static_cast<unsigned long long>(r["lost"].get<uint64_t>()),
                  r["latency"]["median_ms"].is_null() ? 0.0 : r["latency"]["median_ms"].get<double>(),
                  r["latency"]["p99_ms"].is_null() ? 0.0 : r["latency"]["p99_ms"].get<double>());
    }
  });
}

}  // namespace lfd::cli
