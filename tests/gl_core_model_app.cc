// A core-profile GLX program of ours (docs/gl.md "Shader programs"): OpenGL 3.3 core, GLSL
// 3.30, a textured glTF model (positions, texture coordinates, indices, its base-colour image)
// in a vertex array of buffers, drawn indexed and instanced — two copies side by side through a
// per-instance offset attribute — with one model-view-projection uniform, depth test and back-
// face culling. Each triangle is cut into K × K (`gl_core_model_app MODEL.gltf K FRAMES
// [DRAWN.json]`), and DRAWN.json says what it drew in its eye space — the model file, its
// projection, each instance's eye_from_model and the tint — so `lfd gl compare --drawn` can
// ray-trace the same model at the same place. It reads only what BoxTextured-style glTF files
// hold (one texture, float positions and texture coordinates, 16- or 32-bit indices, node
// matrices) with nlohmann/json and OpenCV, not lfd, so it stays a program of its own.
#include <Eigen/Geometry>  // before X11's headers, which define Success
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glx.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/gl_test_window.h"

namespace {

struct Model {
  std::vector<float> vertices;  // x, y, z, u, v
  std::vector<uint32_t> indices;
  cv::Mat rgb;
};

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The glTF's first mesh primitive, node matrices applied; false with a message when it is not that simple.
bool LoadGltf(const std::filesystem::path& file, Model* m) {
  const nlohmann::json g = nlohmann::json::parse(ReadFile(file), nullptr, false);
  if (g.is_discarded() || !g.contains("meshes") || !g.contains("buffers")) return false;
  const std::string bin = ReadFile(file.parent_path() / g["buffers"][0]["uri"].get<std::string>());
  const auto element = [&](int accessor, size_t i, int k) -> double {
    const auto& a = g["accessors"][accessor];
    const auto& v = g["bufferViews"][a["bufferView"].get<int>()];
    const int type = a["componentType"];
    const size_t size = type == 5126 || type == 5125 ? 4 : 2;
    const size_t comps = a["type"] == "VEC3" ? 3 : a["type"] == "VEC2" ? 2 : 1;
    const size_t stride = v.value("byteStride", static_cast<int>(size * comps));
    const size_t at = v.value("byteOffset", 0) + a.value("byteOffset", 0) + i * stride + static_cast<size_t>(k) * size;
    if (at + size > bin.size()) return 0;
    if (type == 5126) {
      float f;
      std::memcpy(&f, bin.data() + at, 4);
      return f;
    }
    uint32_t u = 0;
    std::memcpy(&u, bin.data() + at, size);
    return u;
  };
  // The node chain down to the mesh (BoxTextured: a root with a matrix and a child with the mesh).
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
  for (const auto& node : g["nodes"]) {
    if (node.contains("matrix")) {
      std::vector<double> v = node["matrix"];
      world = world * Eigen::Map<Eigen::Matrix4d>(v.data());
    }
    if (node.contains("mesh")) break;
  }
  const auto& p = g["meshes"][0]["primitives"][0];
  const int position = p["attributes"]["POSITION"], uv = p["attributes"]["TEXCOORD_0"], indices = p["indices"];
  const size_t n = g["accessors"][position]["count"];
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector4d x = world * Eigen::Vector4d(element(position, i, 0), element(position, i, 1), element(position, i, 2), 1);
    m->vertices.insert(m->vertices.end(), {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z()),
                                           static_cast<float>(element(uv, i, 0)), static_cast<float>(element(uv, i, 1))});
  }
  const size_t ni = g["accessors"][indices]["count"];
  for (size_t i = 0; i < ni; ++i) m->indices.push_back(static_cast<uint32_t>(element(indices, i, 0)));
  const std::string image = g["images"][0]["uri"];
  cv::Mat bgr = cv::imread((file.parent_path() / image).string(), cv::IMREAD_COLOR);
  if (bgr.empty()) return false;
  cv::cvtColor(bgr, m->rgb, cv::COLOR_BGR2RGB);
  return !m->indices.empty();
}

// Each triangle into K × K, its texture coordinates interpolated alike.
void Tessellate(Model* m, int k) {
  if (k <= 1) return;
  std::vector<float> v;
  std::vector<uint32_t> idx;
  for (size_t t = 0; t + 2 < m->indices.size(); t += 3) {
    const float* a = &m->vertices[m->indices[t] * 5];
    const float* b = &m->vertices[m->indices[t + 1] * 5];
    const float* c = &m->vertices[m->indices[t + 2] * 5];
    const auto base = static_cast<uint32_t>(v.size() / 5);
    // Grid points (i, j), i + j ≤ k: a + (i/k)(b − a) + (j/k)(c − a).
    const auto id = [&](int i, int j) { return base + static_cast<uint32_t>(i * (k + 1) - i * (i - 1) / 2 + j); };
    for (int i = 0; i <= k; ++i) {
      for (int j = 0; j + i <= k; ++j) {
        for (int q = 0; q < 5; ++q) v.push_back(a[q] + (b[q] - a[q]) * static_cast<float>(i) / k + (c[q] - a[q]) * static_cast<float>(j) / k);
      }
    }
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j + i < k; ++j) {
        idx.insert(idx.end(), {id(i, j), id(i + 1, j), id(i, j + 1)});
        if (i + j + 1 < k) idx.insert(idx.end(), {id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  }
  m->vertices = std::move(v);
  m->indices = std::move(idx);
}

GLuint Shader(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    std::fprintf(stderr, "gl_core_model_app: %s\n", log);
  }
  return s;
}

constexpr const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 position;
in vec2 uv;      // located by the driver, asked for with glGetAttribLocation
in vec3 offset;  // per instance
uniform mat4 mvp;
out vec2 v_uv;
void main() {
  v_uv = uv;
  gl_Position = mvp * vec4(position + offset, 1.0);
}
)";
constexpr const char* kFragment = R"(#version 330 core
in vec2 v_uv;
uniform sampler2D image;
uniform vec3 tint;
out vec4 colour;
void main() { colour = vec4(texture(image, v_uv).rgb * tint, 1.0); }
)";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: gl_core_model_app MODEL.gltf [K] [FRAMES] [DRAWN.json]\n");
    return 2;
  }
  const std::filesystem::path model_file = argv[1];
  const int k = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
  const int frames = argc > 3 ? std::atoi(argv[3]) : 100;
  Model model;
  if (!LoadGltf(model_file, &model)) {
    std::fprintf(stderr, "gl_core_model_app: %s is not a glTF this program reads\n", model_file.c_str());
    return 2;
  }
  Tessellate(&model, k);
  const int width = 320, height = 240;
  const GlTestWindow window(width, height, /*core=*/true);
  if (!window.ok("gl_core_model_app")) return 2;

  // The pose: the model (BoxTextured: a unit cube) turned 30° about y and 20° about x, 5 units
  // in front of the eye; the copies 0.8 units left and right of its centre.
  const Eigen::Affine3d view_from_model = Eigen::Translation3d(0, 0, -5) * Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                                          Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitY());
  const double fovy = 30 * M_PI / 180, aspect = static_cast<double>(width) / height, n = 1, f = 20;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Zero();
  projection(0, 0) = 1 / (std::tan(fovy / 2) * aspect);
  projection(1, 1) = 1 / std::tan(fovy / 2);
  projection(2, 2) = -(f + n) / (f - n);
  projection(2, 3) = -2 * f * n / (f - n);
  projection(3, 2) = -1;
  const Eigen::Matrix4f mvp = (projection * view_from_model.matrix()).cast<float>();
  const float offsets[] = {-0.8f, 0, 0, 0.8f, 0, 0};
  const float tint[] = {1.0f, 0.9f, 0.8f};

  const GLuint program = glCreateProgram();
  glAttachShader(program, Shader(GL_VERTEX_SHADER, kVertex));
  glAttachShader(program, Shader(GL_FRAGMENT_SHADER, kFragment));
  glLinkProgram(program);
  const GLint uv = glGetAttribLocation(program, "uv"), offset = glGetAttribLocation(program, "offset");
  GLuint vao = 0, buffers[3] = {0, 0, 0}, texture = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(3, buffers);
  glBindBuffer(GL_ARRAY_BUFFER, buffers[0]);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(model.vertices.size() * 4), model.vertices.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 20, nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(static_cast<GLuint>(uv), 2, GL_FLOAT, GL_FALSE, 20, reinterpret_cast<void*>(12));
  glEnableVertexAttribArray(static_cast<GLuint>(uv));
  glBindBuffer(GL_ARRAY_BUFFER, buffers[1]);
  glBufferData(GL_ARRAY_BUFFER, sizeof offsets, offsets, GL_STATIC_DRAW);
  glVertexAttribPointer(static_cast<GLuint>(offset), 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(static_cast<GLuint>(offset));
  // Fetched by name, as loaders do.
  const auto divisor = reinterpret_cast<PFNGLVERTEXATTRIBDIVISORPROC>(glXGetProcAddressARB(reinterpret_cast<const GLubyte*>("glVertexAttribDivisor")));
  const auto draw = reinterpret_cast<PFNGLDRAWELEMENTSINSTANCEDPROC>(glXGetProcAddressARB(reinterpret_cast<const GLubyte*>("glDrawElementsInstanced")));
  divisor(static_cast<GLuint>(offset), 1);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[2]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(model.indices.size() * 4), model.indices.data(), GL_STATIC_DRAW);
  glGenTextures(1, &texture);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);  // RGB rows of any width
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, model.rgb.cols, model.rgb.rows, 0, GL_RGB, GL_UNSIGNED_BYTE, model.rgb.data);
  // Bilinear with repeat, as the ray tracer samples.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  glUseProgram(program);
  glUniform1i(glGetUniformLocation(program, "image"), 0);
  glUniform3fv(glGetUniformLocation(program, "tint"), 1, tint);
  glUniformMatrix4fv(glGetUniformLocation(program, "mvp"), 1, GL_FALSE, mvp.data());
  glViewport(0, 0, width, height);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);

  if (argc > 4) {
    nlohmann::json drawn = {{"model", std::filesystem::absolute(model_file).string()},
                            {"projection", std::vector<double>(projection.data(), projection.data() + 16)},
                            {"tint", {tint[0], tint[1], tint[2]}},
                            {"instances", nlohmann::json::array()}};
    for (int i = 0; i < 2; ++i) {
      const Eigen::Matrix4d m = (view_from_model * Eigen::Translation3d(offsets[3 * i], offsets[3 * i + 1], offsets[3 * i + 2])).matrix();
      drawn["instances"].push_back(std::vector<double>(m.data(), m.data() + 16));  // eye_from_model, column-major
    }
    std::ofstream(argv[4]) << drawn.dump(1) << "\n";
  }
  const auto start = std::chrono::steady_clock::now();
  for (int frame = 0; frame < frames; ++frame) {
    glClearColor(0.1f, 0.1f, 0.15f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    draw(GL_TRIANGLES, static_cast<GLsizei>(model.indices.size()), GL_UNSIGNED_INT, nullptr, 2);
    window.Swap();
  }
  glFinish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("gl_core_model_app: %d frames of %zu triangles × 2 in %.3f s (%.1f frames/s)\n", frames, model.indices.size() / 3, seconds,
              frames / seconds);
  return 0;
}
