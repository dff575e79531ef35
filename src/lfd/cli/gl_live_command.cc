// lfd gl run --stream / lfd gl node: an OpenGL program's frames live over the cluster's
// transport, each frame sent on its own with the state it needs, and re-rendered by each node
// for its own modules (docs/gl.md "Live").
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "lfd/cli/commands.h"
#include "lfd/cli/gl_program.h"
#include "lfd/cluster/frame_transport.h"
#include "lfd/cluster/presenter.h"
#include "lfd/display/display_json.h"
#include "lfd/gl/gl_replay.h"
#include "lfd/gl/gl_stream.h"
#include "lfd/gl/module_renderer.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

constexpr size_t kHeader = 8;

uint32_t U32At(const std::string& b, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(b[at + static_cast<size_t>(i)])) << (8 * i);
  return v;
}

}  // namespace

// Runs `command` with the interposer sending frames over a socket, and publishes each one,
// self-contained, on `endpoint` as stream "gl". Returns the frames published.
int64_t StreamGlProgram(const std::vector<std::string>& command, const std::string& endpoint, int64_t frames_wanted, double seconds,
                        const std::string& wrapper) {
  int fds[2];
  LFD_REQUIRE(socketpair(AF_UNIX, SOCK_STREAM, 0, fds) == 0, "gl run: cannot make a socket pair: {}", std::strerror(errno));
  FramePublisher publisher(endpoint);
  InterposedProgram program(command, wrapper, {{"LFD_GL_SOCKET", std::to_string(fds[1])}}, fds[0]);
  close(fds[1]);
  GlStateTracker tracker;
  std::string buffer;
  int64_t published = 0;
  size_t frame_start = 0;  // where the current frame's first record begins in buffer
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  while (published < frames_wanted && std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds)) {
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    char chunk[1 << 16];
    const ssize_t n = read(fds[0], chunk, sizeof chunk);
    if (n <= 0) break;  // the program ended
    buffer.append(chunk, static_cast<size_t>(n));
    // Whole records; a frame ends at its kFrameEnd.
    size_t pos = frame_start == 0 ? kHeader : frame_start;
    if (buffer.size() < kHeader) continue;
    while (buffer.size() - pos >= 8) {
      const uint32_t length = U32At(buffer, pos + 4);
      if (buffer.size() - pos - 8 < length) break;
      const auto op = static_cast<GlOp>(static_cast<uint8_t>(buffer[pos]) | (static_cast<uint8_t>(buffer[pos + 1]) << 8));
      const size_t next = pos + 8 + length;
      if (op == GlOp::kFrameEnd) {
        // This frame's records (without its begin and end), behind the state built so far.
        const size_t begin = (frame_start == 0 ? kHeader : frame_start) + 12;  // skip kFrameBegin (8 + 4)
        GlStreamWriter message;
        message.Add(GlOp::kFrameBegin, {static_cast<uint32_t>(published)});
        tracker.WriteState(&message);
        std::string bytes(message.bytes().begin(), message.bytes().end());
        bytes.append(buffer, begin, pos - begin);
        GlStreamWriter end;
        end.Clear(false);
        end.Add(GlOp::kFrameEnd);
        bytes.append(end.bytes().begin(), end.bytes().end());
        try {
          const std::vector<GlFrame> parsed = ParseGlStream(bytes, fmt::format("frame {}", published));
          tracker.Advance(parsed.at(0));
          FrameMessage m;
          m.frame_id = static_cast<uint64_t>(published);
          m.capture_time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
          m.stream = "gl";
          m.parts.push_back({0, FrameCodec::kRaw, std::move(bytes)});
          publisher.Publish(m);
          ++published;
        } catch (const InputError& e) {
          error = e.what();
          spdlog::error("gl run: a frame of {} is refused: {}", command[0], error);
        }
        frame_start = next;
        if (published >= frames_wanted) break;
      }
      pos = next;
    }
    // Drop what is published; keep the frame under way.
    if (frame_start > kHeader) {
      buffer.erase(kHeader, frame_start - kHeader);
      frame_start = kHeader;
    }
  }
  close(fds[0]);  // the interposer stops recording; the program is stopped
  program.Stop();
  return published;
}

namespace {

struct NodeArgs {
  std::string endpoint, display = "lfd72", out, shm;
  int node = 0, count = 10, idle_ms = 5000;
};

void RunGlNode(const NodeArgs& a) {
  const Display display = LoadDisplay(a.display);
  LFD_REQUIRE(a.node >= 0 && a.node < display.num_nodes(), "gl node: node {} is not one of {}'s 0…{}", a.node, display.name(),
              display.num_nodes() - 1);
  const auto [first, last] = display.ModulesOfNode(a.node);
  LFD_REQUIRE(!a.out.empty() || !a.shm.empty(), "gl node: give --out DIR, --shm NAME or both");
  std::optional<StagingFolder> folder;
  if (!a.out.empty()) folder.emplace(a.out, output_kind::kNodeFrames);
  std::optional<ShmRingPresenter> ring;
  if (!a.shm.empty()) ring.emplace(a.shm);
  FrameSubscriber subscriber(a.endpoint, "gl");
  std::optional<ModuleRenderer> renderer;
  int rendered = 0;
  double seconds = 0;
  Timer timer;
  while (rendered < a.count) {
    const std::optional<FrameMessage> m = subscriber.ReceiveNewest(std::chrono::milliseconds(a.idle_ms));
    if (!m) break;
    timer.Restart();
    try {
      LFD_REQUIRE(m->parts.size() == 1, "gl node: frame {}: {} parts; expected the frame's stream", m->frame_id, m->parts.size());
      const std::vector<GlFrame> frames = ParseGlStream(m->parts[0].bytes, fmt::format("frame {}", m->frame_id));
      const EyeFrame frame = ReplayEyeFrame(frames, 0);
      if (!renderer) renderer.emplace(display);
      renderer->SetFrame(frame);
      std::vector<cv::Mat> images;
      for (int module = first; module < last; ++module) images.push_back(renderer->Render(module).colour);
      if (ring) ring->Present(*m, first, images);  // for a display driver (lfd cluster ring reads it)
      if (folder) {
        const auto dir = folder->path() / fmt::format("frame_{:04d}", rendered);
        std::filesystem::create_directories(dir);
        for (size_t i = 0; i < images.size(); ++i) WritePng(dir / fmt::format("module_{:03d}.png", first + static_cast<int>(i)), images[i]);
      }
      ++rendered;
      seconds += timer.ElapsedSeconds();
    } catch (const InputError& e) {
      spdlog::error("gl node {}: {}; the node goes on", a.node, e.what());  // a bad frame does not stop the node
    }
  }
  const nlohmann::json report = {{"node", a.node},
                                              {"modules", {first, last}},
                                              {"frames", rendered},
                                              {"received", subscriber.received()},
                                              {"skipped", subscriber.skipped()},
                                              {"rejected", subscriber.rejected()},
                                              {"ms_per_frame", rendered ? 1000 * seconds / rendered : 0.0}};
  if (folder) {
    WriteJsonFile(folder->path() / "node.json", report);
    folder->Commit();
  }
  std::printf("node %d: %d frames rendered (modules %d…%d), %llu received, %llu skipped, %.0f ms a frame\n", a.node, rendered, first, last - 1,
              static_cast<unsigned long long>(subscriber.received()), static_cast<unsigned long long>(subscriber.skipped()),
              rendered ? 1000 * seconds / rendered : 0.0);
  LFD_REQUIRE(rendered > 0, "gl node: no frame arrived on {} within {} ms", a.endpoint, a.idle_ms);
}

}  // namespace

void AddGlNodeCommand(CLI::App& gl) {
  auto a = std::make_shared<NodeArgs>();
  CLI::App* node = gl.add_subcommand("node", "A render node for a live OpenGL stream: each frame re-rendered for this node's modules");
  node->add_option("--endpoint", a->endpoint, "Where `lfd gl run --stream` publishes (tcp://host:port, ipc://path)")->required();
  node->add_option("--display", a->display, "Display preset or JSON file")->capture_default_str();
  node->add_option("--node", a->node, "This node's number")->capture_default_str();
  node->add_option("--count", a->count, "Frames to render, then stop")->check(CLI::Range(1, 10000000))->capture_default_str();
  node->add_option("--idle-ms", a->idle_ms, "Stop when no frame comes this long")->check(CLI::Range(10, 3600000))->capture_default_str();
  node->add_option("--out", a->out, "Output folder: frame_NNNN/module_XXX.png and node.json");
  node->add_option("--shm", a->shm, "Present to a shared-memory ring of this name for a display driver (read: lfd cluster ring)");
  node->callback([a] { RunGlNode(*a); });
}

}  // namespace lfd::cli
