// lfd frontend | node | cluster run: the live system (docs/cluster.md).
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/cli/retarget_setup.h"
#include "lfd/cluster/live_run.h"
#include "lfd/cluster/window_presenter.h"
#include "lfd/display/display_json.h"
#include "lfd/emulate/emulator.h"
#include "lfd/emulate/module_images.h"
#include "lfd/util/image_io.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/transmit/video_coding.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/log.h"

namespace lfd::cli {
namespace {

FrameCodec ParseCodec(const std::string& s) {
  if (s == "jpeg") return FrameCodec::kJpeg;
  if (s == "png") return FrameCodec::kPng;
  if (s == "h264") return FrameCodec::kH264;
  return FrameCodec::kRaw;
}

// How the front end reduces and codes its streams (lfd frontend, lfd cluster run).
struct CodingArgs {
  std::string reduce = "none", codec = "jpeg", preset = "veryfast";
  int quality = 90, gop = 15, crf = 23;

  StreamCodingOptions Options(double fps) const {
    StreamCodingOptions o;
    o.reduction = ParseStreamReduction(reduce);
    o.codec = ParseCodec(codec);
    o.jpeg_quality = quality;
    o.h264.gop = gop;
    o.h264.crf = crf;
    o.h264.preset = preset;
    o.h264.fps = fps > 0 ? fps : 25.0;
    return o;
  }
};

void AddCodingOptions(CLI::App* c, CodingArgs* a) {
  c->add_option("--reduce", a->reduce, "Send whole cameras (none), the display's used pixels (display) or per-node streams (node)")
      ->check(CLI::IsMember({"none", "display", "node"}))
      ->capture_default_str();
  c->add_option("--codec", a->codec, "Per-camera coding, or h264 for the packed frame (with --reduce display|node)")
      ->check(CLI::IsMember({"jpeg", "png", "raw", "h264"}))
      ->capture_default_str();
  c->add_option("--jpeg-quality", a->quality, "JPEG quality")->check(CLI::Range(1, 100))->capture_default_str();
  c->add_option("--gop", a->gop, "H.264 keyframe period in frames")->check(CLI::Range(1, 10000))->capture_default_str();
  c->add_option("--crf", a->crf, "H.264 constant rate factor")->check(CLI::Range(0, 51))->capture_default_str();
  c->add_option("--preset", a->preset, "x264 speed preset")->check(CLI::IsMember(X264Presets()))->capture_default_str();
}

struct FrontEndArgs {
  std::string capture, rig, endpoint, display, control, barrier, retarget = "none", retarget_options;
  std::vector<std::string> cameras;
  CodingArgs coding;
  int count = 0, nodes = 0, wait_nodes = 0, wait_ms = 30000;
  double fps = 15.0;
  bool json = false, preload = false;
};

struct NodeArgs {
  std::string display, capture, endpoint, out, control, barrier, shm, window_capture, method = "plain", aif_options;
  int node = 0, frames = 0, idle_ms = 3000, deadline_ms = 0, heartbeat_ms = 1000, monitor = -1, join_ms = 30000;
  bool all_frames = false, json = false, window = false, vsync = false;
};

struct ClusterArgs {
  std::string display, capture, endpoint, out, view_out, eye, method = "plain", aif_options, retarget = "none",
                                                                retarget_options;
  CodingArgs coding;
  int nodes = 4, count = 0, idle_ms = 2000;
  double fps = 15.0;
  bool json = false, preload = false, swap_barrier = false;
};

}  // namespace

void AddClusterCommands(CLI::App& app) {
  auto f = std::make_shared<FrontEndArgs>();
  CLI::App* fe = app.add_subcommand("frontend", "Publish multiview frames to render nodes (live)");
  auto* cap = fe->add_option("--capture", f->capture, "Capture folder (image frames or videos; looped to --count)");
  auto* cams = fe->add_option("--cameras", f->cameras, "Live cameras instead: one device per rig camera (e.g. /dev/video0), in rig order")
                   ->delimiter(',')
                   ->excludes(cap);
  fe->add_option("--rig", f->rig, "Rig preset or JSON file of the live cameras")->needs(cams);
  fe->add_option("--endpoint", f->endpoint, "ZeroMQ endpoint: tcp://HOST:PORT, ipc://PATH or norm://GROUP:PORT")->required();
  fe->add_option("--count", f->count, "Frames to send, a capture looped (default: each frame once; live: until stopped)")
      ->check(CLI::NonNegativeNumber);
  fe->add_option("--fps", f->fps, "Send rate (0: as fast as possible)")->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  AddCodingOptions(fe, &f->coding);
  fe->add_option("--display", f->display, "Display preset or JSON file (for --reduce display|node and --control)");
  fe->add_option("--nodes", f->nodes, "Per-node streams for nodes 0 … N−1 (default: every node of the display)")
      ->check(CLI::NonNegativeNumber);
  auto* control = fe->add_option("--control", f->control,
                                 "Serve the nodes' joins, configuration (display, rig, placement) and heartbeats here: tcp:// or ipc://");
  fe->add_option("--wait-nodes", f->wait_nodes, "Before the first frame, wait for this many nodes to join")
      ->check(CLI::NonNegativeNumber)
      ->needs(control);
  fe->add_option("--wait-ms", f->wait_ms, "How long to wait for them")->check(CLI::Range(1, 3600000))->capture_default_str();
  AddRetargetOptions(fe, &f->retarget, &f->retarget_options);
  fe->add_option("--barrier", f->barrier, "Coordinate the nodes' swap barrier here (tcp:// or ipc://; --nodes of them)");
  fe->add_flag("--preload", f->preload, "Read the capture's frames into memory first (as cameras deliver them)")->needs(cap);
  fe->add_flag("--json", f->json, "Print the report as JSON");
  fe->callback([f] {
    if (f->capture.empty() == f->cameras.empty()) throw UsageError("frontend: give --capture, or --cameras with --rig");
    if (!f->cameras.empty() && f->rig.empty()) throw UsageError("frontend --cameras needs --rig");
    const StreamCodingOptions coding = f->coding.Options(f->fps);
    const bool needs_display = coding.reduction != StreamReduction::kNone || !f->control.empty();
    if (needs_display && f->display.empty()) throw UsageError("frontend: --reduce display|node and --control need --display");
    std::optional<CaptureFolder> capture;
    std::optional<Rig> rig;
    std::unique_ptr<FrameSource> source;
    if (!f->capture.empty()) {
      capture = OpenCapture(f->capture);
      source = std::make_unique<CaptureFrameSource>(*capture, f->preload);
    } else {
      rig = LoadRig(f->rig);
      source = std::make_unique<LiveCameraSource>(*rig, f->cameras);
    }
    std::optional<Display> display;
    Sim3d display_from_world;
    if (!f->display.empty()) {
      display = LoadDisplay(f->display);
      display_from_world = capture ? CaptureDisplayFromWorld(*capture, *display) : RigMatchedDisplayFromWorld(*rig, *display);
    }
    // Retargeting (all-in-focus nodes): a function per frame from the cameras, the capture
    // placed at the screen-filling scale for every node.
    const RetargetChoice retarget_choice = ParseRetargetChoice(f->retarget, f->retarget_options);
    std::optional<FrontEndRetarget> retarget;
    if (retarget_choice.active()) {
      if (!capture || !display) throw UsageError("frontend --retarget needs --capture and --display");
      retarget = FrontEndRetargetOf(retarget_choice, *display, *capture, f->capture, AllInFocusOptions().sweep,
                                    &display_from_world);
    }
    FramePublisher pub(f->endpoint);
    std::optional<SwapBarrierCoordinator> coordinator;
    if (!f->barrier.empty()) {
      if (f->nodes <= 0) throw UsageError("frontend --barrier needs --nodes (how many nodes present together)");
      coordinator.emplace(f->barrier, f->nodes, std::chrono::milliseconds(200));
    }
    std::optional<ControlServer> server;
    if (!f->control.empty()) {
      server.emplace(f->control, NodeConfiguration(LoadDisplayJson(f->display), source->rig(), display_from_world,
                                                   retarget.has_value()));
    }
    FrontEndOptions o;
    o.count = f->count;
    o.fps = f->fps;
    o.coding = coding;
    o.nodes = f->nodes;
    o.wait_for_nodes = f->wait_nodes;
    o.wait_timeout = std::chrono::milliseconds(f->wait_ms);
    o.retarget = retarget;
    const FrontEndReport r =
        RunFrontEnd(*source, display ? &*display : nullptr, display_from_world, pub, o, nullptr, server ? &*server : nullptr);
    std::printf("%s\n", f->json ? r.ToJson().dump(2).c_str()
                                : fmt::format("sent {} frames in {:.1f} s ({:.1f} fps), {} refused, {:.1f} KB a frame on {} streams",
                                              r.sent, r.seconds, r.seconds > 0 ? r.sent / r.seconds : 0.0, r.dropped,
                                              r.ToJson()["bytes_per_frame_total"].get<double>() / 1e3, r.bytes.size())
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
  nd->add_option("--join-ms", n->join_ms, "With --control: how long to wait for the front end to answer the join")
      ->check(CLI::Range(1, 3600000))
      ->capture_default_str();
  nd->add_option("--heartbeat-ms", n->heartbeat_ms, "With --control: a heartbeat with the node's counts this often")
      ->check(CLI::Range(10, 600000))
      ->capture_default_str();
  nd->add_option("--method", n->method, "Conversion: plain, or all-in-focus (with the front end's retargeting, when it sends one)")
      ->check(CLI::IsMember({"plain", "all-in-focus"}))
      ->capture_default_str();
  nd->add_option("--aif-options", n->aif_options, "all-in-focus: options file (JSON, docs/all-in-focus.md)");
  nd->add_option("--shm", n->shm, "Present to a shared-memory ring /dev/shm/NAME for a display driver (docs/cluster.md)");
  auto* window = nd->add_flag("--window", n->window, "Present in a window spanning the node's module outputs (GLFW + OpenGL)");
  nd->add_option("--monitor", n->monitor, "With --window: full screen on this monitor (0, 1, …)")->check(CLI::NonNegativeNumber)->needs(window);
  nd->add_flag("--vsync", n->vsync, "With --window: swap at the monitor's refresh")->needs(window);
  nd->add_option("--window-capture", n->window_capture, "With --window: at the end, write what the window showed (PNG)")
      ->needs(window);
  nd->add_option("--barrier", n->barrier, "Present each frame together with the other nodes: the front end's --barrier endpoint");
  nd->add_flag("--all-frames", n->all_frames, "Render every frame instead of skipping to the newest when behind");
  nd->add_flag("--json", n->json, "Print the report as JSON");
  nd->callback([n] {
    if (n->control.empty() == (n->display.empty() || n->capture.empty())) {
      throw UsageError("node: give --control, or --display and --capture");
    }
    // The subscriber first, so that the stream is being heard when the front end hears the join
    // and sends this node a keyframe.
    FrameSubscriber sub(n->endpoint, NodeStreams(n->node));
    std::optional<NodeSetup> setup;
    std::unique_ptr<Heartbeat> heartbeat;
    if (!n->control.empty()) {
      setup = NodeSetupFromConfiguration(
          ControlRequest(n->control, {{"type", "join"}, {"node", n->node}}, std::chrono::milliseconds(n->join_ms))["configuration"]);
      heartbeat = std::make_unique<Heartbeat>(n->control, n->node, std::chrono::milliseconds(n->heartbeat_ms));
    } else {
      const Display d = LoadDisplay(n->display);
      const CaptureFolder capture = OpenCapture(n->capture);
      setup = NodeSetup{d, capture.rig, CaptureDisplayFromWorld(capture, d)};
    }
    RenderNodeOptions node_options;
    node_options.all_in_focus = n->method == "all-in-focus";
    if (!n->aif_options.empty()) node_options.all_in_focus_options = AllInFocusOptionsFromJson(JsonValue::Load(n->aif_options));
    node_options.placed_for_retarget = setup->placed_for_retarget && node_options.all_in_focus;
    RenderNode node(setup->display, n->node, setup->rig, setup->display_from_world, node_options);
    std::optional<StagingFolder> staging;
    std::optional<FolderPresenter> folder;
    NodeRunOptions o;
    o.frames = n->frames;
    o.idle_timeout = std::chrono::milliseconds(n->idle_ms);
    o.newest = !n->all_frames;
    o.deadline = std::chrono::milliseconds(n->deadline_ms);
    if (!n->out.empty()) {
      staging.emplace(n->out, output_kind::kNodeFrames);
      folder.emplace(staging->path());
      o.presenters.push_back(&*folder);
    }
    std::optional<ShmRingPresenter> shm;
    if (!n->shm.empty()) {
      shm.emplace(n->shm);
      o.presenters.push_back(&*shm);
    }
    std::unique_ptr<WindowPresenter> window;
    if (n->window) {
      WindowOptions wo;
      wo.monitor = n->monitor;
      wo.vsync = n->vsync;
      wo.read_back = !n->window_capture.empty();
      wo.title = fmt::format("lfd node {} (modules {}…{})", n->node, node.first_module(), node.last_module() - 1);
      window = std::make_unique<WindowPresenter>(wo);
      o.presenters.push_back(window.get());
    }
    std::optional<SwapBarrier> barrier;
    if (!n->barrier.empty()) {
      barrier.emplace(n->barrier, n->node);
      o.barrier = &*barrier;
    }
    const NodeReport r = RunNode(node, sub, o, nullptr, heartbeat.get());
    if (window && !n->window_capture.empty() && r.rendered > 0) WritePng(n->window_capture, window->ReadBack());
    if (staging) staging->Commit();
    nlohmann::json report = r.ToJson();
    if (heartbeat) report["heartbeats"] = {{"sent", heartbeat->sent()}, {"unanswered", heartbeat->unanswered()}};
    std::printf("%s\n", n->json ? report.dump(2).c_str()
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
  AddCodingOptions(run, &c->coding);
  run->add_option("--view-out", c->view_out, "The aggregator: the emulated view (PNG) of the nodes' newest module images")
      ->check([](const std::string& v) { return v.ends_with(".png") ? "" : "--view-out must name a .png file"; });
  run->add_option("--eye", c->eye, "Its eye x,y,z in display mm (default: the central observer)");
  run->add_flag("--swap-barrier", c->swap_barrier, "All nodes present each frame together");
  run->add_option("--method", c->method, "The nodes' conversion: plain or all-in-focus")
      ->check(CLI::IsMember({"plain", "all-in-focus"}))
      ->capture_default_str();
  run->add_option("--aif-options", c->aif_options, "All-in-focus options file (JSON, docs/all-in-focus.md)");
  AddRetargetOptions(run, &c->retarget, &c->retarget_options);
  run->add_flag("--preload", c->preload, "Read the capture's frames into memory first (as cameras deliver them)");
  run->add_flag("--json", c->json, "Print the report as JSON");
  run->callback([c] {
    const Display d = LoadDisplay(c->display);
    const CaptureFolder capture = OpenCapture(c->capture);
    CaptureFrameSource source(capture, c->preload);
    std::optional<StagingFolder> staging;
    if (!c->out.empty()) staging.emplace(c->out, output_kind::kNodeFrames);
    ClusterRunOptions o;
    o.nodes = c->nodes;
    o.endpoint = c->endpoint;
    o.front_end.count = c->count;
    o.front_end.fps = c->fps;
    o.front_end.coding = c->coding.Options(c->fps);
    o.swap_barrier = c->swap_barrier;
    o.node.all_in_focus = c->method == "all-in-focus";
    if (!c->aif_options.empty()) {
      if (!o.node.all_in_focus) throw UsageError("cluster run --aif-options needs --method all-in-focus");
      o.node.all_in_focus_options = AllInFocusOptionsFromJson(JsonValue::Load(c->aif_options));
    }
    // Retargeting as lfd frontend does it: a function per frame from the cameras, sent with
    // the frame, the capture placed at the screen-filling scale for every node.
    Sim3d display_from_world = CaptureDisplayFromWorld(capture, d);
    const RetargetChoice retarget_choice = ParseRetargetChoice(c->retarget, c->retarget_options);
    if (retarget_choice.active()) {
      if (!o.node.all_in_focus) throw UsageError("cluster run --retarget needs --method all-in-focus (plain nodes sample the screen plane)");
      o.front_end.retarget = FrontEndRetargetOf(retarget_choice, d, capture, c->capture,
                                                o.node.all_in_focus_options.sweep, &display_from_world);
      o.node.placed_for_retarget = true;
    }
    const Eigen::Vector3d eye = c->eye.empty() ? d.observer() : ParseEye("--eye", c->eye);
    ModuleImages assembled;
    if (!c->view_out.empty()) o.assembled = &assembled.images;
    o.idle_timeout = std::chrono::milliseconds(c->idle_ms);
    if (staging) o.out = staging->path();
    nlohmann::json j = RunCluster(d, source, display_from_world, o);
    if (staging) staging->Commit();
    if (!c->view_out.empty()) {
      WritePng(c->view_out, Emulator(d).Render(assembled, eye).image);
      j["view"] = {{"file", c->view_out}, {"eye", {eye.x(), eye.y(), eye.z()}}};
    }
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

  // What a display driver sees: the newest frame of a node's shared-memory ring.
  auto ring = std::make_shared<std::pair<std::string, std::string>>();
  CLI::App* rd = cluster->add_subcommand("ring", "Read the newest frame of a node's shared-memory ring (lfd node --shm)");
  rd->add_option("--name", ring->first, "Ring name (/dev/shm/NAME)")->required();
  rd->add_option("--out", ring->second, "Folder: its module_NNN.png (default: print the ring's state only)");
  rd->callback([ring] {
    const ShmRingReader reader(ring->first);
    const ShmRingGeometry& g = reader.geometry();
    const std::optional<ShmRingFrame> f = reader.Latest();
    std::printf("ring %s: %d slots of %d modules (%d…%d) of %d×%d; ", ring->first.c_str(), g.slots, g.modules,
                g.first_module, g.first_module + g.modules - 1, g.width, g.height);
    if (!f) {
      std::printf("no frame yet\n");
      return;
    }
    std::printf("newest frame %llu\n", static_cast<unsigned long long>(f->frame_id));
    if (ring->second.empty()) return;
    StagingFolder staging(ring->second, output_kind::kModuleImages);
    for (size_t k = 0; k < f->modules.size(); ++k) {
      WritePng(staging.path() / fmt::format("module_{:03d}.png", g.first_module + static_cast<int>(k)), f->modules[k]);
    }
    staging.Commit();
  });
}

}  // namespace lfd::cli
