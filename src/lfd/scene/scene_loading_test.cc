#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "lfd/scene/model_loading.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kModels = std::filesystem::path(LFD_SHARED_DATA_DIR) / "models";

// Bounds of the `v x y z` lines of an OBJ file, read independently of the loader.
Eigen::AlignedBox3d ObjVertexBounds(const std::filesystem::path& file) {
  std::ifstream in(file);
  Eigen::AlignedBox3d box;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream s(line.substr(2));
    double x, y, z;
    s >> x >> y >> z;
    box.extend(Eigen::Vector3d(x, y, z));
  }
  return box;
}

class SharedModels : public testing::TempDirTest {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kModels)) GTEST_SKIP() << kModels << " is absent";
    TempDirTest::SetUp();
  }
};

TEST_F(SharedModels, ObjModelsLoadWithTheFilesBounds) {
  for (const char* name : {"bunny.obj", "OBJ/spider.obj", "OBJ/WusonOBJ.obj"}) {
    const Scene scene = LoadScene((kModels / name).string());
    const Eigen::AlignedBox3d expected = ObjVertexBounds(kModels / name);
    const Eigen::AlignedBox3d got = scene.Bounds();
    // Bounds of the vertices faces use; the files reference all of them.
    EXPECT_LT((got.min() - expected.min()).norm(), 1e-4 * expected.sizes().norm()) << name;
    EXPECT_LT((got.max() - expected.max()).norm(), 1e-4 * expected.sizes().norm()) << name;
    EXPECT_GT(scene.TriangleCount(), 1000u) << name;
  }
  // The spider's one texture that exists is found (the others fall back to colours).
  const Scene spider = LoadScene((kModels / "OBJ/spider.obj").string());
  ASSERT_EQ(spider.textures.size(), 1u);
  EXPECT_THAT(spider.textures[0].name, HasSubstr("SpiderTex.jpg"));
}

TEST_F(SharedModels, GltfBoxTexturedLoadsAndRendersItsTexture) {
  const Scene scene = LoadScene((kModels / "glTF2/BoxTextured-glTF/BoxTextured.gltf").string());
  EXPECT_EQ(scene.TriangleCount(), 12u);
  ASSERT_EQ(scene.textures.size(), 1u);
  // POSITION min/max are ±0.5; the node matrix rotates about x, which keeps the cube's box.
  EXPECT_LT((scene.Bounds().min() - Eigen::Vector3d::Constant(-0.5)).norm(), 1e-6);
  EXPECT_LT((scene.Bounds().max() - Eigen::Vector3d::Constant(0.5)).norm(), 1e-6);
  // Looking at the +z face: the texture shows more than a couple of colours.
  const RayTracer tracer(scene, Sim3d());
  std::set<std::tuple<int, int, int>> colours;
  for (double x = -0.45; x <= 0.45; x += 0.01) {
    for (double y = -0.45; y <= 0.45; y += 0.05) {
      const Hit h = tracer.Trace(Ray{Eigen::Vector3d(x, y, 2), Eigen::Vector3d(0, 0, -1)});
      ASSERT_TRUE(h.hit());
      EXPECT_NEAR(h.point.z(), 0.5, 1e-6);
      colours.insert({int(h.colour.x() * 20), int(h.colour.y() * 20), int(h.colour.z() * 20)});
    }
  }
  EXPECT_GT(colours.size(), 3u);
}

TEST_F(SharedModels, BinaryGltfLoads) {
  const Scene scene = LoadScene((kModels / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb").string());
  EXPECT_GT(scene.meshes.size(), 10u);
  EXPECT_GT(scene.TriangleCount(), 10000u);
}

TEST_F(SharedModels, SceneJsonPlacesModels) {
  std::ofstream(dir_ / "scene.json") << R"({
    "name": "two",
    "models": [
      {"file": ")" << (kModels / "bunny.obj").string() << R"(", "translation": [0, 0, -1], "scale": 2.0},
      {"file": ")" << (kModels / "glTF2/BoxTextured-glTF/BoxTextured.gltf").string() << R"(", "translation": [1, 0, -2],
       "motion": {"amplitude": [0.1, 0, 0], "period_frames": 20}}
    ],
    "roi": {"centre": [0.5, 0, -1.5], "extents": [3, 2, 2]},
    "lighting": {"direction": [0, 1, 1], "ambient": 0.3},
    "background": [0, 0, 0],
    "behind_screen_fraction": 0.2,
    "display_from_world": {"scale": 250, "translation_mm": [0, 0, -100]}
  })";
  // Model paths that are absolute stay absolute (base_folder / absolute = absolute).
  const Scene scene = LoadScene((dir_ / "scene.json").string());
  EXPECT_EQ(scene.name, "two");
  EXPECT_NEAR(scene.roi.extents.x(), 3.0, 1e-12);
  EXPECT_NEAR(scene.behind_screen_fraction, 0.2, 1e-12);
  EXPECT_EQ(scene.meshes.back().object_id, 1);
  // The box moves over frames; the bunny does not.
  EXPECT_NE(scene.meshes.back().motion.OffsetAt(5).x(), 0.0);
  EXPECT_EQ(scene.meshes.front().motion.OffsetAt(5), Eigen::Vector3d::Zero());
  ASSERT_TRUE(scene.display_from_world.has_value());
  EXPECT_LT(((*scene.display_from_world) * Eigen::Vector3d(0, 0, 1) - Eigen::Vector3d(0, 0, 150)).norm(), 1e-9);
  const auto info = SceneSummaryJson(scene);
  EXPECT_EQ(info["triangles"], scene.TriangleCount());
}

TEST_F(SharedModels, BadInputGivesClearErrors) {
  auto error_of = [&](const std::string& name_or_file) {
    return testing::InputErrorMessage([&] { LoadScene(name_or_file); });
  };
  EXPECT_THAT(error_of((dir_ / "missing.obj").string()), HasSubstr("missing.obj"));
  EXPECT_THAT(error_of((dir_ / "missing.gltf").string()), HasSubstr("no such file"));
  std::ofstream(dir_ / "broken.gltf") << "{ this is not gltf";
  EXPECT_THAT(error_of((dir_ / "broken.gltf").string()), HasSubstr("broken.gltf"));
  std::ofstream(dir_ / "broken.glb") << "glTF\x02\x00\x00\x00garbage";
  EXPECT_THAT(error_of((dir_ / "broken.glb").string()), HasSubstr("not a readable glTF"));
  std::ofstream(dir_ / "empty.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  EXPECT_THAT(error_of((dir_ / "empty.obj").string()), HasSubstr("no triangles"));
  std::ofstream(dir_ / "model.stl") << "solid x";
  EXPECT_THAT(testing::InputErrorMessage([&] { Scene s; LoadModel(dir_ / "model.stl", Eigen::Affine3d::Identity(), 0, s); }),
              HasSubstr("unsupported model format"));
  const std::string box = (kModels / "glTF2/BoxTextured-glTF/BoxTextured.gltf").string();
  const std::vector<std::pair<std::string, std::string>> bad_json = {
      {R"({"models": [{"file": ")" + box + R"(", "colour": 1}]})", "models[0].colour"},
      {R"({"models": [{"file": ")" + box + R"(", "scale": -1}]})", "models[0].scale"},
      {R"({"models": [{"file": "nothere.obj"}]})", "nothere.obj"},
      {R"({"models": []})", "models"},
      {R"({"models": [{"file": ")" + box + R"("}], "roi": {"centre": [0, 0, 0], "extents": [1, 0, 1]}})", "roi.extents[1]"},
      {R"({"models": [{"file": ")" + box + R"("}], "background": [2, 0, 0]})", "background"},
      {R"({"models": [{"file": ")" + box + R"("}], "lighting": {"direction": [0, 0, 0]}})", "lighting.direction"},
  };
  for (const auto& [text, field] : bad_json) {
    std::ofstream(dir_ / "bad.json") << text;
    const std::string e = error_of((dir_ / "bad.json").string());
    EXPECT_THAT(e, HasSubstr(field)) << text;
    EXPECT_THAT(e, HasSubstr("bad.json")) << text;
  }
  EXPECT_THAT(error_of("no_such_scene"), HasSubstr("default, layers, screen, telepresence, towers"));
}

// Indices inside glTF files that tinygltf does not check are checked by the loader.
TEST_F(SharedModels, GltfIndicesAreBoundsChecked) {
  // One triangle: positions (3 × 3 floats) and indices (3 shorts) in an embedded buffer.
  const std::string good = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA";  // indices 0 1 2
  const std::string past_end = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAkA";  // indices 0 1 9
  auto gltf = [&](const std::string& scene, const std::string& buffer, const std::string& indices) {
    return R"({"asset": {"version": "2.0"}, "scene": )" + scene + R"(, "scenes": [{"nodes": [0]}],
      "nodes": [{"mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0})" + indices + R"(}]}],
      "buffers": [{"byteLength": 42, "uri": "data:application/octet-stream;base64,)" + buffer + R"("}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]},
                    {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]})";
  };
  auto load = [&](const std::string& text) {
    std::ofstream(dir_ / "m.gltf") << text;
    Scene s;
    LoadModel(dir_ / "m.gltf", Eigen::Affine3d::Identity(), 0, s);
    return s;
  };
  EXPECT_EQ(load(gltf("0", good, R"(, "indices": 1)")).meshes.at(0).triangles.size(), 1u);
  EXPECT_THAT(testing::InputErrorMessage([&] { load(gltf("3", good, "")); }), HasSubstr("\"scene\": 3 does not exist"));
  EXPECT_THAT(testing::InputErrorMessage([&] { load(gltf("0", good, R"(, "indices": 7)")); }), HasSubstr("out of bounds"));
  EXPECT_THAT(testing::InputErrorMessage([&] { load(gltf("0", past_end, R"(, "indices": 1)")); }),
              HasSubstr("index 2 is 9, expected a vertex within 0…2"));
}

}  // namespace
}  // namespace lfd
