// `lfd frontend`, `lfd node` and `lfd cluster run` over the real binary (docs/cluster.md).
#include <gmock/gmock.h>
#include <spawn.h>
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>

#include "tests/cli_fixture.h"
#include "tests/cli_process.h"

namespace {

using ::testing::HasSubstr;
using lfd::testing::Cli;
using lfd::testing::Process;
using lfd::testing::Result;
using lfd::testing::WaitUntil;
using lfd::testing::kTinyDisplay;
using lfd::testing::kTinyRig;

// The tiny display, a capture of `default` on its observer line, and the endpoints of a live
// run inside the test's folder.
class LiveCli : public Cli {
 protected:
  void MakeCapture(int frames) {
    display = WriteFile("tiny.json", kTinyDisplay);
    const std::string rig = WriteFile("rig.json", kTinyRig);
    cap = (dir_ / "cap").string();
    data = "ipc://" + (dir_ / "data").string();
    control = "ipc://" + (dir_ / "control").string();
    ASSERT_EQ(Run("scene render-rig --scene default --rig " + rig + " --frames " + std::to_string(frames) +
                  " --on-observer-line " + display + " --out " + cap).code, 0);
  }
  // The newest frame in a node's shared-memory ring, read as a display driver would (lfd
  // cluster ring); -1 while the ring is not there or holds no frame. The tests that kill a
  // process mid-stream wait on this — the node has rendered that far — not on the clock.
  long long NewestRingFrame(const std::string& ring) {
    const Result r = Run("cluster ring --name " + ring);
    const size_t at = r.out.find("newest frame ");
    return r.code == 0 && at != std::string::npos ? std::stoll(r.out.substr(at + 13)) : -1;
  }
  // A ring its node, killed, left behind.
  static void RemoveRing(const std::string& ring) {
    std::error_code ec;
    std::filesystem::remove("/dev/shm/" + ring, ec);
  }
  std::string display, cap, data, control;
};

double Psnr(const cv::Mat& a, const cv::Mat& b) {
  const double mse = cv::norm(a, b, cv::NORM_L2SQR) / static_cast<double>(a.total() * a.channels());
  return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

// A node killed mid-stream (SIGKILL) and started again joins, gets a keyframe on its own H.264
// stream at once, and renders what direct conversion of those frames gives; the front end
// never waits for it, dead or alive.
TEST_F(LiveCli, ANodeKilledMidStreamRejoinsAtAKeyframeAndRendersCorrectly) {
  ASSERT_NO_FATAL_FAILURE(MakeCapture(4));
  const int count = 150, fps = 30, gop = 60;
  Process front("frontend --capture " + cap + " --display " + display + " --endpoint " + data + " --control " + control +
                    " --reduce node --codec h264 --crf 12 --gop " + std::to_string(gop) + " --count " +
                    std::to_string(count) + " --fps " + std::to_string(fps) + " --wait-nodes 1 --json",
                dir_ / "front.json");
  const std::string ring = "lfd-cli-killed-" + std::to_string(::getpid());
  {
    Process first("node --node 1 --control " + control + " --endpoint " + data + " --idle-ms 3000 --shm " + ring + " --json",
                  dir_ / "first.json");
    // The front end is streaming and this node has rendered its frames 0…5 or more; then it
    // dies without a word.
    EXPECT_TRUE(WaitUntil([&] { return NewestRingFrame(ring) >= 5; })) << first.Err();
  }
  RemoveRing(ring);
  const std::string out = (dir_ / "modules").string();
  Process second("node --node 1 --control " + control + " --endpoint " + data + " --idle-ms 1500 --all-frames --json --out " + out,
                 dir_ / "second.json");
  EXPECT_EQ(second.Wait(), 0);
  EXPECT_EQ(front.Wait(), 0);
  const nlohmann::json f = front.Json(), n = second.Json();
  EXPECT_EQ(f["sent"], count);
  EXPECT_LT(f["seconds"].get<double>(), count / static_cast<double>(fps) + 1.5) << "the front end waited for a node";
  EXPECT_EQ(f["joins"], 2);
  EXPECT_GE(f["keyframes_forced"], 1);
  // The rejoined node started within one keyframe period — at once, thanks to the forced keyframe.
  EXPECT_LT(n["waiting_for_keyframe"].get<int>(), gop) << n.dump();
  EXPECT_LE(n["waiting_for_keyframe"].get<int>(), 2) << n.dump();
  EXPECT_GT(n["rendered"].get<int>(), 20);
  EXPECT_EQ(n["rejected"], 0);
  EXPECT_EQ(n["failed"], 0);
  const int last = n["frames"][1].get<int>();
  EXPECT_EQ(last, count - 1);
  // What it presented (the last frame) against direct conversion of that capture frame: H.264's
  // 4:2:0 chroma on these 64 × 48 cameras' fine strips costs the rest (about 30 dB even at
  // --crf 0; lossless streams are exact, StreamCoding.ReducedStreamsConvertExactlyAndCarryLess).
  ASSERT_EQ(Run("convert --display " + display + " --capture " + cap + " --frame " + std::to_string(last % 4) +
                " --modules 2:4 --out " + (dir_ / "direct").string()).code, 0);
  for (const char* module : {"module_002.png", "module_003.png"}) {
    const cv::Mat a = cv::imread((dir_ / "modules" / module).string()), b = cv::imread((dir_ / "direct" / module).string());
    ASSERT_FALSE(a.empty() || b.empty()) << module;
    EXPECT_GT(Psnr(a, b), 27.0) << module;
  }
  // The front end heard the node's heartbeats.
  ASSERT_TRUE(f.contains("nodes"));
  EXPECT_GE(f["nodes"][0]["heartbeats"].get<int>(), 1);
  EXPECT_GE(n["heartbeats"]["sent"].get<int>(), 1) << n.dump();
}

// The front end restarted on the same endpoint: the node, never restarted, hears the new
// stream (a new session, frame ids from 0 again) and renders it.
TEST_F(LiveCli, ANodeResumesOnARestartedFrontEndsStream) {
  ASSERT_NO_FATAL_FAILURE(MakeCapture(2));
  const std::string ring = "lfd-cli-resumes-" + std::to_string(::getpid());
  // --idle-ms: the node ends when nothing has come that long — long enough for the second front
  // end to start on a loaded machine.
  Process node("node --node 0 --display " + display + " --capture " + cap + " --endpoint " + data +
                   " --idle-ms 4000 --all-frames --shm " + ring + " --json",
               dir_ / "node.json");
  const std::string front = "frontend --capture " + cap + " --endpoint " + data + " --reduce display --display " + display +
                            " --codec h264 --gop 5 --json";
  {
    Process a(front + " --fps 40 --count 200", dir_ / "a.json");
    // Killed in mid-stream, once the node has rendered its frames 0…5 or more.
    EXPECT_TRUE(WaitUntil([&] { return NewestRingFrame(ring) >= 5; })) << node.Err();
  }
  // 20 frames a second: the node's reconnection (ZeroMQ retries every 100 ms) and the wait for
  // the new stream's next keyframe cost a few frames at most.
  Process b(front + " --fps 20 --count 40", dir_ / "b.json");
  EXPECT_EQ(b.Wait(), 0);
  EXPECT_EQ(node.Wait(), 0);
  const nlohmann::json n = node.Json(), fb = b.Json();
  EXPECT_EQ(fb["sent"], 40);
  EXPECT_EQ(n["sessions"], 2) << n.dump();
  EXPECT_EQ(n["frames"][1], 39);  // the new stream's last frame
  EXPECT_GE(n["rendered"].get<int>(), 40 - 5) << n.dump();  // all but the frames before it heard the new stream
  EXPECT_EQ(n["rejected"], 0);
  EXPECT_EQ(n["failed"], 0);
  RemoveRing(ring);  // gone with its node, unless the test failed before it ended
}

// The front end's retargeting (a function per frame from the cameras) reaches all-in-focus
// nodes with their configuration, and every frame is converted through it.
TEST_F(LiveCli, AllInFocusNodesRenderThroughTheFrontEndsRetargeting) {
  ASSERT_NO_FATAL_FAILURE(MakeCapture(2));
  Process node("node --node 1 --control " + control + " --endpoint " + data + " --method all-in-focus --all-frames --idle-ms 3000 --json",
               dir_ / "node.json");
  const Result f = Run("frontend --capture " + cap + " --display " + display + " --endpoint " + data + " --control " +
                       control + " --wait-nodes 1 --retarget adaptive --count 8 --fps 10 --json");
  ASSERT_EQ(f.code, 0) << f.err;
  EXPECT_EQ(node.Wait(), 0);
  const nlohmann::json n = node.Json(), front = nlohmann::json::parse(f.out);
  EXPECT_FALSE(front["retarget"]["median_ms"].is_null());
  EXPECT_EQ(n["rendered"], 8) << n.dump();
  EXPECT_EQ(n["retargeted"], 8);
  EXPECT_EQ(n["failed"], 0);
  // Retargeting is for nodes that read whole cameras.
  const Result bad = Run("frontend --capture " + cap + " --display " + display + " --endpoint " + data +
                         " --retarget linear --reduce node --count 1");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("reduction none"));
}

// The same in one process: lfd cluster run's all-in-focus nodes convert every frame through
// the front end's adaptive function; retargeting plain nodes, or reduced streams, is refused
// before anything runs, and a front end that fails stops its nodes and names the cause.
TEST_F(LiveCli, ClusterRunConvertsAllInFocusThroughTheFrontEndsRetargeting) {
  ASSERT_NO_FATAL_FAILURE(MakeCapture(2));
  const Result r = Run("cluster run --display " + display + " --capture " + cap +
                       " --nodes 2 --count 6 --fps 10 --method all-in-focus --retarget adaptive --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["lost"], 0);
  ASSERT_EQ(j["nodes"].size(), 2u);
  for (const auto& n : j["nodes"]) {
    EXPECT_EQ(n["rendered"], 6) << n.dump();
    EXPECT_EQ(n["retargeted"], 6);
    EXPECT_EQ(n["failed"], 0);
  }
  EXPECT_FALSE(j["front_end"]["retarget"]["median_ms"].is_null());
  const Result plain = Run("cluster run --display " + display + " --capture " + cap + " --nodes 1 --retarget linear");
  EXPECT_NE(plain.code, 0);
  EXPECT_THAT(plain.err, HasSubstr("--method all-in-focus"));
  const Result reduced = Run("cluster run --display " + display + " --capture " + cap +
                             " --nodes 1 --count 1 --method all-in-focus --retarget linear --reduce node");
  EXPECT_EQ(reduced.code, 1);
  EXPECT_THAT(reduced.err, HasSubstr("reduction none"));
}

// A node presenting to a shared-memory ring, read as a display driver would (lfd cluster ring).
TEST_F(LiveCli, ANodesSharedMemoryRingHoldsItsNewestFrame) {
  ASSERT_NO_FATAL_FAILURE(MakeCapture(2));
  const std::string ring = "lfd-cli-test-" + std::to_string(::getpid());
  // The ring lives as long as its node, which ends 6 s after the last frame: read it while the
  // front end streams, until it holds the last frame (waiting for the front end to exit first
  // left too little of the node's idle time on a loaded machine).
  Process node("node --node 2 --control " + control + " --endpoint " + data + " --shm " + ring +
                   " --all-frames --idle-ms 6000 --json",
               dir_ / "node.json");
  Process front("frontend --capture " + cap + " --display " + display + " --endpoint " + data + " --control " + control +
                    " --wait-nodes 1 --count 10 --fps 40",
                dir_ / "front.txt");
  Result r;
  EXPECT_TRUE(WaitUntil([&] {
    r = Run("cluster ring --name " + ring + " --out " + (dir_ / "ring").string());
    return r.out.find("newest frame 9") != std::string::npos;
  })) << r.out << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("2 modules (4…5) of 64×36; newest frame 9"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "ring" / "module_005.png"));
  EXPECT_EQ(front.Wait(), 0) << front.Err();
  EXPECT_EQ(node.Wait(), 0);
  EXPECT_EQ(node.Json()["rendered"], 10);
  // Gone with its node; a name that is no ring is named.
  const Result gone = Run("cluster ring --name " + ring);
  EXPECT_EQ(gone.code, 1);
  EXPECT_THAT(gone.err, HasSubstr(ring));
}

// The live system in one process: a front end and two nodes over ipc, every frame rendered.
TEST_F(LiveCli, ClusterRunRendersEveryFrameOnEveryNode) {
  ASSERT_NO_FATAL_FAILURE(MakeCapture(3));
  const Result r = Run("cluster run --display " + display + " --capture " + cap +
                       " --nodes 2 --count 12 --fps 40 --codec png --json --out " + (dir_ / "live").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["front_end"]["sent"], 12);
  EXPECT_EQ(j["lost"], 0);
  ASSERT_EQ(j["nodes"].size(), 2u);
  for (const auto& n : j["nodes"]) {
    EXPECT_EQ(n["rendered"], 12);
    EXPECT_EQ(n["rejected"], 0);
    EXPECT_FALSE(n["latency"]["median_ms"].is_null());
  }
  EXPECT_TRUE(std::filesystem::exists(dir_ / "live" / "node_1" / "module_002.png"));
  // Per-node H.264 streams behind a swap barrier: every frame released with every node ready.
  const Result b = Run("cluster run --display " + display + " --capture " + cap +
                       " --nodes 3 --count 12 --fps 40 --reduce node --codec h264 --swap-barrier --preload --json");
  ASSERT_EQ(b.code, 0) << b.err;
  const auto jb = nlohmann::json::parse(b.out);
  EXPECT_EQ(jb["lost"], 0);
  EXPECT_EQ(jb["front_end"]["streams"], 3);
  EXPECT_EQ(jb["swap_barrier"]["released"], 12);
  EXPECT_EQ(jb["swap_barrier"]["timed_out"], 0);
  // A bad endpoint is named, exit 1.
  const Result bad = Run("frontend --capture " + cap + " --endpoint carrier-pigeon://roof");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("carrier-pigeon://roof"));
}

}  // namespace
