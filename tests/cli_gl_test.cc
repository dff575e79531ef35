// `lfd gl …` over the real binary, with glxgears (mesa-utils) on an X server of its own
// (ctest runs this under xvfb-run: gl/GlxgearsUnderXvfb).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <chrono>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/cluster/frame_transport.h"
#include "lfd/gl/gl_stream.h"
#include "tests/cli_fixture.h"
#include "tests/cli_process.h"

namespace {

using ::testing::HasSubstr;
using lfd::testing::Cli;
using lfd::testing::FileText;
using lfd::testing::Process;
using lfd::testing::Result;
using lfd::testing::WaitUntil;

bool HaveGlxgears() { return std::system("command -v glxgears >/dev/null 2>&1") == 0; }

// Waits until a gl node hears `endpoint`, 60 s at most: publishes a frame the node must refuse
// — no parts — until its log says so (a node that has not joined yet misses what is published,
// ZeroMQ's slow joiner). This publisher then goes and the stream's own binds the endpoint
// (ZeroMQ replaces the ipc socket file); the node's subscriber reconnects to it by itself, as to
// a restarted program.
void WaitForGlNode(const std::string& endpoint, const Process& node) {
  lfd::FramePublisher probe(endpoint);
  uint64_t id = 0;
  ASSERT_TRUE(WaitUntil([&] {
    probe.Publish({id++, 0, "gl", "", "", {}});
    return node.Err().find("0 parts; expected the frame's stream") != std::string::npos;
  })) << "the node never heard " << endpoint << ": " << node.Err();
}

TEST_F(Cli, GlRunRecordsGlxgearsFrames) {
  if (!std::getenv("DISPLAY") || !HaveGlxgears()) GTEST_SKIP() << "needs an X server (run under xvfb-run) and glxgears";
  const std::string out = (dir_ / "gears").string();
  const Result r = Run("gl run --frames 3 --out " + out + " -- glxgears");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("3 frames of glxgears recorded"));
  std::ifstream in(dir_ / "gears" / "stream.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["frames"], 3);
  EXPECT_EQ(s["display_lists"], 3);                // the three gears, compiled once
  EXPECT_EQ(s["ops"]["glCallList"], 9);            // and drawn in every frame
  EXPECT_EQ(s["ops"]["glFrustum"], 1);             // its projection, from the first reshape
  EXPECT_GT(s["vertices"].get<int>(), 1000);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "gears" / ".lfd-output"));
  const Result info = Run("gl info " + out + "/stream.lfdgl --json");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["frames"], 3);

  // A stream cut short is refused by name.
  std::ifstream full(dir_ / "gears" / "stream.lfdgl", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(full)), {});
  const std::string cut = WriteFile("cut.lfdgl", bytes.substr(0, bytes.size() - 100));
  const Result bad = Run("gl info " + cut);
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("cut.lfdgl"));
}

TEST_F(Cli, GlRunSaysWhenTheProgramDrawsNothing) {
  const Result early = Run("gl run --frames 3 --out " + (dir_ / "none").string() + " -- true");
  EXPECT_EQ(early.code, 1);
  EXPECT_THAT(early.err, HasSubstr("true exited with code 0 before 3 frames were recorded"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "none"));
  const Result missing = Run("gl run --out " + (dir_ / "none").string() + " -- no-such-program-here");
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("exited with code 127"));
}

// The wrapper never takes the program down: with nowhere to write, glxgears still runs (until
// `timeout` stops it) and says why nothing is recorded.
TEST_F(Cli, TheWrapperNeverCrashesTheProgram) {
  if (!std::getenv("DISPLAY") || !HaveGlxgears()) GTEST_SKIP() << "needs an X server and glxgears";
  const std::string wrapper = (std::filesystem::path(LFD_BINARY).parent_path() / "liblfd_glwrap.so").string();
  const std::string err = (dir_ / "err.txt").string();
  const int status = std::system(("LD_PRELOAD=" + wrapper + " LFD_GL_STREAM=/no/such/folder/s.lfdgl timeout 2 glxgears >/dev/null 2>" + err).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 124);  // stopped by timeout, not by a crash
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_THAT(text, HasSubstr("cannot write /no/such/folder/s.lfdgl.partial"));
}

// glxgears re-rendered for lfd72's 72 modules and emulated from three eyes: each gear moves
// between the eyes as its depth on the display predicts.
TEST_F(Cli, GlRunRendersGlxgearsForEveryModuleWithTheParallaxOfItsDepth) {
  if (!std::getenv("DISPLAY") || !HaveGlxgears()) GTEST_SKIP() << "needs an X server (run under xvfb-run) and glxgears";
  const std::string out = (dir_ / "gears").string();
  const Result r = Run("gl run --frames 2 --display lfd72 --out " + out + " -- glxgears");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"modules/module_000.png", "modules/module_071.png", "modules/module_036.depth.pfm", "modules/render.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "gears" / f)) << f;
  }
  // The gears' colours, and where they are.
  const auto mask = [](const cv::Mat& bgr, int gear) {
    cv::Mat m(bgr.rows, bgr.cols, CV_8U, cv::Scalar(0));
    for (int y = 0; y < bgr.rows; ++y) {
      for (int x = 0; x < bgr.cols; ++x) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
        const int c = gear == 0 ? p[2] : gear == 1 ? p[1] : p[0];  // red, green, blue
        const int o = gear == 0 ? std::max(p[0], p[1]) : gear == 1 ? std::max(p[0], p[2]) : std::max(p[1], p[2]);
        m.at<uint8_t>(y, x) = c > 100 && o < c / 2 ? 255 : 0;
      }
    }
    return m;
  };
  const auto centroid_x = [](const cv::Mat& m) {
    const cv::Moments mo = cv::moments(m, true);
    return mo.m10 / mo.m00;
  };
  // Depth of each gear on the display: its pixels' median z in the central module.
  const cv::Mat module = cv::imread(out + "/modules/module_036.png");
  const cv::Mat depth = cv::imread(out + "/modules/module_036.depth.pfm", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(module.empty());
  ASSERT_FALSE(depth.empty());
  std::vector<cv::Mat> views;
  for (const char* x : {"-400", "0", "400"}) {
    const std::string png = (dir_ / (std::string("eye") + x + ".png")).string();
    const Result e = Run("emulate --model optical --modules " + out + "/modules --display lfd72 --eye " + x + ",0,2500 --out " + png);
    ASSERT_EQ(e.code, 0) << e.err;
    views.push_back(cv::imread(png));
  }
  const double px_per_mm = views[0].cols / 1594.0;  // lfd72's screen, 1594 mm wide
  for (int gear = 0; gear < 3; ++gear) {
    const cv::Mat in_module = mask(module, gear);
    std::vector<float> z;
    for (int y = 0; y < depth.rows; ++y) {
      for (int x = 0; x < depth.cols; ++x) {
        if (in_module.at<uint8_t>(y, x) && std::isfinite(depth.at<float>(y, x))) z.push_back(depth.at<float>(y, x));
      }
    }
    ASSERT_GT(z.size(), 1000u) << "gear " << gear;
    std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
    const double zd = z[z.size() / 2];
    // From eyes 800 mm apart at 2500 mm, a point at depth z moves by −800·z/(2500 − z) on the screen.
    const double predicted = -800.0 * zd / (2500.0 - zd) * px_per_mm;
    const double measured = centroid_x(mask(views[2], gear)) - centroid_x(mask(views[0], gear));
    std::printf("gear %d: display z %.0f mm, shift between the eyes predicted %.1f px, measured %.1f px\n", gear, zd, predicted, measured);
    EXPECT_NEAR(measured, predicted, std::max(3.0, 0.25 * std::abs(predicted))) << "gear " << gear << " at z " << zd << " mm";
  }
}

// lfd's extension: the program finds it under the wrapper and its hint decides what goes onto
// the screen; without the wrapper the extension is absent and the program runs all the same.
TEST_F(Cli, GlHintsPutTheProgramsCentreOnTheScreen) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "needs an X server (run under xvfb-run)";
  EXPECT_EQ(std::system((std::string(GL_HINT_APP) + " 2 >/dev/null").c_str()), 0);  // no wrapper: runs unchanged
  const std::string out = (dir_ / "hint").string();
  const Result r = Run("gl run --frames 2 --display lfd72 --out " + out + " -- " + GL_HINT_APP + " 100");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir_ / "hint" / "stream.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["ops"]["glLfdCentralDistanceLFD"], 1);
  EXPECT_DOUBLE_EQ(s["modules"]["central_distance"].get<double>(), 25.0);  // not 30, the squares' centre
  // The near square (20 units away) is in front of the screen, the far one (40) behind it.
  const cv::Mat depth = cv::imread(out + "/modules/module_036.depth.pfm", cv::IMREAD_UNCHANGED);
  const cv::Mat colour = cv::imread(out + "/modules/module_036.png");
  ASSERT_FALSE(depth.empty());
  const cv::Vec3b centre = colour.at<cv::Vec3b>(colour.rows / 2, colour.cols / 2);
  EXPECT_GT(centre[2], 200);  // red: the near square hides the far one
  EXPECT_GT(depth.at<float>(depth.rows / 2, depth.cols / 2), 0.0f);
  const Result again = Run("gl run --frames 2 --display lfd72 --central-distance 50 --out " + (dir_ / "override").string() + " -- " + GL_HINT_APP + " 100");
  ASSERT_EQ(again.code, 0) << again.err;
  std::ifstream in2(dir_ / "override" / "stream.json");
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(in2)["modules"]["central_distance"].get<double>(), 50.0);  // the command line wins
  // An orthographic program: its view's box as an object on the display, the hinted plane on the screen.
  const std::string ortho = (dir_ / "ortho").string();
  const Result o = Run("gl run --frames 2 --display lfd72 --out " + ortho + " -- " + GL_HINT_APP + " 100 ortho");
  ASSERT_EQ(o.code, 0) << o.err;
  std::ifstream in3(dir_ / "ortho" / "stream.json");
  const auto so = nlohmann::json::parse(in3);
  EXPECT_DOUBLE_EQ(so["modules"]["central_distance"].get<double>(), 25.0);
  EXPECT_DOUBLE_EQ(so["modules"]["display_from_eye"][0][0].get<double>(), so["modules"]["display_from_eye"][2][2].get<double>());  // as deep as wide
  const cv::Mat od = cv::imread(ortho + "/modules/module_036.depth.pfm", cv::IMREAD_UNCHANGED);
  const cv::Mat oc = cv::imread(ortho + "/modules/module_036.png");
  ASSERT_FALSE(od.empty());
  EXPECT_GT(oc.at<cv::Vec3b>(oc.rows / 2, oc.cols / 2)[2], 200);  // the near square in front
  EXPECT_GT(od.at<float>(od.rows / 2, od.cols / 2), 100.0f);      // 5 units × 44.8 mm in front of the screen
}

// The back end against the ray tracer on the same triangles (our checkerboard program): edges
// within a pixel at any tessellation, and the depth of a flat triangle exact — it is
// interpolated with the module's own horizontal perspective, and the board is turned about
// the vertical.
TEST_F(Cli, GlBackEndMatchesTheRayTracerBetterWithSmallerTriangles) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "needs an X server (run under xvfb-run)";
  double dz[2], psnr[2];
  for (int i = 0; i < 2; ++i) {
    const int k = i == 0 ? 1 : 4;
    const std::string out = (dir_ / ("checker" + std::to_string(k))).string();
    const Result r = Run("gl run --frames 1 --display lfd72 --out " + out + " -- " + GL_CHECKER_APP + " " + std::to_string(k));
    ASSERT_EQ(r.code, 0) << r.err;
    const Result c = Run("gl compare " + out + " --display lfd72 --modules 0,36,71 --json");
    ASSERT_EQ(c.code, 0) << c.err;
    const auto j = nlohmann::json::parse(c.out);
    EXPECT_EQ(j["triangles"], 72 * k * k);
    EXPECT_LT(j["mean_edge_offset_px"].get<double>(), 1.0);
    EXPECT_LT(j["mean_coverage_mismatch"].get<double>(), 0.001);
    dz[i] = j["mean_abs_dz_mm"].get<double>();
    psnr[i] = j["mean_psnr_db"].get<double>();
  }
  EXPECT_GT(psnr[0], 35.0);
  EXPECT_GT(psnr[1], psnr[0] + 6);  // quarter-size triangles: their edges' straight-line error
  EXPECT_LT(dz[0], 0.01);
  EXPECT_LT(dz[1], 0.01);
}

// Our core-profile program (GLSL 3.30, a textured glTF model in buffers, indexed and instanced,
// culled and depth-tested) through the wrapper: its module images against the ray tracer's of
// the same model at the same place — exact at the vertices, so the error falls with the
// triangles' size — and live, a node renders the same frames from the stream.
TEST_F(Cli, GlCoreProgramMatchesTheRayTracerBetterWithSmallerTriangles) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "needs an X server (run under xvfb-run)";
  const std::string model = std::string(LFD_SHARED_DATA) + "/models/glTF2/BoxTextured-glTF/BoxTextured.gltf";
  LFD_REQUIRE_TEST_DATA(model);
  double psnr[2], dz[2], edges[2];
  for (int i = 0; i < 2; ++i) {
    const int k = i == 0 ? 1 : 8;
    const std::string out = (dir_ / ("core" + std::to_string(k))).string(), drawn = out + ".drawn.json";
    const Result r = Run("gl run --frames 1 --display lfd72 --out " + out + " -- " + GL_CORE_MODEL_APP + " " + model + " " +
                         std::to_string(k) + " 100 " + drawn);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_THAT(r.out, HasSubstr("0 unsupported calls"));
    std::ifstream in(std::filesystem::path(out) / "modules" / "render.json");
    const auto render = nlohmann::json::parse(in);
    EXPECT_TRUE(render["gl"]["shader_draws"].get<bool>());
    EXPECT_NEAR(render["gl"]["central_distance"].get<double>(), 5.0, 0.05);  // the model's centre, 5 units away
    const Result c = Run("gl compare " + out + " --display lfd72 --modules 0,36,71 --json --drawn " + drawn);
    ASSERT_EQ(c.code, 0) << c.err;
    const auto j = nlohmann::json::parse(c.out);
    EXPECT_EQ(j["triangles"], 2 * 12 * k * k);  // two instances of the cube's 12 triangles, each cut into k²
    psnr[i] = j["mean_psnr_db"].get<double>();
    dz[i] = j["mean_abs_dz_mm"].get<double>();
    edges[i] = j["mean_edge_offset_px"].get<double>();
  }
  EXPECT_GT(psnr[0], 17.0);
  EXPECT_GT(psnr[1], 40.0);  // the texture sampled alike, the geometry within a fraction of a pixel
  EXPECT_LT(edges[1], 0.1);
  EXPECT_LT(dz[1], 0.5);
  EXPECT_LT(dz[1], dz[0] / 30);  // eighth-size triangles: the error falls as the square of their size
  // A gl run folder's modules are what lfd emulate shows.
  const Result view = Run("emulate --model optical --modules " + (dir_ / "core8" / "modules").string() + " --display lfd72 --eye 0,0,2500 --out " +
                          (dir_ / "core8.png").string());
  EXPECT_EQ(view.code, 0) << view.err;
  // Live: every message carries the buffers, texture, shaders and uniforms it needs.
  const std::string endpoint = "ipc://" + (dir_ / "core.ipc").string(), node_out = (dir_ / "core_node").string();
  Process node_process("gl node --endpoint " + endpoint + " --display lfd72 --node 9 --count 2 --idle-ms 8000 --out " + node_out,
                       dir_ / "core_node.txt");
  ASSERT_NO_FATAL_FAILURE(WaitForGlNode(endpoint, node_process));
  const Result live = Run("gl run --stream " + endpoint + " --frames 400 --seconds 30 -- " + GL_CORE_MODEL_APP + " " + model + " 8 100000");
  ASSERT_EQ(live.code, 0) << live.err;
  ASSERT_EQ(node_process.WaitFor(60), 0) << "the node did not finish: " << node_process.Err();
  std::ifstream node_json(dir_ / "core_node" / "node.json");
  const auto node = nlohmann::json::parse(node_json);
  EXPECT_EQ(node["frames"], 2);
  EXPECT_EQ(node["rejected"], 0);
  // The node's module 36 of a live frame is the offline one: the program draws the same every frame.
  const cv::Mat live_module = cv::imread((dir_ / "core_node" / "frame_0001" / "module_036.png").string());
  const cv::Mat offline = cv::imread((dir_ / "core8" / "modules" / "module_036.png").string());
  ASSERT_FALSE(live_module.empty());
  EXPECT_GT(cv::PSNR(live_module, offline), 45.0);
}

// Live: glxgears' frames published as it runs, a node that joined before the program started
// renders its four modules of the frames it gets — each frame arrives with the state it needs —
// into a folder and a shared-memory ring that a display driver reads while the node runs.
TEST_F(Cli, GlRunStreamsLiveFramesToANode) {
  if (!std::getenv("DISPLAY") || !HaveGlxgears()) GTEST_SKIP() << "needs an X server (run under xvfb-run) and glxgears";
  const std::string endpoint = "ipc://" + (dir_ / "gl.ipc").string();
  const std::string node_out = (dir_ / "node9").string();
  const std::string ring = "lfd-gl-test-" + std::to_string(::getpid());
  // --idle-ms: the node ends when the stream has been quiet that long — long enough for
  // glxgears to start on a loaded machine, and for the ring to be read after it stops.
  Process node("gl node --endpoint " + endpoint + " --display lfd72 --node 9 --count 1000 --idle-ms 10000 --out " + node_out +
                   " --shm " + ring,
               dir_ / "node.txt");
  ASSERT_NO_FATAL_FAILURE(WaitForGlNode(endpoint, node));
  const Result r = Run("gl run --stream " + endpoint + " --frames 4000 --seconds 30 -- glxgears");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("4000 frames of glxgears published"));
  // A display driver reads the node's newest frame from its ring while the node runs.
  Result from_ring;
  EXPECT_TRUE(WaitUntil([&] {
    from_ring = Run("cluster ring --name " + ring + " --out " + (dir_ / "ring").string());
    return from_ring.code == 0 && from_ring.out.find("newest frame") != std::string::npos;
  })) << from_ring.out << from_ring.err;
  EXPECT_THAT(from_ring.out, HasSubstr("4 modules (36…39) of 800×600"));
  ASSERT_EQ(node.WaitFor(60), 0) << "the node did not finish: " << node.Err();
  ASSERT_TRUE(std::filesystem::exists(dir_ / "node9" / "node.json"));
  std::ifstream in(dir_ / "node9" / "node.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_GE(j["frames"].get<int>(), 3);  // the newest each time: as many as the node could render while glxgears ran
  EXPECT_EQ(j["rejected"], 0);
  for (int f = 0; f < 3; ++f) {
    for (int m = 36; m < 40; ++m) {
      const cv::Mat img = cv::imread((dir_ / "node9" / ("frame_000" + std::to_string(f)) / ("module_0" + std::to_string(m) + ".png")).string());
      ASSERT_FALSE(img.empty()) << f << " " << m;
      EXPECT_GT(cv::countNonZero(img.reshape(1) > 50), 1000) << "frame " << f << " module " << m << " shows no gears";
    }
  }
}

// A node keeps going past bad frames — cut short, another version, a list never defined — each
// refused by name, and renders the good one after them.
TEST_F(Cli, GlNodeRefusesBadFramesAndGoesOn) {
  const std::string endpoint = "ipc://" + (dir_ / "bad.ipc").string();
  lfd::FramePublisher publisher(endpoint);
  const std::string node_out = (dir_ / "node").string();
  Process node("gl node --endpoint " + endpoint + " --display lfd72 --node 0 --count 1 --idle-ms 60000 --out " + node_out,
               dir_ / "node.txt");
  lfd::GlStreamWriter good;
  good.Add(lfd::GlOp::kFrameBegin, {0});
  good.Add(lfd::GlOp::kMatrixMode, {0x1701});
  good.Add(lfd::GlOp::kFrustum, {}, {-1, 1, -1, 1, 5, 60});
  good.Add(lfd::GlOp::kMatrixMode, {0x1700});
  good.Add(lfd::GlOp::kBegin, {4});
  for (const auto& v : std::vector<std::array<double, 3>>{{-5, -5, -30}, {5, -5, -30}, {0, 5, -30}}) good.Add(lfd::GlOp::kVertex, {}, {v[0], v[1], v[2], 1});
  good.Add(lfd::GlOp::kEnd);
  good.Add(lfd::GlOp::kFrameEnd);
  const std::string ok(good.bytes().begin(), good.bytes().end());
  std::string version = ok;
  version[6] = 9;
  lfd::GlStreamWriter undefined;
  undefined.Add(lfd::GlOp::kFrameBegin, {0});
  undefined.Add(lfd::GlOp::kCallList, {42});
  undefined.Add(lfd::GlOp::kFrameEnd);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {ok.substr(0, ok.size() - 5), "truncated record header"},
      {version, "stream version 9"},
      {std::string(undefined.bytes().begin(), undefined.bytes().end()), "glCallList(42): list 42 was never defined"}};
  // Each bad frame again and again until the node's log names it (the first ones reach the node
  // only once it has joined), then the good one until the node has rendered it and ended.
  uint64_t id = 0;
  auto publish = [&](const std::string& bytes) { publisher.Publish({id++, 0, "gl", "", "", {{0, lfd::FrameCodec::kRaw, bytes}}}); };
  for (const auto& [bytes, refusal] : bad) {
    EXPECT_TRUE(WaitUntil([&] {
      publish(bytes);
      return node.Err().find(refusal) != std::string::npos;
    })) << "the node never said " << refusal << ": " << node.Err();
  }
  EXPECT_TRUE(WaitUntil([&] {
    publish(ok);
    return std::filesystem::exists(dir_ / "node" / "node.json");
  })) << node.Err();
  EXPECT_EQ(node.WaitFor(60), 0) << node.Err();
  EXPECT_THAT(node.Out(), HasSubstr("1 frames rendered"));
  EXPECT_THAT(node.Err(), HasSubstr("the node goes on"));
}

}  // namespace
