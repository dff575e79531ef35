#include "lfd/capture/rig.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lfd/capture/rig_json.h"
#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

TEST(Rig, LinearGeneratorFollowsThesisEquations) {
  LinearRigOptions o;
  o.count = 5;
  o.baseline = 2.0;
  o.distance = 3.0;
  const Rig rig = MakeLinearRig("t", o);
  ASSERT_EQ(rig.cameras.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d c = rig.cameras[i].Centre();
    EXPECT_NEAR(c.x(), -1.0 + 2.0 * i / 4.0, 1e-12);  // C_SP + δ·i/(N−1) (eqs. 2.9–2.11)
    EXPECT_NEAR(c.y(), 0.0, 1e-12);
    EXPECT_NEAR(c.z(), 3.0, 1e-12);
  }
  // Parallel cameras: the point straight ahead of each camera projects to the image centre,
  // and world +x is image right, world +y is image up.
  const Camera& cam = rig.cameras[1];
  const auto p = cam.Project(Eigen::Vector3d(cam.Centre().x(), 0, 0));
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x(), 320.0, 1e-9);
  EXPECT_NEAR(p->y(), 240.0, 1e-9);
  EXPECT_GT(cam.Project(Eigen::Vector3d(cam.Centre().x() + 0.1, 0, 0))->x(), 320.0);
  EXPECT_LT(cam.Project(Eigen::Vector3d(cam.Centre().x(), 0.1, 0))->y(), 240.0);

  o.converge = true;
  const Rig converged = MakeLinearRig("c", o);
  for (const Camera& c : converged.cameras) {
    const auto centre = c.Project(Eigen::Vector3d::Zero());
    EXPECT_NEAR(centre->x(), 320.0, 1e-9);
    EXPECT_NEAR(centre->y(), 240.0, 1e-9);
  }
}

TEST(Rig, PresetsMatchTheThesis) {
  struct Expected {
    const char* name;
    size_t cameras;
    int width, height;
    const char* layout;
    double baseline_mm, arc_deg;
  };
  const Expected expected[] = {{"linear18", 18, 640, 480, "linear", 1500, 0},
                               {"linear27", 27, 960, 720, "linear", 2000, 0},
                               {"linear91", 91, 960, 540, "linear", 4500, 0},
                               {"linear180", 180, 640, 480, "linear", 1500, 0},
                               {"arc180", 180, 640, 480, "arc", 0, 179}};
  EXPECT_EQ(RigPresetNames().size(), std::size(expected));
  for (const auto& e : expected) {
    SCOPED_TRACE(e.name);
    const Rig rig = LoadRigPreset(e.name);
    const auto j = RigSummaryJson(rig);
    EXPECT_EQ(j["cameras"], e.cameras);
    EXPECT_EQ(j["resolution"][0], e.width);
    EXPECT_EQ(j["resolution"][1], e.height);
    EXPECT_EQ(j["layout"], e.layout);
    if (e.baseline_mm > 0) {
      EXPECT_NEAR(j["baseline_mm"].get<double>(), e.baseline_mm, 1e-6);
    }
    if (e.arc_deg > 0) {
      EXPECT_NEAR(j["arc_deg"].get<double>(), e.arc_deg, 1e-6);
      EXPECT_NEAR(j["arc_radius_mm"].get<double>(), 3000.0, 1e-6);
    }
  }
  // Neighbouring arc cameras are 1° apart around the centre.
  const Rig arc = LoadRigPreset("arc180");
  const Eigen::Vector3d a = arc.cameras[10].Centre(), b = arc.cameras[11].Centre();
  EXPECT_NEAR(std::acos(a.normalized().dot(b.normalized())) * 180 / M_PI, 1.0, 1e-9);
}

TEST(Rig, JsonRoundTripKeepsEveryCamera) {
  Rig rig = LoadRigPreset("linear18");
  rig.cameras[3].distortion = {-0.1, 0.02, 0.001, 0.0, 0.0, 0.0, 0.0, 0.0};
  rig.unit = "mm";
  const auto file = std::filesystem::temp_directory_path() / "lfd_rig_test" / "rig.json";
  WriteRigFile(rig, file);
  const Rig back = LoadRigFile(file);
  ASSERT_EQ(back.cameras.size(), rig.cameras.size());
  EXPECT_EQ(back.unit, "mm");
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& a = rig.cameras[i];
    const Camera& b = back.cameras[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_LT((a.K - b.K).norm(), 1e-12);
    EXPECT_EQ(a.distortion, b.distortion);
    EXPECT_LT((a.Centre() - b.Centre()).norm(), 1e-12);
  }
  std::filesystem::remove_all(file.parent_path());
}

// Issue 26: `generate.baseline: 1e308` was reported as "cameras[2]: pose must be finite".
// Every length and position is bounded (1 km) and named.
TEST(Rig, LengthsAreBoundedAndNamed) {
  const std::string linear = R"({"unit": "m", "generate": {"layout": "linear", "count": 3, "baseline": 1.5,
      "distance": 1.6, "resolution": [64, 48], "fov_deg": 50}})";
  auto replace = [](std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  EXPECT_EQ(RigFromJson(JsonValue::Parse(linear, "rig.json")).cameras.size(), 3u);
  EXPECT_EQ(RigFromJson(JsonValue::Parse(replace(linear, "1.5", "1000"), "rig.json")).cameras.size(), 3u);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {replace(linear, "1.5", "1e308"), "rig.json: generate.baseline: expected a length of 0…1000 m (1 km), got 1e+308"},
      {replace(linear, "1.6", "1e308"), "rig.json: generate.distance: expected a length of 0…1000 m"},
      {replace(replace(linear, "\"m\"", "\"mm\""), "1.5", "2e6"), "generate.baseline: expected a length of 0…1e+06 mm"},
      {R"({"generate": {"layout": "arc", "count": 3, "spacing_deg": 1, "radius": 1e300, "resolution": [64, 48],
           "fov_deg": 50}})", "generate.radius"},
      {R"({"cameras": [{"resolution": [10, 10], "K": [[1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 1e300, 0]}]})", "cameras[0].t[1]: expected a coordinate within -1000…1000 m"},
      {replace(linear, "\"unit\": \"m\",", "\"unit\": \"m\", \"roi\": {\"centre\": [0, 0, 0], \"extents\": [1, 1e300, 1]},"),
       "roi.extents[1]"},
  };
  for (const auto& [text, expected] : cases) {
    try {
      RigFromJson(JsonValue::Parse(text, "rig.json"));
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(expected)) << text;
      EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("pose"))) << text;
    }
  }
}

// Random bytes, random changes to a preset and truncations: an InputError naming the file.
TEST(Rig, GarbageAndTruncatedFilesNameTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "lfd_rig_garbage";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string preset = RigToJson(LoadRigPreset("linear18")).dump(1);
  auto load_error = [&](const std::string& bytes) {
    std::ofstream(dir / "r.json", std::ios::binary) << bytes;
    try {
      LoadRigFile(dir / "r.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string(testing::kNoError);
  };
  EXPECT_EQ(load_error(preset), testing::kNoError);
  EXPECT_THAT(load_error(preset + std::string("\0garbage", 8)), HasSubstr("r.json:"));
  testing::ExpectGarbageRefusedNamingTheFile(preset, "r.json", 11, 8, load_error);
  std::filesystem::remove_all(dir);
}

TEST(Rig, BadJsonNamesTheField) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {R"({"generate": {"layout": "linear", "count": 0, "baseline": 1, "distance": 1,
           "resolution": [10, 10], "fov_deg": 40}})", "generate.count"},
      {R"({"generate": {"layout": "zigzag"}})", "generate.layout"},
      {R"({"generate": {"layout": "arc", "count": 10, "spacing_deg": 50, "radius": 1,
           "resolution": [10, 10], "fov_deg": 40}})", "generate.spacing_deg"},
      {R"({"generate": {"layout": "linear", "count": 3, "baseline": -1, "distance": 1,
           "resolution": [10, 10], "fov_deg": 40}})", "generate.baseline"},
      {R"({"cameras": []})", "cameras"},
      {R"({"cameras": [{"resolution": [10, 10], "K": [[1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[2, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]}]})", "cameras[0].R"},
      {R"({"cameras": [{"resolution": [10, 10], "K": [[1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0]}]})", "cameras[0].t"},
      {R"({"cameras": [{"resolution": [10, 10], "K": [[-1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]}]})", "cameras[0]"},
      {R"({"unit": "furlong", "generate": {"layout": "linear", "count": 3, "baseline": 1,
           "distance": 1, "resolution": [10, 10], "fov_deg": 40}})", "unit"},
      {R"({"generate": {}, "cameras": []})", "exactly one"},
      // Camera names become file names: no escaping the output folder, none empty, no repeats.
      {R"({"cameras": [{"name": "../../escape", "resolution": [10, 10], "K": [[1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]}]})", "cameras[0]: name"},
      {R"({"cameras": [{"name": "", "resolution": [10, 10], "K": [[1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]}]})", "empty"},
      {R"({"cameras": [{"name": "a", "resolution": [10, 10], "K": [[1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 0]},
          {"name": "a", "resolution": [10, 10], "K": [[1, 0, 5], [0, 1, 5], [0, 0, 1]],
           "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [1, 0, 0]}]})", "unique"},
  };
  for (const Case& c : cases) {
    try {
      RigFromJson(JsonValue::Parse(c.text, "rig.json"));
      ADD_FAILURE() << "no error for " << c.text;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.expected)) << c.text;
      EXPECT_THAT(e.what(), HasSubstr("rig.json")) << c.text;
    }
  }
  EXPECT_THROW(LoadRigPreset("linear19"), InputError);
}

}  // namespace
}  // namespace lfd
