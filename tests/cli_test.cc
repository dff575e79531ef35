// Runs the real `lfd` binary and checks output, files and exit codes (0 ok, 1 failure,
// 2 bad usage).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "lfd/util/file_io.h"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "tests/cli_fixture.h"

namespace {

using ::testing::HasSubstr;
using lfd::testing::Cli;
using lfd::testing::Result;
using lfd::testing::kTinyDisplay;
using lfd::testing::kTinyRig;

TEST_F(Cli, DisplayInfoJsonHasTheDocumentedFigures) {
  const Result r = Run("display info lfd72 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["modules"], 72);
  EXPECT_EQ(j["module_resolution"], nlohmann::json({800, 600}));
  EXPECT_NEAR(j["fov_deg"].get<double>(), 50.0, 0.5);
  EXPECT_NEAR(j["angular_resolution_deg"].get<double>(), 0.8, 0.008);
  EXPECT_EQ(j["nodes"], 18);
  for (const char* key : {"screen_mm", "pixel_size_mm", "observer_distance_mm", "depth_budget_mm"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  const Result text = Run("display info cinema80");
  EXPECT_EQ(text.code, 0);
  EXPECT_THAT(text.out, HasSubstr("80 of 1280×800"));
  EXPECT_THAT(text.out, HasSubstr("10 × 8 modules"));
}

TEST_F(Cli, DisplayListShowsEveryPreset) {
  const Result r = Run("display list");
  ASSERT_EQ(r.code, 0);
  for (const char* name : {"lfd72", "cinema80", "desk", "fov27", "fov89"}) {
    EXPECT_THAT(r.out, HasSubstr(name));
  }
}

TEST_F(Cli, DisplayPlotWritesPng) {
  const auto png = dir_ / "plot.png";
  const Result r = Run("display plot fov89 --out " + png.string() + " --width 600");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(png, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

// A true display to calibrate against (issue 15): every module off the design by a seed, the
// design missing its screen hit points by pixels to tens of pixels; the file loads everywhere.
TEST_F(Cli, DisplayPerturbWritesATrueDisplay) {
  const auto file = dir_ / "true.json";
  const Result r = Run("display perturb lfd72 --seed 4 --out " + file.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["rms_px"].get<double>(), 5.0);
  EXPECT_GT(j["worst_module_rms_px"].get<double>(), 10.0);
  EXPECT_EQ(j["module_rms_px"].size(), 72u);
  const Result info = Run("display info " + file.string() + " --json");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["modules"], 72);
  const Result bad = Run("display perturb lfd72 --rotation-deg -2 --out " + (dir_ / "bad.json").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_THAT(bad.err, HasSubstr("rotation_deg is -2"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad.json"));
}

// The calibration's commands end to end on two modules: patterns, photographs simulated
// through a true display, the calibration against it; a photograph gone is named and its
// module keeps the design.
TEST_F(Cli, DisplayCalibrationFromSimulatedPhotos) {
  const auto truth = dir_ / "true.json", photos = dir_ / "photos", patterns = dir_ / "patterns", out = dir_ / "calibrated.json";
  ASSERT_EQ(Run("display perturb lfd72 --seed 2 --out " + truth.string()).code, 0);
  const Result p = Run("display patterns lfd72 --out " + patterns.string());
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(std::filesystem::exists(patterns / "checkerboard" / "module_036.png"));
  EXPECT_TRUE(std::filesystem::exists(patterns / "mirror" / "module_071.png"));
  EXPECT_TRUE(std::filesystem::exists(patterns / "photos.json"));
  const Result s = Run("display simulate-photos --display " + truth.string() + " --modules 35:37 --out " + photos.string());
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_THAT(s.out, HasSubstr("4 photographs of modules 35…36"));
  const Result c = Run("display calibrate --photos " + photos.string() + " --out " + out.string() + " --truth " + truth.string() + " --json");
  ASSERT_EQ(c.code, 0) << c.err;
  const auto j = nlohmann::json::parse(c.out);
  EXPECT_EQ(j["calibrated"], 2);
  EXPECT_EQ(j["fallback_modules"].size(), 70u);
  for (const int m : {35, 36}) {
    EXPECT_TRUE(j["per_module"][m]["calibrated"].get<bool>());
    EXPECT_LT(j["per_module"][m]["rms_px"].get<double>(), 0.1);
  }
  EXPECT_THAT(j["per_module"][0]["why"].get<std::string>(), HasSubstr("module 0: no checkerboard photograph"));
  ASSERT_EQ(Run("display info " + out.string()).code, 0);
  // A photograph missing: its module falls back, named; the other is calibrated.
  std::filesystem::remove(photos / "module_036_checkerboard.png");
  const Result missing = Run("display calibrate --photos " + photos.string() + " --out " + out.string() + " --json");
  ASSERT_EQ(missing.code, 0) << missing.err;
  const auto k = nlohmann::json::parse(missing.out);
  EXPECT_EQ(k["calibrated"], 1);
  EXPECT_THAT(k["per_module"][36]["why"].get<std::string>(), HasSubstr("module_036_checkerboard.png"));
  EXPECT_THAT(missing.err, HasSubstr("module_036_checkerboard.png"));
}

TEST_F(Cli, RigInfo) {
  const Result arc = Run("rig info arc180 --json");
  ASSERT_EQ(arc.code, 0) << arc.err;
  const auto j = nlohmann::json::parse(arc.out);
  EXPECT_EQ(j["cameras"], 180);
  EXPECT_NEAR(j["arc_deg"].get<double>(), 179.0, 1e-6);
  const Result linear = Run("rig info linear27 --json");
  ASSERT_EQ(linear.code, 0);
  const auto l = nlohmann::json::parse(linear.out);
  EXPECT_EQ(l["resolution"], nlohmann::json({960, 720}));
  EXPECT_TRUE(l.contains("baseline_mm"));
}

TEST_F(Cli, RigImportColmapThenInfo) {
  const auto colmap = dir_ / "colmap";
  std::filesystem::create_directories(colmap);
  WriteFile("colmap/cameras.txt", "1 PINHOLE 640 480 500 500 320 240\n");
  WriteFile("colmap/images.txt", "1 1 0 0 0 -0.5 0 0 1 a.png\n\n2 1 0 0 0 0.5 0 0 1 b.png\n\n");
  // Not into the COLMAP folder itself: an output never lies inside an input (issue 26).
  const Result inside = Run("rig import --colmap " + colmap.string() + " --out " + (colmap / "rig.json").string());
  EXPECT_EQ(inside.code, 1);
  EXPECT_THAT(inside.err, HasSubstr("lies inside the input"));
  EXPECT_FALSE(std::filesystem::exists(colmap / "rig.json"));
  const auto out = dir_ / "rig.json";
  const Result r = Run("rig import --colmap " + colmap.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const Result info = Run("rig info " + out.string() + " --json");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NEAR(nlohmann::json::parse(info.out)["baseline_mm"].get<double>(), 1000.0, 1e-6);
  // Export of a preset round-trips through info.
  const auto exported = dir_ / "linear18.json";
  ASSERT_EQ(Run("rig export linear18 --out " + exported.string()).code, 0);
  EXPECT_EQ(nlohmann::json::parse(Run("rig info " + exported.string() + " --json").out)["cameras"], 18);
}

TEST_F(Cli, BadDisplayFilesNameTheFieldAndFail) {
  const std::string good = R"({"screen": {"width_mm": 1000, "height_mm": 600},
    "modules": {"generate": {"count": 40, "resolution": [640, 480], "fov_deg": 40,
                             "angular_resolution_deg": 1.0}},
    "observer": {"distance_mm": 2000}})";
  ASSERT_EQ(Run("display info " + WriteFile("good.json", good)).code, 0);
  struct Case {
    std::string name, from, to, field;
  };
  const std::vector<Case> cases = {
      {"missing", "\"height_mm\": 600", "\"h\": 600", "screen"},
      {"type", "\"count\": 40", "\"count\": \"forty\"", "modules.generate.count"},
      {"negative", "\"width_mm\": 1000", "\"width_mm\": -1000", "screen.width_mm"},
      {"zero", "\"width_mm\": 1000", "\"width_mm\": 0", "screen.width_mm"},
      {"zero_modules", "\"count\": 40", "\"count\": 0", "modules.generate.count"},
      {"nan", "\"fov_deg\": 40", "\"fov_deg\": NaN", "fov_deg"},
  };
  for (const Case& c : cases) {
    std::string text = good;
    text.replace(text.find(c.from), c.from.size(), c.to);
    const std::string file = WriteFile(c.name + ".json", text);
    const Result r = Run("display info " + file);
    EXPECT_EQ(r.code, 1) << c.name;
    EXPECT_THAT(r.err, HasSubstr(c.field)) << c.name;
    EXPECT_THAT(r.err, HasSubstr(c.name + ".json")) << c.name;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  }
  const Result unknown = Run("display info lfd99");
  EXPECT_EQ(unknown.code, 1);
  EXPECT_THAT(unknown.err, HasSubstr("lfd99"));
  const Result missing = Run("display info " + (dir_ / "absent.json").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("absent.json"));
  const Result garbage = Run("rig info " + WriteFile("garbage.json", "\x01\x02 {{{"));
  EXPECT_EQ(garbage.code, 1);
  EXPECT_THAT(garbage.err, HasSubstr("garbage.json"));
}

TEST_F(Cli, BadUsageExitsTwo) {
  for (const std::string args : {"", "frobnicate", "display", "display info", "display plot lfd72",
                                 "display plot lfd72 --out x.jpg", "--threads 0 display list",
                                 "rig import --out r.json", "display info lfd72 --nonsense"}) {
    const Result r = Run(args);
    EXPECT_EQ(r.code, 2) << "lfd " << args << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("error")) << args;
  }
}

TEST_F(Cli, HelpOnEveryCommand) {
  for (const std::string args : {"--help", "display --help", "display info --help",
                                 "display plot --help", "display list --help", "rig --help",
                                 "rig info --help", "rig import --help", "rig export --help",
                                 "scene --help", "scene info --help", "scene render-rig --help",
                                 "scene render-display --help", "scene render-view --help", "emulate --help",
                                 "compare --help", "convert --help", "reduce --help", "reduce analyze --help",
                                 "reduce fov-study --help", "reduce encode --help", "reduce pack --help", "reduce unpack --help", "reduce rd-study --help",
                                 "demo --help"}) {
    const Result r = Run(args);
    EXPECT_EQ(r.code, 0) << args;
    EXPECT_THAT(r.out, HasSubstr("Usage")) << args;
  }
}

TEST_F(Cli, UnwritableOutputFailsWithoutLeavingFiles) {
  const std::string blocker = WriteFile("file", "x");
  const Result r = Run("display plot lfd72 --out " + blocker + "/sub/plot.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("plot.png"));
}

// The demo's --quick run (what `make demo` does, with 5 frames instead of 25, no retargeted
// module images and 10 parallax eyes).
TEST_F(Cli, DemoWritesSummaryAndPlot) {
  const Result r = Run("demo --quick --out " + dir_.string() + "/demo");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("lfd72"));
  EXPECT_THAT(r.out, HasSubstr("1066×600"));
  EXPECT_THAT(r.out, HasSubstr("PSNR (dB)"));
  const auto summary = nlohmann::json::parse(std::ifstream(dir_ / "demo" / "summary.json"));
  // The report: a page that shows the pictures the demo wrote and its figures, and metrics.json.
  EXPECT_THAT(r.out, HasSubstr("/index.html"));
  EXPECT_THAT(r.out, HasSubstr("all-in-focus conversion vs truth, mean PSNR (dB)"));  // the metrics table at the end
  std::ifstream report_in(dir_ / "demo" / "index.html");
  const std::string report((std::istreambuf_iterator<char>(report_in)), {});
  for (const char* part : {"display_geometry.png", "eyes/eye_2_truth_vs_plain_vs_all_in_focus.png", "retarget/curves.png",
                           "reduction/masks.png", "parallax.mp4", "Timings per stage", "plain_conversion.mean_vs_truth.psnr",
                           "modules_sheet.png", "depth_sheet.png", "retarget/histograms.png", "eyes/eye_4_pinhole_vs_emulated.png",
                           "eye (0, 0, 2500) mm: emulated truth | plain (", "Live cluster", "frames rendered, 0 lost", "KB a frame"}) {
    EXPECT_THAT(report, HasSubstr(part));
  }
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir_ / "demo" / "metrics.json")), summary);
  ASSERT_EQ(summary["emulated_vs_pinhole"].size(), 5u);
  for (const auto& eye : summary["emulated_vs_pinhole"]) EXPECT_GT(eye["psnr"].get<double>(), 25.0);
  // Plain conversion of the linear18 capture on the observer line (thesis 2.7.3): 18 cameras
  // are well under N_cc = 62.5, so it is far from exact, but far from noise too.
  const auto& plain = summary["plain_conversion"];
  ASSERT_EQ(plain["eyes"].size(), 5u);
  EXPECT_GT(plain["mean_vs_truth"]["psnr"].get<double>(), 22.0);
  EXPECT_LT(plain["mean_vs_truth"]["psnr"].get<double>(), 40.0);
  // All-in-focus conversion of the same frame: above plain at every eye.
  const auto& aif = summary["all_in_focus_conversion"];
  ASSERT_EQ(aif["eyes"].size(), 5u);
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_GT(aif["eyes"][k]["vs_truth"]["psnr"].get<double>(), plain["eyes"][k]["vs_truth"]["psnr"].get<double>())
        << "eye " << k;
  }
  // Retargeting: Table 4.1's row, every retargeting sharper than none at all (fill).
  const auto& rt = summary["retargeting"]["table_4_1_blur_model"];
  for (const char* m : {"linear", "log", "adaptive"}) {
    EXPECT_GT(rt[m]["ssim"].get<double>(), rt["fill"]["ssim"].get<double>()) << m;
  }
  EXPECT_FALSE(summary["retargeting"].contains("adaptive_optical"));  // --quick: not ray traced through the function
  EXPECT_FALSE(std::filesystem::exists(dir_ / "demo" / "retarget" / "adaptive_modules"));
  // The live run: every frame on both nodes.
  EXPECT_EQ(summary["live_cluster"]["front_end"]["sent"], 5);
  EXPECT_EQ(summary["live_cluster"]["lost"], 0);
  const auto& reduction = summary["data_reduction"];
  EXPECT_EQ(reduction["frames"].get<int>(), 5);
  EXPECT_GT(reduction["used_fraction"].get<double>(), 0.1);
  EXPECT_LT(reduction["used_fraction"].get<double>(), 0.6);
  EXPECT_GT(reduction["coded_bytes_per_frame"].get<double>(), 1000.0);
  EXPECT_LT(reduction["coded_bytes_per_frame"].get<double>(), reduction["jpeg_bytes_per_frame"].get<double>());
  EXPECT_GT(reduction["end_to_end_psnr_db"].get<double>(), 28.0);
  EXPECT_GT(reduction["psnr_used_pixels_db"].get<double>(), 28.0);
  for (const char* f : {"display.txt", "display.json", "display_geometry.png", "view_centre.png",
                        "converted/module_071.png", "eyes/eye_2_truth_vs_plain.png",
                        "all_in_focus/module_071.png", "all_in_focus/depth_module_036_found_vs_true.png",
                        "eyes/eye_4_truth_vs_plain_vs_all_in_focus.png", "reduction/masks.png",
                        "capture/frames/000004/cam000.png",
                        "summary.json", "capture/capture.json", "capture/rig.json",
                        "capture/frames/000000/cam017.png", "modules/render.json", "modules/module_071.png",
                        "modules/module_071.depth.pfm", "parallax.mp4",
                        "eyes/eye_4_pinhole_vs_emulated.png", "retarget/curves.png", "retarget/histograms.png",
                        "retarget/analysis.json", "index.html", "metrics.json"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "demo" / f)) << f;
  }
}

TEST_F(Cli, SceneInfo) {
  const Result r = Run("scene info towers --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["triangles"].get<int>(), 1000);
  EXPECT_NEAR(j["roi"]["extents"][2].get<double>(), 7.7, 1e-9);
  EXPECT_TRUE(j.contains("bounds"));
  EXPECT_THAT(Run("scene list").out, HasSubstr("layers"));
}

TEST_F(Cli, SceneRendersWriteTheirOutputs) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const Result view = Run("scene render-view --scene layers --display " + display +
                          " --eye 20,0,400 --width 96 --height 54 --out " + (dir_ / "v.png").string() +
                          " --depth-out " + (dir_ / "v.pfm").string());
  ASSERT_EQ(view.code, 0) << view.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "v.pfm"));
  const Result modules = Run("scene render-display --scene layers --display " + display + " --node 1 --out " +
                             (dir_ / "node1").string());
  ASSERT_EQ(modules.code, 0) << modules.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "node1" / "module_002.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "node1" / "module_004.png"));
  const Result capture = Run("scene render-rig --scene default --rig " + rig + " --frames 2 --out " +
                             (dir_ / "cap").string());
  ASSERT_EQ(capture.code, 0) << capture.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "cap" / "frames" / "000001" / "cam002.depth.pfm"));
  EXPECT_THAT(capture.err, HasSubstr("render-rig: 100%"));  // progress lines when not a terminal
  // Ground truth averages 3×3 rays a pixel unless told otherwise; both files say so.
  EXPECT_EQ(nlohmann::json::parse(lfd::ReadTextFile(dir_ / "cap" / "capture.json"))["pixel_samples"], 9);
  EXPECT_EQ(nlohmann::json::parse(lfd::ReadTextFile(dir_ / "node1" / "render.json"))["pixel_samples"], 9);
  ASSERT_EQ(Run("scene render-display --scene layers --display " + display + " --node 1 --pixel-samples 1 --out " +
                (dir_ / "node1_point").string())
                .code,
            0);
  EXPECT_EQ(nlohmann::json::parse(lfd::ReadTextFile(dir_ / "node1_point" / "render.json"))["pixel_samples"], 1);
}

TEST_F(Cli, SceneBadInput) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"scene render-view --scene layers --display " + display + " --eye 0,0 --out v.png", 2, "--eye"},
      {"scene render-view --scene layers --display " + display + " --eye 0,0,-10 --out " + (dir_ / "v.png").string(), 1,
       "in front of the screen"},
      {"scene render-display --scene layers --display " + display + " --modules 3 --out x", 2, "--modules"},
      {"scene render-display --scene layers --display " + display + " --modules 5:99 --out " + (dir_ / "x").string(), 1,
       "5:99"},
      {"scene info " + (dir_ / "missing.obj").string(), 1, "missing.obj"},
      {"scene info nosuchscene", 1, "unknown scene"},
      {"scene render-display --scene layers --display " + display + " --pixel-samples 0 --out x", 2, "--pixel-samples"},
      {"scene render-rig --scene layers --rig lin --pixel-samples 9 --out x", 2, "--pixel-samples"},
      {"scene render-display --scene layers --display " + display + " --out " + WriteFile("f", "x") + "/out", 1,
       "f/out"},
  };
  for (const Case& c : cases) {
    const Result r = Run(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x"));
}

}  // namespace

namespace {

TEST_F(Cli, EmulateAndCompare) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  ASSERT_EQ(Run("scene render-display --scene screen --display " + display + " --out " + (dir_ / "m").string()).code, 0);
  const std::string emulated = (dir_ / "e.png").string(), pinhole = (dir_ / "p.png").string();
  const Result e = Run("emulate --display " + display + " --modules " + (dir_ / "m").string() + " --eye 0,0,400 --out " + emulated);
  ASSERT_EQ(e.code, 0) << e.err;
  ASSERT_EQ(Run("scene render-view --scene screen --display " + display + " --eye 0,0,400 --out " + pinhole).code, 0);
  const Result c = Run("compare " + pinhole + " " + emulated + " --json");
  ASSERT_EQ(c.code, 0) << c.err;
  const auto j = nlohmann::json::parse(c.out);
  for (const char* key : {"psnr", "ssim", "rmse"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GT(j["psnr"].get<double>(), 20.0);  // a 64×36-pixel toy display: plumbing, not quality
  const Result blur = Run("emulate --display " + display + " --model blur --scene layers --out " + (dir_ / "b.png").string());
  EXPECT_EQ(blur.code, 0) << blur.err;
  const Result sweep = Run("emulate --display " + display + " --modules " + (dir_ / "m").string() + " --sweep 4 --out " +
                           (dir_ / "sweep").string());
  ASSERT_EQ(sweep.code, 0) << sweep.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "sweep" / "eye_003.png"));
  const Result mp4 = Run("emulate --display " + display + " --modules " + (dir_ / "m").string() + " --sweep 6 --out " +
                         (dir_ / "sweep.mp4").string());
  ASSERT_EQ(mp4.code, 0) << mp4.err;
  EXPECT_GT(std::filesystem::file_size(dir_ / "sweep.mp4"), 100u);
}

TEST_F(Cli, EmulateBadInput) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  ASSERT_EQ(Run("scene render-display --scene screen --display " + display + " --out " + (dir_ / "m").string()).code, 0);
  const std::string m = (dir_ / "m").string();
  const std::string other = WriteFile("other.json", std::string(kTinyDisplay).replace(10, 4, "wide"));
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"emulate --display " + display + " --modules " + m + " --eye 0,0,-5 --out " + (dir_ / "x.png").string(), 1,
       "in front of the screen"},
      {"emulate --display " + other + " --modules " + m + " --out " + (dir_ / "x.png").string(), 1, "made for display"},
      {"emulate --display " + display + " --out " + (dir_ / "x.png").string(), 2, "--modules"},
      {"emulate --display " + display + " --model blur --out " + (dir_ / "x.png").string(), 2, "--scene"},
      {"emulate --display lfd72 --modules " + m + " --out " + (dir_ / "x.png").string(), 1, "made for display \"tiny\""},
      {"compare " + WriteFile("a.png", "garbage") + " " + WriteFile("b.png", "garbage"), 1, "a.png"},
  };
  for (const Case& c : cases) {
    const Result r = Run(c.args);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
  }
  std::filesystem::remove(dir_ / "m" / "module_005.png");
  const Result missing = Run("emulate --display " + display + " --modules " + m + " --out " + (dir_ / "x.png").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("module_005.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.png"));
}

}  // namespace

namespace {

TEST_F(Cli, QualityScoresPlainConversionPerRig) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const std::string picture = (dir_ / "q.png").string();
  const Result r = Run("quality --display " + display + " --scene screen --rig " + rig +
                       " --counts 6 --camera-resolution 256x192 --eyes 3 --json --picture " + picture + " --out " +
                       (dir_ / "q").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["cameras_needed"].get<double>(), 20.0, 1e-9);  // 40° / 2°
  ASSERT_EQ(j["scenes"].size(), 1u);
  const auto& rigs = j["scenes"][0]["rigs"];
  ASSERT_EQ(rigs.size(), 2u);
  EXPECT_EQ(rigs[1]["rig"], "span6");
  EXPECT_EQ(rigs[1]["cameras"].get<int>(), 6);
  EXPECT_NEAR(rigs[1]["fov_coverage"].get<double>(), 1.0, 0.03);
  // The screen scene lies on the screen plane, where plain conversion is exact.
  EXPECT_GT(rigs[1]["vs_truth"]["psnr_db"].get<double>(), 30.0);
  EXPECT_EQ(rigs[1]["eyes"].size(), 3u);
  for (const char* f : {"quality.json", "screen/truth_eye1.png", "screen/pinhole_eye2.png", "screen/span6_eye0.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "q" / f)) << f;
  }
  EXPECT_TRUE(std::filesystem::exists(picture));
  const Result bad = Run("quality --display " + display + " --scene screen --counts 4 --camera-resolution 12x");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--camera-resolution"));
  const Result one = Run("quality --display " + display + " --scene screen --rig " + rig + " --counts 1");
  EXPECT_EQ(one.code, 2);
  const Result gif = Run("quality --display " + display + " --scene screen --rig " + rig + " --picture q.gif");
  EXPECT_EQ(gif.code, 2);
  EXPECT_THAT(gif.err, HasSubstr(".png, .jpg or .jpeg"));
}

TEST_F(Cli, StudyAllInFocusWritesItsReport) {
  // The tiny display and rig, no shared data: every part that needs only the ray tracer.
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const Result r = Run("study all-in-focus --display " + display + " --rig " + rig +
                       " --scene screen --quick --data " + (dir_ / "no-data").string() + " --out " + (dir_ / "s").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(std::ifstream(dir_ / "s" / "study.json"));
  EXPECT_TRUE(j.contains("all_in_focus_options"));  // the sweeps' options, as run
  ASSERT_EQ(j["scenes"].size(), 1u);
  const auto& scene = j["scenes"][0];
  for (const char* key : {"depth", "all_in_focus", "plain", "colour_at_true_depth", "brute_force", "stereo_sgbm_peer"}) {
    EXPECT_TRUE(scene.contains(key)) << key;
  }
  EXPECT_GT(scene["all_in_focus"]["mean_psnr"].get<double>(), 20.0);
  for (const char* f : {"all-in-focus.md", "screen_depth.png", "screen_eye.jpg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir_ / "s" / f)) << f;
  }
  EXPECT_THAT(lfd::ReadTextFile(dir_ / "s" / "all-in-focus.md"), HasSubstr("# Measured"));
}

TEST_F(Cli, ConvertWithAndWithoutTableAndReduceAnalyze) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  ASSERT_EQ(Run("scene render-rig --scene screen --rig " + rig + " --frames 2 --out " + (dir_ / "cap").string()).code, 0);
  const std::string table = (dir_ / "t.lfdct").string();
  const Result a = Run("convert --method plain --display " + display + " --capture " + (dir_ / "cap").string() +
                       " --table " + table + " --out " + (dir_ / "a").string());
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_TRUE(std::filesystem::exists(table));
  // Second run reads the table; on-the-fly gives the same images; a frame range makes folders.
  ASSERT_EQ(Run("convert --display " + display + " --capture " + (dir_ / "cap").string() + " --table " + table +
                " --out " + (dir_ / "b").string()).code, 0);
  ASSERT_EQ(Run("convert --display " + display + " --capture " + (dir_ / "cap").string() + " --on-the-fly --out " +
                (dir_ / "c").string()).code, 0);
  for (const char* other : {"b", "c"}) {
    const Result cmp = Run("compare " + (dir_ / "a" / "module_003.png").string() + " " +
                           (dir_ / other / "module_003.png").string() + " --json");
    EXPECT_EQ(nlohmann::json::parse(cmp.out)["rmse"].get<double>(), 0.0) << other;
  }
  ASSERT_EQ(Run("convert --display " + display + " --capture " + (dir_ / "cap").string() + " --frames 0:2 --modules 1:3 --out " +
                (dir_ / "r").string()).code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "r" / "frames" / "000001" / "module_002.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "r" / "frames" / "000001" / "module_003.png"));
  // All-in-focus: module images and each ray's depth (PFM), options from a file; options
  // errors name the key, plain-only and all-in-focus-only flags are refused with the other method.
  const Result aif = Run("convert --method all-in-focus --display " + display + " --capture " + (dir_ / "cap").string() +
                         " --out " + (dir_ / "aif").string() + " --depth-out " + (dir_ / "aifd").string() +
                         " --options " + WriteFile("aif.json", R"({"levels": 2, "planes": 32})"));
  ASSERT_EQ(aif.code, 0) << aif.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "aif" / "module_007.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "aifd" / "module_007.depth.pfm"));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir_ / "aifd" / "render.json"))["options"]["planes"], 32);
  const Result typo = Run("convert --method all-in-focus --display " + display + " --capture " + (dir_ / "cap").string() +
                          " --out " + (dir_ / "aif2").string() + " --options " + WriteFile("typo.json", R"({"plane": 32})"));
  EXPECT_EQ(typo.code, 1);
  EXPECT_THAT(typo.err, HasSubstr("typo.json"));
  EXPECT_THAT(typo.err, HasSubstr("plane"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "aif2"));
  const Result same = Run("convert --method all-in-focus --display " + display + " --capture " + (dir_ / "cap").string() +
                          " --out " + (dir_ / "aif").string() + " --depth-out " + (dir_ / "aif" / "depth").string());
  EXPECT_EQ(same.code, 1);
  EXPECT_THAT(same.err, HasSubstr("two separate folders"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "aif" / "module_007.png")) << "the earlier output is kept";
  const Result mixed = Run("convert --method plain --display " + display + " --capture " + (dir_ / "cap").string() +
                           " --out " + (dir_ / "aif3").string() + " --depth-out " + (dir_ / "aif3d").string());
  EXPECT_EQ(mixed.code, 1);
  EXPECT_THAT(mixed.err, HasSubstr("--method all-in-focus"));
  // A table made for another display is refused.
  const std::string other = WriteFile("other.json", std::string(kTinyDisplay).replace(std::string(kTinyDisplay).find("\"count\": 8"), 10, "\"count\": 6"));
  const Result refused = Run("convert --display " + other + " --capture " + (dir_ / "cap").string() + " --table " + table +
                             " --out " + (dir_ / "d").string());
  EXPECT_EQ(refused.code, 1);
  EXPECT_THAT(refused.err, HasSubstr("another display"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "d"));
  // A missing camera image names the file and leaves no output.
  std::filesystem::remove(dir_ / "cap" / "frames" / "000000" / "cam001.png");
  const Result missing = Run("convert --display " + display + " --capture " + (dir_ / "cap").string() + " --out " +
                             (dir_ / "e").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("cam001.png"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "e"));

  const Result analyze = Run("reduce analyze --display " + display + " --rig " + rig + " --per-node --json --masks-out " +
                             (dir_ / "masks").string());
  ASSERT_EQ(analyze.code, 0) << analyze.err;
  const auto j = nlohmann::json::parse(analyze.out);
  for (const char* key : {"views_used", "used_fraction", "per_node"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "masks" / "cam001.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "masks" / "node_00" / "cam001.png"));
}

}  // namespace

namespace {

TEST_F(Cli, ReduceEncodeReportsTheFigures) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  ASSERT_EQ(Run("scene render-rig --scene default --rig " + rig + " --frames 3 --out " + (dir_ / "cap").string()).code, 0);
  const Result r = Run("reduce encode --display " + display + " --capture " + (dir_ / "cap").string() +
                       " --rig-matched --crf 20 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"coded_bytes_per_frame", "bitrate_mbps_25fps", "end_to_end_psnr_db", "psnr_used_pixels_db",
                          "psnr_whole_packed_frame_db", "jpeg_bytes_per_frame", "used_fraction"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["frames"], 3);
  // A toy 64×48-camera rig: thin masked strips suffer from 4:2:0 chroma; quality is tested in
  // transmit/VideoCoding and measured on the telepresence setup (docs/data-reduction.md).
  EXPECT_GT(j["end_to_end_psnr_db"].get<double>(), 15.0);
  EXPECT_GT(j["psnr_used_pixels_db"].get<double>(), 10.0);
  EXPECT_LT(j["coded_bytes_per_frame"].get<double>(), j["raw_bytes_per_frame_full"].get<double>());
  const Result bad = Run("reduce encode --display " + display + " --capture " + (dir_ / "cap").string() + " --frames 2:9");
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("2:9"));

  // The rate–distortion study: three methods, a point per CRF, a plot.
  const std::string plot = (dir_ / "rd.png").string();
  const Result rd = Run("reduce rd-study --display " + display + " --capture " + (dir_ / "cap").string() +
                        " --rig-matched --crf 24,36 --quality-frames 1 --preset ultrafast --picture " + plot + " --json");
  ASSERT_EQ(rd.code, 0) << rd.err;
  const auto study = nlohmann::json::parse(rd.out);
  ASSERT_EQ(study["curves"].size(), 3u);
  for (const auto& c : study["curves"]) EXPECT_EQ(c["points"].size(), 2u) << c["method"];
  EXPECT_TRUE(study.contains("bd_rate_percent_vs_tiled"));
  EXPECT_TRUE(std::filesystem::exists(plot));
  EXPECT_EQ(Run("reduce rd-study --display " + display + " --capture " + (dir_ / "cap").string() + " --crf 99").code, 2);
}

}  // namespace

namespace {

TEST_F(Cli, ConvertReadsVideoCaptures) {
  // The same capture as image frames and as one lossless video per camera converts alike.
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const auto images = dir_ / "images";
  ASSERT_EQ(Run("scene render-rig --scene default --rig " + rig + " --frames 3 --out " + images.string()).code, 0);
  const auto video = dir_ / "video";
  std::filesystem::create_directories(video / "videos");
  std::filesystem::copy_file(images / "rig.json", video / "rig.json");
  auto capture = nlohmann::json::parse(std::ifstream(images / "capture.json"));
  capture["video"] = "videos/{camera}.avi";
  std::ofstream(video / "capture.json") << capture.dump();
  for (const std::string cam : {"cam000", "cam001", "cam002"}) {
    cv::VideoWriter writer((video / "videos" / (cam + ".avi")).string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 25.0, cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened());
    for (int f = 0; f < 3; ++f) {
      writer.write(cv::imread((images / "frames" / ("00000" + std::to_string(f)) / (cam + ".png")).string()));
    }
  }
  for (const char* source : {"images", "video"}) {
    const Result r = Run("convert --display " + display + " --capture " + (dir_ / source).string() +
                         " --frames 0:3 --out " + (dir_ / (std::string(source) + "_out")).string());
    ASSERT_EQ(r.code, 0) << source << ": " << r.err;
  }
  for (int f = 0; f < 3; ++f) {
    const std::string frame = "frames/00000" + std::to_string(f) + "/module_004.png";
    const cv::Mat a = cv::imread((dir_ / "images_out" / frame).string());
    const cv::Mat b = cv::imread((dir_ / "video_out" / frame).string());
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "frame " << f << ": FFV1 is lossless";
  }
  // A camera's video cut short: the error names it, and nothing is written.
  const auto cut = video / "videos" / "cam001.avi";
  std::filesystem::resize_file(cut, std::filesystem::file_size(cut) / 2);
  const Result r = Run("convert --display " + display + " --capture " + video.string() + " --frames 0:3 --out " +
                       (dir_ / "cut_out").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("cam001.avi"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "cut_out"));
}

TEST_F(Cli, ReducePackUnpackKeepsEveryUsedPixel) {
  const std::string display = WriteFile("tiny.json", kTinyDisplay);
  const std::string rig = WriteFile("rig.json", kTinyRig);
  const std::string cap = (dir_ / "cap").string();
  ASSERT_EQ(Run("scene render-rig --scene default --rig " + rig + " --out " + cap).code, 0);
  const Result pack = Run("reduce pack --display " + display + " --capture " + cap + " --rig-matched --out " + (dir_ / "p").string());
  ASSERT_EQ(pack.code, 0) << pack.err;
  const Result unpack = Run("reduce unpack " + (dir_ / "p").string() + " --out " + (dir_ / "u").string());
  ASSERT_EQ(unpack.code, 0) << unpack.err;
  ASSERT_EQ(Run("reduce analyze --display " + display + " --rig " + cap + "/rig.json --masks-out " + (dir_ / "m").string()).code, 0);
  for (const char* cam : {"cam000", "cam001", "cam002"}) {
    const Result c = Run("compare " + cap + "/frames/000000/" + cam + ".png " + (dir_ / "u").string() + "/" + cam +
                         ".png --mask " + (dir_ / "m").string() + "/" + cam + ".png --json");
    ASSERT_EQ(c.code, 0) << c.err;
    EXPECT_EQ(nlohmann::json::parse(c.out)["rmse"].get<double>(), 0.0) << cam;
  }
  std::ofstream(dir_ / "p" / "layout.json") << "{\"format\": \"lfd-packed-frame\", \"version\": 1}";
  const Result broken = Run("reduce unpack " + (dir_ / "p").string() + " --out " + (dir_ / "v").string());
  EXPECT_EQ(broken.code, 1);
  EXPECT_THAT(broken.err, HasSubstr("layout.json"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "v"));
}

// Issue 26 item 5: eyes beyond any float ray aborted inside Embree (`Assertion 'all(valid,
// ray.valid())' failed`, exit 134). Each is refused naming the eye, with exit code 1 (2 for
// what the option parser refuses: nan, inf), and writes nothing.
TEST_F(Cli, EyesOutOfRangeAreRefusedNotAborted) {
  const std::string out = (dir_ / "v.png").string();
  for (const std::string command :
       {"scene render-view --scene screen --display lfd72 --width 64 --height 36 --pixel-samples 1",
        "scene render-view --scene layers --display lfd72 --retarget adaptive --width 64 --height 36 --pixel-samples 1",
        "emulate --model blur --scene screen --display lfd72 --width 64 --height 36"}) {
    for (const std::string eye : {"1e20,0,2500", "1e308,0,0", "0,1e308,2500", "nan,0,0", "0,0,1e300", "0,0,100001"}) {
      const Result r = Run(command + " --eye " + eye + " --out " + out);
      EXPECT_TRUE(r.code == 1 || r.code == 2) << command << " --eye " << eye << ": exit " << r.code << "\n" << r.err;
      EXPECT_THAT(r.err, HasSubstr("eye")) << command << " --eye " << eye;
      EXPECT_FALSE(std::filesystem::exists(out)) << command << " --eye " << eye;
      if (eye == "1e20,0,2500") {
        EXPECT_THAT(r.err, HasSubstr("eye position (1e+20, 0, 2500) mm: each coordinate must be finite and within ±100000 mm"));
      }
    }
  }
}

// Issue 26: `--count 1e99` said only "Could not convert"; the error names the type expected.
TEST_F(Cli, NumbersThatDoNotConvertSayWhatWasExpected) {
  const Result exponent = Run("cluster run --display lfd72 --capture " + dir_.string() + " --count 1e99");
  EXPECT_EQ(exponent.code, 2);
  EXPECT_THAT(exponent.err, HasSubstr("--count: \"1e99\" is not a whole number"));
  const Result huge = Run("cluster run --display lfd72 --capture " + dir_.string() + " --count 99999999999999999999999");
  EXPECT_EQ(huge.code, 2);
  EXPECT_THAT(huge.err, HasSubstr("is not within the range of this option's integer type"));
  EXPECT_THAT(huge.err, ::testing::Not(HasSubstr("Could not convert")));
}

}  // namespace
