#pragma once
// The live loops (docs/cluster.md): a front end that reads a capture's frames, codes them and
// publishes them at a rate, and a node that receives, renders its modules, presents them and
// accounts for every frame. `lfd frontend`, `lfd node` and `lfd cluster run` are these loops.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfd/cluster/control_channel.h"
#include "lfd/cluster/frame_source.h"
#include "lfd/cluster/frame_transport.h"
#include "lfd/cluster/presenter.h"
#include "lfd/cluster/render_node.h"
#include "lfd/cluster/stream_coding.h"
#include "lfd/cluster/swap_barrier.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/retarget/capture_retarget.h"

namespace lfd {

// The front end's retargeting (thesis 4.5.1): a function per frame from the cameras
// (retarget/capture_retarget.h), smoothed over frames, sent with every frame as metadata.
struct FrontEndRetarget {
  RetargetMode mode = RetargetMode::kAdaptive;
  std::optional<DepthRetarget> given;  // a fixed function instead
  CaptureRetargetGeometry geometry;    // display_from_world of the streams is geometry.placed_from_world
  DepthSweepOptions sweep;
  RetargetOptions options;
};

struct FrontEndOptions {
  int count = 0;       // frames to send (a finite source looped); 0: every frame once (live: until stopped)
  double fps = 15.0;   // the send rate (the thesis' cameras: 15 Hz); 0: as fast as it goes
  StreamCodingOptions coding;
  int nodes = 0;       // per-node streams for nodes 0 … nodes − 1 (0: every node of the display)
  // Before the first frame, wait until this many nodes have joined over the control channel
  // (then a settling pause for their subscriptions to reach the publisher); 0: start at once.
  int wait_for_nodes = 0;
  std::chrono::milliseconds wait_timeout{30000};
  std::optional<FrontEndRetarget> retarget;
  void Check() const;
};

struct FrontEndReport {
  uint64_t sent = 0, dropped = 0, keyframes_forced = 0, joins = 0;
  double seconds = 0.0;
  uint64_t session = 0;
  std::map<std::string, double> bytes;  // coded bytes sent per stream, all frames
  std::vector<double> read_ms, retarget_ms, code_ms;  // per frame: source read, retargeting, coding of every stream
  nlohmann::json nodes;                  // ControlServer::NodesJson at the end (with control)
  // sent, rates, the mean coded bytes per frame of each stream and their sum, stage medians.
  nlohmann::json ToJson() const;
};

// Sends frames until `count` (or the source) is done or `stop` is set, on the streams of
// `coding.reduction` for `display` (PlanStreams; may be null for whole cameras). Frame ids count up from 0 within a session;
// capture_time_ns is the steady clock when the frame was read. Between frames it answers
// `control`'s requests when given, and a node's join forces a keyframe on its stream.
FrontEndReport RunFrontEnd(FrameSource& source, const Display* display, const Sim3d& display_from_world,
                           FramePublisher& publisher, const FrontEndOptions& options,
                           const std::atomic<bool>* stop = nullptr, ControlServer* control = nullptr);

// What the control channel hands a node: {"display": display JSON, "rig": rig JSON,
// "display_from_world": the placement, "placement": "capture" or "retarget" (the placed frame
// of the front end's retargeting)}.
nlohmann::json NodeConfiguration(const JsonValue& display_json, const Rig& rig, const Sim3d& display_from_world,
                                 bool retarget_placement = false);
struct NodeSetup {
  Display display;
  Rig rig;
  Sim3d display_from_world;
  bool placed_for_retarget = false;
};
// InputError naming the field when the configuration is broken.
NodeSetup NodeSetupFromConfiguration(const nlohmann::json& configuration);

struct NodeRunOptions {
  int frames = 0;                                  // stop after rendering this many; 0: until idle
  std::chrono::milliseconds idle_timeout{3000};    // stop when nothing arrives for this long
  // How long to wait for the first frame; 0: idle_timeout. A node started beside its front end
  // (lfd cluster run, the demo) waits out the front end's set-up, which on a loaded machine can
  // take longer than the idle timeout between frames.
  std::chrono::milliseconds first_frame_timeout{0};
  std::vector<Presenter*> presenters;              // where each frame goes: a folder, shared memory, a window
  bool newest = true;                              // behind: skip to the newest frame
  // Frames older than this at receipt (capture → now) are never shown, only counted in
  // `late`; 0: no deadline.
  std::chrono::milliseconds deadline{0};
  // When given, every frame waits at the swap barrier before it is presented.
  SwapBarrier* barrier = nullptr;
  std::chrono::milliseconds barrier_timeout{1000};
};

struct NodeReport {
  // waiting: frames of an H.264 stream before its keyframe; sessions: front-end sessions heard
  // retargeted: frames converted through the front end's retargeting function
  uint64_t received = 0, rendered = 0, skipped = 0, rejected = 0, failed = 0, late = 0, waiting = 0, sessions = 0,
           retargeted = 0;
  uint64_t first_frame = 0, last_frame = 0;
  // Per rendered frame: capture → presented, and its stages: capture → received (coding,
  // sending, queueing), decode, convert, present.
  std::vector<double> latency_ms, receive_ms, decode_ms, convert_ms, barrier_ms, present_ms;
  uint64_t barrier_timeouts = 0;
  double seconds = 0.0;
  // Counts, rate and the median and 99th percentile of each stage.
  nlohmann::json ToJson() const;
};

// Receives and renders until done; `heartbeat`, when given, gets the node's counts after every
// frame for its next beat.
NodeReport RunNode(RenderNode& node, FrameSubscriber& subscriber, const NodeRunOptions& options,
                   const std::atomic<bool>* stop = nullptr, Heartbeat* heartbeat = nullptr);
// The streams node `node` subscribes to: "display" and "node/K" (whichever the front end sends).
std::vector<std::string> NodeStreams(int node);

struct ClusterRunOptions {
  int nodes = 4;                                // nodes 0 … nodes − 1
  std::string endpoint;                         // empty: an ipc:// path of this process's own
  FrontEndOptions front_end;
  std::chrono::milliseconds idle_timeout{2000};
  std::filesystem::path out;                    // node_K/module_NNN.png of each node's newest frame; empty: none
  bool swap_barrier = false;                    // all nodes present each frame together
  RenderNodeOptions node;                       // plain or all-in-focus
  // When given: the display's every module image, each node's newest frame (black for the
  // modules of nodes that did not run) — the aggregator's input (lfd cluster run --view-out).
  std::vector<cv::Mat>* assembled = nullptr;
};

// A front end and nodes (threads, one subscriber each) over one endpoint: the JSON of
// `lfd cluster run` (front_end, nodes[] with lost = sent − rendered − failed, lost).
nlohmann::json RunCluster(const Display& display, FrameSource& source, const Sim3d& display_from_world,
                          const ClusterRunOptions& options);

}  // namespace lfd
