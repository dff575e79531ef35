#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>

#include "lfd/scene/model_loading.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/file_io.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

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
    LFD_REQUIRE_TEST_DATA(kModels);  // skipped without ../shared/data, failed under CI=true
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
       "motion": {"amplitude": [0.1, 0, 0], "period_frames": 20}, "specular": 0.5, "shininess": 80}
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
  // The box has a highlight; the bunny stays matte.
  EXPECT_EQ(scene.meshes.back().specular, 0.5f);
  EXPECT_EQ(scene.meshes.back().shininess, 80.0f);
  EXPECT_EQ(scene.meshes.front().specular, 0.0f);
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
      {R"({"models": [{"file": ")" + box + R"(", "specular": 1.5}]})", "models[0].specular"},
      {R"({"models": [{"file": ")" + box + R"(", "shininess": 0}]})", "models[0].shininess"},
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
  EXPECT_THAT(error_of("no_such_scene"), HasSubstr("courtyard, default, layers, screen, telepresence, towers"));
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

// Models written by the tests themselves (no shared data needed).
class ModelFiles : public testing::TempDirTest {
 protected:
  void Write(const std::filesystem::path& file, const std::string& bytes) {
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << bytes;
  }
  static std::string Load(const std::filesystem::path& file) {
    return testing::InputErrorMessage([&] {
      Scene s;
      LoadModel(file, Eigen::Affine3d::Identity(), 0, s);
    });
  }
  // One triangle: 3 × VEC3 positions (36 bytes as floats) from `buffer` (its "uri" and
  // "byteLength"); the accessor's componentType, the nodes and scenes, and `extra` top-level
  // fields can be changed.
  static std::string Gltf(const std::string& buffer, int component_type = 5126,
                          const std::string& nodes = R"([{"mesh": 0}])", const std::string& scenes = R"([{"nodes": [0]}])",
                          const std::string& extra = "") {
    return R"({"asset": {"version": "2.0"}, "scenes": )" + scenes + R"(, "nodes": )" + nodes + R"(,
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "buffers": [)" + buffer + R"(],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "accessors": [{"bufferView": 0, "componentType": )" + std::to_string(component_type) +
           R"(, "count": 3, "type": "VEC3"}])" + extra + "}";
  }
  static std::string TriangleBytes() {
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    return std::string(reinterpret_cast<const char*>(p), sizeof p);
  }
};

// Issue 26 item 11: a glTF buffer or image outside the model's folder was opened (`../`, an
// absolute path, URL-encoded dots, a symbolic link out); "/etc/passwd" was "File not found".
TEST_F(ModelFiles, GltfFilesOutsideTheModelFolderAreRefused) {
  const auto model = dir_ / "model";
  Write(dir_ / "outside.bin", TriangleBytes());
  Write(model / "inside.bin", TriangleBytes());
  Write(model / "ok.gltf", Gltf(R"({"uri": "inside.bin", "byteLength": 36})"));
  Scene scene;
  LoadModel(model / "ok.gltf", Eigen::Affine3d::Identity(), 0, scene);
  EXPECT_EQ(scene.TriangleCount(), 1u);

  std::filesystem::create_symlink(dir_ / "outside.bin", model / "link.bin");
  for (const std::string& uri : std::vector<std::string>{"../outside.bin", "/etc/passwd", "%2e%2e/outside.bin", "%2E%2E%2Foutside.bin",
                                "sub/../../outside.bin", "link.bin", (dir_ / "outside.bin").string()}) {
    Write(model / "m.gltf", Gltf(R"({"uri": ")" + uri + R"(", "byteLength": 36})"));
    const std::string e = Load(model / "m.gltf");
    EXPECT_THAT(e, HasSubstr("m.gltf: buffers[0].uri")) << uri;
    EXPECT_THAT(e, HasSubstr("lies outside the model's folder")) << uri;
    EXPECT_THAT(e, Not(HasSubstr("File not found"))) << uri;
  }
  // Images too (tinygltf only warns about an image it cannot load).
  Write(dir_ / "tex.png", "\x89PNG\r\n\x1a\n");
  Write(model / "img.gltf", Gltf(R"({"uri": "inside.bin", "byteLength": 36})", 5126, R"([{"mesh": 0}])",
                                 R"([{"nodes": [0]}])", R"(, "images": [{"uri": "../tex.png"}])"));
  EXPECT_THAT(Load(model / "img.gltf"), AllOf(HasSubstr("images[0].uri"), HasSubstr("lies outside the model's folder")));
}

// Issue 26, vague errors: byteLength 1e15 blamed the data URI, componentType 5130 said "reads
// past the end", a chain of 100,001 nodes said "node 65 does not exist".
TEST_F(ModelFiles, GltfBoundsNameTheFieldAndTheLimit) {
  const std::string data = R"({"uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA", )";
  Write(dir_ / "ok.gltf", Gltf(data + R"("byteLength": 36})"));
  Scene scene;
  LoadModel(dir_ / "ok.gltf", Eigen::Affine3d::Identity(), 0, scene);
  EXPECT_EQ(scene.TriangleCount(), 1u);

  Write(dir_ / "long.gltf", Gltf(data + R"("byteLength": 1e15})"));
  EXPECT_THAT(Load(dir_ / "long.gltf"),
              AllOf(HasSubstr("long.gltf: buffers[0].byteLength"), HasSubstr("1073741824"), Not(HasSubstr("uri"))));
  Write(dir_ / "double.gltf", Gltf(data + R"("byteLength": 36})", 5130));
  EXPECT_THAT(Load(dir_ / "double.gltf"),
              AllOf(HasSubstr("accessors[0].componentType: 5130 is not supported"), HasSubstr("5126 (FLOAT)"),
                    Not(HasSubstr("past the end"))));

  auto chain = [&](int n) {
    std::string nodes = "[";
    for (int i = 0; i + 1 < n; ++i) nodes += R"({"children": [)" + std::to_string(i + 1) + "]},";
    return nodes + R"({"mesh": 0}])";
  };
  Write(dir_ / "deepest.gltf", Gltf(data + R"("byteLength": 36})", 5126, chain(kMaxGltfNodeDepth)));
  Scene deepest;
  LoadModel(dir_ / "deepest.gltf", Eigen::Affine3d::Identity(), 0, deepest);
  EXPECT_EQ(deepest.TriangleCount(), 1u);
  Write(dir_ / "deeper.gltf", Gltf(data + R"("byteLength": 36})", 5126, chain(kMaxGltfNodeDepth + 1)));
  EXPECT_THAT(Load(dir_ / "deeper.gltf"), HasSubstr("nodes[64]: the node hierarchy is deeper than 64 levels"));
  Write(dir_ / "chain.gltf", Gltf(data + R"("byteLength": 36})", 5126, chain(100001)));
  EXPECT_THAT(Load(dir_ / "chain.gltf"),
              AllOf(HasSubstr("chain.gltf: nodes[64]: the node hierarchy is deeper than 64 levels"),
                    Not(HasSubstr("does not exist"))));
  // Two parents, a cycle, a missing child.
  Write(dir_ / "shared.gltf", Gltf(data + R"("byteLength": 36})", 5126,
                                   R"([{"children": [2]}, {"children": [2]}, {"mesh": 0}])", R"([{"nodes": [0, 1]}])"));
  EXPECT_THAT(Load(dir_ / "shared.gltf"), HasSubstr("nodes[2] is reached twice"));
  Write(dir_ / "cycle.gltf", Gltf(data + R"("byteLength": 36})", 5126, R"([{"mesh": 0, "children": [1]}, {"children": [0]}])"));
  EXPECT_THAT(Load(dir_ / "cycle.gltf"), HasSubstr("nodes[0] is reached twice"));
  Write(dir_ / "orphan.gltf", Gltf(data + R"("byteLength": 36})", 5126, R"([{"mesh": 0, "children": [7]}])"));
  EXPECT_THAT(Load(dir_ / "orphan.gltf"), HasSubstr("nodes[0].children[0]: node 7 does not exist (the file has 1 nodes)"));
  // Trailing bytes after the JSON document, a NUL among them, as for every JSON input.
  Write(dir_ / "nul.gltf", Gltf(data + R"("byteLength": 36})") + std::string("\0garbage", 8));
  EXPECT_THAT(Load(dir_ / "nul.gltf"), HasSubstr("nul.gltf: byte"));
  Write(dir_ / "trailing.gltf", Gltf(data + R"("byteLength": 36})") + " garbage");
  EXPECT_THAT(Load(dir_ / "trailing.gltf"), HasSubstr("trailing.gltf: not a readable glTF"));
  // POSITION values are bounded like OBJ coordinates.
  const float far[9] = {0, 0, 0, 1e30f, 0, 0, 0, 1, 0};
  Write(dir_ / "far.bin", std::string(reinterpret_cast<const char*>(far), sizeof far));
  Write(dir_ / "far.gltf", Gltf(R"({"uri": "far.bin", "byteLength": 36})"));
  EXPECT_THAT(Load(dir_ / "far.gltf"), HasSubstr("POSITION 1 is"));
}

// Issue 26 item 10: an index past int's range landed on an existing vertex, "nan" was read as
// 0, and mtllib (and map_Kd) could name any file.
TEST_F(ModelFiles, ObjIndicesNumbersAndFilesAreCheckedWithFileAndLine) {
  const std::string vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  struct Case {
    std::string obj;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {vertices + "f 1 2 99999999999999999999\n", {"m.obj:4: f: vertex index \"99999999999999999999\" out of range", "1…3"}},
      {vertices + "f 1 2 4\n", {"m.obj:4: f: vertex index \"4\" out of range"}},
      {vertices + "f 1 2 0\n", {"m.obj:4: f: vertex index \"0\""}},
      {vertices + "f 1 2 -4\n", {"m.obj:4: f: vertex index \"-4\""}},
      {vertices + "f 1/1 2/1 3/1\n", {"m.obj:4: f: texture coordinate index \"1\" out of range"}},
      {vertices + "f 1 2 3x\n", {"m.obj:4: f: vertex index \"3x\""}},
      {vertices + "f 1 2\n", {"m.obj:4: f: 2 corners; expected at least 3"}},
      {"v nan 0 0\n" + vertices + "f 2 3 4\n", {"m.obj:1: v: \"nan\": expected a finite number"}},
      {"v 0 inf 0\n" + vertices + "f 2 3 4\n", {"m.obj:1: v: \"inf\""}},
      {"v 0 0 1e300\n" + vertices + "f 2 3 4\n", {"m.obj:1: v: \"1e300\"", "±1e+09"}},
      {"v 0 0\n" + vertices + "f 2 3 4\n", {"m.obj:1: v: 2 numbers; expected 3…7"}},
      {vertices + "vt 0.5 nan\nf 1 2 3\n", {"m.obj:4: vt: \"nan\""}},
      {"mtllib ../../../../etc/passwd\n" + vertices + "f 1 2 3\n",
       {"m.obj:1: mtllib: \"../../../../etc/passwd\" lies outside the model's folder"}},
      {"mtllib /etc/passwd\n" + vertices + "f 1 2 3\n", {"m.obj:1: mtllib: \"/etc/passwd\" lies outside"}},
      {vertices + "f 1 2 3\n" + std::string(1, '\0') + "garbage\n", {"m.obj:5: a NUL byte"}},
  };
  for (const Case& c : cases) {
    Write(dir_ / "m.obj", c.obj);
    const std::string e = Load(dir_ / "m.obj");
    for (const std::string& expected : c.expected) EXPECT_THAT(e, HasSubstr(expected)) << c.obj;
  }
  // Relative (negative) indices, v//vn and v/vt/vn stay readable.
  Write(dir_ / "ok.obj", vertices + "vt 0 0\nvn 0 0 1\nf -3 -2 -1\nf 1//1 2//1 3//1\nf 1/1/1 2/1/1 3/1/1\n");
  Scene scene;
  LoadModel(dir_ / "ok.obj", Eigen::Affine3d::Identity(), 0, scene);
  EXPECT_EQ(scene.TriangleCount(), 3u);
  // A texture outside the folder is refused, naming the MTL file and material; one that is
  // missing inside it is still only a warning.
  Write(dir_ / "tex.png", "\x89PNG\r\n\x1a\n");
  Write(dir_ / "model" / "m.mtl", "newmtl a\nKd 1 0 0\nmap_Kd ../tex.png\nnewmtl b\nKd 0 1 0\nmap_Kd missing.png\n");
  Write(dir_ / "model" / "m.obj", "mtllib m.mtl\n" + vertices + "usemtl a\nf 1 2 3\n");
  EXPECT_THAT(Load(dir_ / "model" / "m.obj"),
              AllOf(HasSubstr("m.mtl: material \"a\": map_Kd: \"../tex.png\" lies outside the model's folder")));
  Write(dir_ / "model" / "m.mtl", "newmtl b\nKd 0 1 0\nmap_Kd missing.png\n");
  Write(dir_ / "model" / "m.obj", "mtllib m.mtl\n" + vertices + "usemtl b\nf 1 2 3\n");
  Scene textured;
  LoadModel(dir_ / "model" / "m.obj", Eigen::Affine3d::Identity(), 0, textured);
  ASSERT_EQ(textured.meshes.size(), 1u);
  EXPECT_NEAR(textured.meshes[0].colour.y(), 1.0f, 1e-6f);  // the MTL was read
}

// Issue 26 item 6: model files, their buffers and textures are bounded in size, and special
// files are refused before anything is read.
TEST_F(ModelFiles, SpecialAndOversizedFilesAreRefused) {
  std::filesystem::create_symlink("/dev/zero", dir_ / "zero.obj");
  EXPECT_THAT(Load(dir_ / "zero.obj"), AllOf(HasSubstr("zero.obj: is a character device"), HasSubstr("regular files")));
  ASSERT_EQ(mkfifo((dir_ / "pipe.gltf").c_str(), 0600), 0);
  EXPECT_THAT(Load(dir_ / "pipe.gltf"), HasSubstr("pipe.gltf: is a FIFO"));  // and does not block
  // A sparse file one byte over the bound (no disk space used).
  const auto big = dir_ / "big.glb";
  Write(big, "");
  std::filesystem::resize_file(big, kModelFileBound.max_bytes + 1);
  EXPECT_THAT(Load(big), AllOf(HasSubstr("big.glb: 1073741825 bytes, more than the 1073741824 bytes"),
                               HasSubstr("a model file may have")));
  // A glTF buffer that links to a special file is outside the folder; a FIFO inside is refused
  // as a special file.
  std::filesystem::create_symlink("/dev/zero", dir_ / "zero.bin");
  Write(dir_ / "zero.gltf", Gltf(R"({"uri": "zero.bin", "byteLength": 36})"));
  EXPECT_THAT(Load(dir_ / "zero.gltf"), HasSubstr("lies outside the model's folder"));
  ASSERT_EQ(mkfifo((dir_ / "fifo.bin").c_str(), 0600), 0);
  Write(dir_ / "fifo.gltf", Gltf(R"({"uri": "fifo.bin", "byteLength": 36})"));
  EXPECT_THAT(Load(dir_ / "fifo.gltf"), AllOf(HasSubstr("fifo.gltf"), HasSubstr("fifo.bin: is a FIFO")));
}

// Random bytes and truncations of good models: each is an InputError naming the file (or, for
// a truncation that is still a model, loads); never another exception or a crash.
TEST_F(ModelFiles, GarbageAndTruncatedModelsAreInputErrorsNamingTheFile) {
  std::mt19937 random(26);
  const std::string data = R"({"uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA", )";
  const std::string gltf = Gltf(data + R"("byteLength": 36})");
  const std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nusemtl a\nf 1/1/1 2/1/1 3/1/1\n";
  Write(dir_ / "m.mtl", "newmtl a\nKd 1 0 0\n");
  for (const char* ext : {".obj", ".gltf", ".glb"}) {
    for (int trial = 0; trial < 100; ++trial) {
      std::string bytes(std::uniform_int_distribution<size_t>(0, 400)(random), '\0');
      for (char& c : bytes) c = static_cast<char>(random());
      if (std::string(ext) == ".glb" && trial % 2) bytes.replace(0, std::min<size_t>(4, bytes.size()), "glTF");
      const auto file = dir_ / (std::string("garbage") + ext);
      Write(file, bytes);
      EXPECT_THAT(Load(file), HasSubstr(file.string())) << ext << " trial " << trial;
    }
  }
  for (const auto& [ext, text] : {std::pair<std::string, std::string>{".obj", obj}, {".gltf", gltf}}) {
    for (size_t n = 0; n < text.size(); ++n) {
      const auto file = dir_ / ("cut" + ext);
      Write(file, text.substr(0, n));
      try {
        Scene s;
        LoadModel(file, Eigen::Affine3d::Identity(), 0, s);
        EXPECT_EQ(ext, ".obj") << "a cut glTF loaded at " << n;  // a cut OBJ may still hold a triangle
      } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr(file.string())) << ext << " cut at " << n;
      }
    }
  }
}

// Scene JSON: every number bounded and named; random changes, random bytes and truncations are
// InputErrors naming the file.
TEST_F(ModelFiles, SceneJsonNumbersAreBoundedAndGarbageNamesTheFile) {
  Write(dir_ / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string good = R"({"models": [{"file": "tri.obj", "translation": [0, 0, -1], "scale": 2,
      "motion": {"amplitude": [0.1, 0, 0], "period_frames": 20}}],
    "lighting": {"direction": [0, 1, 1], "ambient": 0.3}, "viewpoint": [0, 0, 2],
    "display_from_world": {"scale": 250, "translation_mm": [0, 0, -100]}})";
  auto load_error = [&](const std::string& text) {
    Write(dir_ / "s.json", text);
    try {
      LoadScene((dir_ / "s.json").string());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string(testing::kNoError);
  };
  ASSERT_EQ(load_error(good), testing::kNoError);
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {replace("[0, 0, -1]", "[0, 1e300, -1]"), "s.json: models[0].translation[1]: expected a number within ±1e+06"},
      {replace("\"scale\": 2", "\"scale\": 1e300"), "models[0].scale: expected a positive number up to 1e+06"},
      {replace("\"period_frames\": 20", "\"period_frames\": 1e300"), "models[0].motion.period_frames"},
      {replace("[0, 1, 1]", "[1e200, 1e200, 1e200]"), "lighting.direction[0]"},
      {replace("\"ambient\": 0.3", "\"ambient\": -1"), "lighting.ambient: expected a number ≥ 0"},
      {replace("[0, 0, 2]", "[0, 0, 1e308]"), "viewpoint[2]"},
      {replace("\"scale\": 250", "\"scale\": 1e300"), "display_from_world.scale"},
      {replace("tri.obj", "../outside.obj"), "models[0].file"},
  };
  for (const auto& [text, expected] : cases) EXPECT_THAT(load_error(text), HasSubstr(expected)) << text;
  testing::ExpectGarbageRefusedNamingTheFile(good, "s.json", 5, 6, load_error);
}

}  // namespace
}  // namespace lfd
