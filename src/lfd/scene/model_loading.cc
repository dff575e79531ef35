#include "lfd/scene/model_loading.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/image_io.h"
#include "lfd/util/log.h"

namespace lfd {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

Texture TextureFromMat(const std::string& name, const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Texture t;
  t.name = name;
  t.width = rgb.cols;
  t.height = rgb.rows;
  t.rgb.assign(rgb.datastart, rgb.dataend);
  return t;
}

constexpr std::string_view kModelFolder = "the model's folder";

// tinygltf image callback: decode with lfd's DecodeImage instead of stb_image, so that a glTF
// image gets the same format and declared-size checks as any image file (image_io.h).
bool DecodeGltfImage(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                     const unsigned char* bytes, int size, void* user_data) {
  const std::string& what = *static_cast<const std::string*>(user_data);
  cv::Mat decoded;
  try {
    decoded = DecodeImage(std::string_view(reinterpret_cast<const char*>(bytes), static_cast<size_t>(size)),
                          fmt::format("{}: images[{}]", what, index), cv::IMREAD_COLOR);
  } catch (const InputError& e) {
    if (err) *err += std::string(e.what()) + "; ";
    return false;
  }
  cv::Mat rgb;
  cv::cvtColor(decoded, rgb, cv::COLOR_BGR2RGB);
  image->width = rgb.cols;
  image->height = rgb.rows;
  image->component = 3;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.assign(rgb.datastart, rgb.dataend);
  return true;
}

// Every file tinygltf opens goes through these callbacks (TinyGLTF::SetFsCallbacks): it must lie
// inside the model's folder and be a regular file within kModelFileBound or kImageFileBound.
// tinygltf looks a URI up in the model's folder and then in the working directory, and turns any
// failure into "File not found"; so a refusal is kept here and reported instead.
struct GltfFiles {
  std::filesystem::path folder;
  std::string first_error;  // the first refusal (lfd's message), reported instead of tinygltf's
};

bool GltfFileExists(const std::string& path, void* user_data) {
  const auto* files = static_cast<const GltfFiles*>(user_data);
  std::error_code ec;
  return LiesInsideFolder(files->folder, path) && std::filesystem::exists(path, ec);
}

// tinygltf's own expands `~` and environment variables (wordexp); a URI is a file name.
std::string GltfExpandFilePath(const std::string& path, void*) { return path; }

bool GltfReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user_data) {
  auto* files = static_cast<GltfFiles*>(user_data);
  try {
    if (!LiesInsideFolder(files->folder, path)) {
      ThrowInputError("{}: lies outside {} {}", path, kModelFolder, files->folder.string());
    }
    // A buffer or an image: the larger bound of the two (an image's pixels are bounded again
    // by its header when it is decoded).
    const std::string bytes = ReadTextFile(path, kImageFileBound);
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const InputError& e) {
    if (files->first_error.empty()) files->first_error = e.what();
    if (err) *err += e.what();
    return false;
  }
}

bool GltfWriteWholeFile(std::string* err, const std::string& path, const std::vector<unsigned char>&, void*) {
  if (err) *err += path + ": lfd writes no glTF files";
  return false;
}

// The glTF JSON: a .gltf's text, or a GLB's JSON chunk (empty when the GLB header is broken;
// tinygltf reports that).
std::string_view GltfJson(std::string_view bytes, bool binary) {
  if (!binary) return bytes;
  if (bytes.size() < 20 || bytes.substr(16, 4) != "JSON") return {};
  uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  if (length > bytes.size() - 20) return {};
  return bytes.substr(20, length);
}

// What tinygltf does not check, or reports misleadingly, checked on the JSON before it loads:
// every external buffer and image URI lies inside the model's folder (after URL decoding, as
// tinygltf decodes it), and every buffer's byteLength is within kModelFileBound (tinygltf
// would first allocate it, or blame the data URI). Anything else malformed is left to tinygltf.
void CheckGltfJson(std::string_view json_text, const std::filesystem::path& folder, const std::string& what) {
  const nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object()) return;
  auto check_uri = [&](const nlohmann::json& item, const std::string& field) {
    const auto uri = item.find("uri");
    if (uri == item.end() || !uri->is_string()) return;
    const std::string text = uri->get<std::string>();
    if (tinygltf::IsDataURI(text)) return;
    const std::string decoded = tinygltf::dlib::urldecode(text);
    ResolveInsideFolder(folder, decoded,
                        decoded == text ? fmt::format("{}: {}.uri", what, field)
                                        : fmt::format("{}: {}.uri (URL-decoded from \"{}\")", what, field, text),
                        kModelFolder);
  };
  if (const auto buffers = doc.find("buffers"); buffers != doc.end() && buffers->is_array()) {
    for (size_t i = 0; i < buffers->size(); ++i) {
      const nlohmann::json& b = (*buffers)[i];
      if (!b.is_object()) continue;
      const std::string field = fmt::format("buffers[{}]", i);
      if (const auto length = b.find("byteLength"); length != b.end() && length->is_number()) {
        const double v = length->get<double>();
        if (!(v >= 1.0 && v <= static_cast<double>(kModelFileBound.max_bytes) && v == std::floor(v))) {
          ThrowInputError("{}: {}.byteLength: {} bytes; expected an integer 1…{}, the most bytes one glTF buffer may have",
                          what, field, length->dump(), kModelFileBound.max_bytes);
        }
      }
      check_uri(b, field);
    }
  }
  if (const auto images = doc.find("images"); images != doc.end() && images->is_array()) {
    for (size_t i = 0; i < images->size(); ++i) {
      if ((*images)[i].is_object()) check_uri((*images)[i], fmt::format("images[{}]", i));
    }
  }
}

// Reads accessor element i, component c as a double (float and integer component types).
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, int index, const std::string& what) {
    if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
      ThrowInputError("{}: accessor {} does not exist", what, index);
    }
    a_ = &model.accessors[static_cast<size_t>(index)];
    if (a_->sparse.isSparse) ThrowInputError("{}: sparse accessors are not supported", what);
    if (a_->bufferView < 0 || a_->bufferView >= static_cast<int>(model.bufferViews.size())) {
      ThrowInputError("{}: accessor {} has no buffer view", what, index);
    }
    const auto& view = model.bufferViews[static_cast<size_t>(a_->bufferView)];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) {
      ThrowInputError("{}: buffer view {} has no buffer", what, a_->bufferView);
    }
    const auto& buffer = model.buffers[static_cast<size_t>(view.buffer)].data;
    // Get() reads these; tinygltf also knows 5130 (DOUBLE, not glTF 2.0) and gives others a size.
    switch (a_->componentType) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      case TINYGLTF_COMPONENT_TYPE_SHORT: case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: case TINYGLTF_COMPONENT_TYPE_FLOAT: break;
      default:
        ThrowInputError("{}: accessors[{}].componentType: {} is not supported; expected one of 5120 (BYTE), "
                        "5121 (UNSIGNED_BYTE), 5122 (SHORT), 5123 (UNSIGNED_SHORT), 5125 (UNSIGNED_INT), 5126 (FLOAT)",
                        what, index, a_->componentType);
    }
    components_ = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a_->type));
    component_size_ = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a_->componentType));
    if (components_ <= 0 || component_size_ <= 0) ThrowInputError("{}: accessor {} has an unknown type", what, index);
    stride_ = a_->ByteStride(view);
    if (stride_ <= 0) ThrowInputError("{}: accessor {} has an invalid stride", what, index);
    // The offsets and counts come from the file: add and multiply without wrapping around.
    const size_t element = static_cast<size_t>(components_) * static_cast<size_t>(component_size_);
    size_t begin = 0, span = 0, end = 0, view_end = 0;
    const bool wraps = __builtin_add_overflow(view.byteOffset, a_->byteOffset, &begin) ||
                       (a_->count > 0 && __builtin_mul_overflow(a_->count - 1, static_cast<size_t>(stride_), &span)) ||
                       __builtin_add_overflow(begin, span, &end) ||
                       (a_->count > 0 && __builtin_add_overflow(end, element, &end)) ||
                       __builtin_add_overflow(view.byteOffset, view.byteLength, &view_end);
    if (a_->count == 0) end = begin;
    if (wraps || end > buffer.size() || end > view_end) {
      ThrowInputError("{}: accessor {} reads past the end of its buffer", what, index);
    }
    data_ = buffer.data() + begin;
  }
  size_t count() const { return a_->count; }
  int components() const { return components_; }
  double Get(size_t i, int c) const {
    const unsigned char* p = data_ + i * static_cast<size_t>(stride_) + static_cast<size_t>(c) * component_size_;
    switch (a_->componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: { float v; std::memcpy(&v, p, 4); return v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return v; }
      case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p, 1); return v; }
      case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); return v; }
      default: return 0.0;
    }
  }
  bool normalized() const { return a_->normalized; }
  int component_type() const { return a_->componentType; }

 private:
  const tinygltf::Accessor* a_;
  const unsigned char* data_ = nullptr;
  int components_ = 0, component_size_ = 0, stride_ = 0;
};

Eigen::Affine3d NodeTransform(const tinygltf::Node& node) {
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.matrix.size() == 16) {
    Eigen::Matrix4d m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[static_cast<size_t>(c * 4 + r)];  // column-major
    t.matrix() = m;
    return t;
  }
  if (node.translation.size() == 3) t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4) {
    t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  }
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t;
}

void AddGltfPrimitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const std::string& name, const Eigen::Affine3d& world_from_object, int object_id,
                      const std::map<int, int>& texture_of_image, const std::string& what, Scene& scene) {
  if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
    spdlog::warn("{}: mesh \"{}\": skipping a primitive of mode {} (only triangles are rendered)", what, name, prim.mode);
    return;
  }
  const auto pos = prim.attributes.find("POSITION");
  if (pos == prim.attributes.end()) ThrowInputError("{}: mesh \"{}\" has a primitive without POSITION", what, name);
  const AccessorReader positions(model, pos->second, what);
  if (positions.components() != 3) ThrowInputError("{}: mesh \"{}\": POSITION must be VEC3", what, name);
  if (positions.count() > (1u << 28)) ThrowInputError("{}: mesh \"{}\": more than 2^28 positions", what, name);
  Mesh mesh;
  mesh.name = name;
  mesh.object_id = object_id;
  mesh.world_from_object = world_from_object;
  for (size_t i = 0; i < positions.count(); ++i) {
    const Eigen::Vector3d p(positions.Get(i, 0), positions.Get(i, 1), positions.Get(i, 2));
    if (!(p.allFinite() && p.cwiseAbs().maxCoeff() <= kMaxModelCoordinate)) {
      ThrowInputError("{}: mesh \"{}\": POSITION {} is ({}, {}, {}); expected finite coordinates within ±{:g}", what, name,
                      i, p.x(), p.y(), p.z(), kMaxModelCoordinate);
    }
    mesh.positions.push_back(p.cast<float>());
  }
  if (prim.indices >= 0) {
    const AccessorReader indices(model, prim.indices, what);
    if (indices.count() % 3 != 0) ThrowInputError("{}: mesh \"{}\": index count is not a multiple of 3", what, name);
    const double last_vertex = static_cast<double>(positions.count()) - 1.0;
    auto vertex = [&](size_t i) {
      const double v = indices.Get(i, 0);
      if (!(v >= 0.0 && v <= last_vertex)) {
        ThrowInputError("{}: mesh \"{}\": index {} is {}, expected a vertex within 0…{}", what, name, i, v, last_vertex);
      }
      return static_cast<int>(v);
    };
    for (size_t i = 0; i + 2 < indices.count(); i += 3) mesh.triangles.emplace_back(vertex(i), vertex(i + 1), vertex(i + 2));
  } else {
    for (int i = 0; i + 2 < static_cast<int>(positions.count()); i += 3) mesh.triangles.emplace_back(i, i + 1, i + 2);
  }
  if (prim.material >= 0 && prim.material < static_cast<int>(model.materials.size())) {
    const auto& pbr = model.materials[static_cast<size_t>(prim.material)].pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() >= 3) {
      mesh.colour = Eigen::Vector3f(static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
                                    static_cast<float>(pbr.baseColorFactor[2]));
    }
    const int tex = pbr.baseColorTexture.index;
    const auto uv = prim.attributes.find("TEXCOORD_" + std::to_string(pbr.baseColorTexture.texCoord));
    if (tex >= 0 && tex < static_cast<int>(model.textures.size()) && uv != prim.attributes.end()) {
      const auto found = texture_of_image.find(model.textures[static_cast<size_t>(tex)].source);
      if (found != texture_of_image.end()) {
        const AccessorReader uvs(model, uv->second, what);
        if (uvs.components() != 2 || uvs.count() != positions.count()) {
          ThrowInputError("{}: mesh \"{}\": TEXCOORD must be VEC2, one per position", what, name);
        }
        const double scale = !uvs.normalized() ? 1.0
                             : uvs.component_type() == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ? 1.0 / 255.0
                                                                                            : 1.0 / 65535.0;
        for (size_t i = 0; i < uvs.count(); ++i) {
          mesh.uvs.emplace_back(static_cast<float>(scale * uvs.Get(i, 0)), static_cast<float>(scale * uvs.Get(i, 1)));
        }
        mesh.texture = found->second;
      }
    }
  }
  if (!mesh.triangles.empty()) scene.meshes.push_back(std::move(mesh));
}

void LoadGltf(std::string_view bytes, bool binary, const std::filesystem::path& base_folder, const std::string& what,
              const Eigen::Affine3d& world_from_model, int object_id, Scene& scene) {
  LFD_REQUIRE(bytes.size() <= kModelFileBound.max_bytes, "{}: {} bytes, more than the {} bytes {} may have", what,
              bytes.size(), kModelFileBound.max_bytes, kModelFileBound.kind);
  std::string_view json_text = GltfJson(bytes, binary);
  // As for every JSON input (json.h): nlohmann, inside tinygltf too, ends the text at a NUL byte,
  // so a document followed by "\0garbage" would pass. A GLB's JSON chunk may end in padding
  // (spaces by the spec, NULs from some writers); a NUL anywhere else is refused.
  if (binary) json_text = json_text.substr(0, json_text.find_last_not_of(std::string_view(" \0", 2)) + 1);
  if (const size_t nul = json_text.find('\0'); nul != std::string_view::npos) {
    ThrowInputError("{}: byte {} of the glTF JSON is a NUL byte; expected JSON text and nothing after it", what, nul);
  }
  CheckGltfJson(json_text, base_folder, what);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(DecodeGltfImage, const_cast<std::string*>(&what));
  GltfFiles files{base_folder.empty() ? std::filesystem::path(".") : base_folder, ""};
  loader.SetFsCallbacks({GltfFileExists, GltfExpandFilePath, GltfReadWholeFile, GltfWriteWholeFile, &files});
  std::string err, warn;
  bool ok = false;
  try {
    const auto length = static_cast<unsigned int>(bytes.size());
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                              length, base_folder.string())
                : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), length, base_folder.string());
  } catch (const std::exception& e) {
    err += e.what();
  }
  // A file refused by the callbacks is an error even where tinygltf would only warn (an image).
  if (!files.first_error.empty()) ThrowInputError("{}: {}", what, files.first_error);
  if (!warn.empty()) spdlog::warn("{}: {}", what, warn);
  if (!ok) ThrowInputError("{}: not a readable glTF 2.0 file: {}", what, err.empty() ? "unknown error" : err);
  std::map<int, int> texture_of_image;
  for (size_t i = 0; i < model.images.size(); ++i) {
    const auto& image = model.images[i];
    if (image.image.empty() || image.component != 3) continue;
    Texture t;
    t.name = image.uri.empty() ? image.name : image.uri;
    t.width = image.width;
    t.height = image.height;
    t.rgb = image.image;
    scene.textures.push_back(std::move(t));
    texture_of_image[static_cast<int>(i)] = static_cast<int>(scene.textures.size()) - 1;
  }
  const size_t before = scene.meshes.size();
  // glTF nodes form disjoint trees: each node is reached once, which also bounds the work (a
  // node graph with shared children could otherwise ask for 2^depth visits).
  std::vector<char> reached(model.nodes.size(), 0);
  std::function<void(int, const Eigen::Affine3d&, int, const std::string&)> visit =
      [&](int node_index, const Eigen::Affine3d& parent, int level, const std::string& field) {
        if (node_index < 0 || node_index >= static_cast<int>(model.nodes.size())) {
          ThrowInputError("{}: {}: node {} does not exist (the file has {} nodes)", what, field, node_index,
                          model.nodes.size());
        }
        if (level > kMaxGltfNodeDepth) {
          ThrowInputError("{}: nodes[{}]: the node hierarchy is deeper than {} levels, the most lfd reads", what,
                          node_index, kMaxGltfNodeDepth);
        }
        if (reached[static_cast<size_t>(node_index)]) {
          ThrowInputError("{}: nodes[{}] is reached twice (from {}); glTF nodes form trees: one parent each, no cycles",
                          what, node_index, field);
        }
        reached[static_cast<size_t>(node_index)] = 1;
        const auto& node = model.nodes[static_cast<size_t>(node_index)];
        const Eigen::Affine3d transform = parent * NodeTransform(node);
        if (!transform.matrix().allFinite()) ThrowInputError("{}: nodes[{}] has a non-finite transform", what, node_index);
        if (node.mesh >= 0) {
          if (node.mesh >= static_cast<int>(model.meshes.size())) {
            ThrowInputError("{}: nodes[{}].mesh: mesh {} does not exist", what, node_index, node.mesh);
          }
          const auto& mesh = model.meshes[static_cast<size_t>(node.mesh)];
          for (const auto& prim : mesh.primitives) {
            AddGltfPrimitive(model, prim, mesh.name.empty() ? "mesh" + std::to_string(node.mesh) : mesh.name, transform,
                             object_id, texture_of_image, what, scene);
          }
        }
        for (size_t c = 0; c < node.children.size(); ++c) {
          visit(node.children[c], transform, level + 1, fmt::format("nodes[{}].children[{}]", node_index, c));
        }
      };
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (s >= static_cast<int>(model.scenes.size())) {
      ThrowInputError("{}: \"scene\": {} does not exist (the file has {} scenes)", what, s, model.scenes.size());
    }
    const auto& roots = model.scenes[static_cast<size_t>(s)].nodes;
    for (size_t r = 0; r < roots.size(); ++r) visit(roots[r], world_from_model, 1, fmt::format("scenes[{}].nodes[{}]", s, r));
  } else {
    // No scene: every node that is no other node's child is a root.
    std::vector<char> is_child(model.nodes.size(), 0);
    for (const auto& node : model.nodes) {
      for (int child : node.children) {
        if (child >= 0 && child < static_cast<int>(model.nodes.size())) is_child[static_cast<size_t>(child)] = 1;
      }
    }
    for (size_t n = 0; n < model.nodes.size(); ++n) {
      if (!is_child[n]) visit(static_cast<int>(n), world_from_model, 1, fmt::format("nodes[{}]", n));
    }
  }
  if (scene.meshes.size() == before) ThrowInputError("{}: the model has no triangle meshes", what);
}

// Calls f(line number, line) for each line of an OBJ or MTL text, split as tinyobjloader splits
// it (at \n, \r\n or \r), without its leading spaces and tabs.
template <typename F>
void ForEachLine(std::string_view text, F&& f) {
  size_t line = 0;
  for (size_t begin = 0; begin < text.size();) {
    size_t end = text.find_first_of("\r\n", begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view content = text.substr(begin, end - begin);
    const size_t first = content.find_first_not_of(" \t");
    f(++line, first == std::string_view::npos ? std::string_view() : content.substr(first));
    begin = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
  }
}

std::vector<std::string_view> SplitSpaces(std::string_view s) {
  std::vector<std::string_view> out;
  for (size_t i = 0; i < s.size();) {
    const size_t begin = s.find_first_not_of(" \t", i);
    if (begin == std::string_view::npos) break;
    size_t end = s.find_first_of(" \t", begin);
    if (end == std::string_view::npos) end = s.size();
    out.push_back(s.substr(begin, end - begin));
    i = end;
  }
  return out;
}

// A statement keyword: the line up to its first space or tab, empty when there is none (as in
// tinyobjloader, a keyword counts only when white space follows it).
std::string_view Keyword(std::string_view line) {
  const size_t space = line.find_first_of(" \t");
  return space == std::string_view::npos ? std::string_view() : line.substr(0, space);
}

// An OBJ number, strictly: [sign] digits [. digits] [e [sign] digits], finite and within
// ±kMaxModelCoordinate. tinyobjloader reads "nan", "inf" or "1,5" as 0 without a word.
bool ObjNumber(std::string_view token, double* value) {
  size_t i = 0, digits = 0;
  if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
  while (i < token.size() && std::isdigit(static_cast<unsigned char>(token[i]))) ++i, ++digits;
  if (i < token.size() && token[i] == '.') {
    ++i;
    while (i < token.size() && std::isdigit(static_cast<unsigned char>(token[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < token.size() && (token[i] == 'e' || token[i] == 'E')) {
    ++i;
    if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
    size_t exponent_digits = 0;
    while (i < token.size() && std::isdigit(static_cast<unsigned char>(token[i]))) ++i, ++exponent_digits;
    if (exponent_digits == 0) return false;
  }
  if (i != token.size()) return false;
  const std::string copy(token);
  *value = std::strtod(copy.c_str(), nullptr);
  return std::isfinite(*value) && std::abs(*value) <= kMaxModelCoordinate;
}

// The mtllib file names of a line, split as tinyobjloader splits them (at spaces, `\` escaping).
std::vector<std::string> MtllibNames(std::string_view line) {
  std::vector<std::string> names;
  std::string name;
  bool escaping = false;
  for (const char c : line.substr(std::min<size_t>(7, line.size()))) {
    if (!escaping && c == '\\') {
      escaping = true;
      continue;
    }
    if (!escaping && c == ' ') {
      if (!name.empty()) names.push_back(name);
      name.clear();
      continue;
    }
    escaping = false;
    name += c;
  }
  if (!name.empty()) names.push_back(name);
  return names;
}

// What tinyobjloader does not check, checked on the text first, each error naming the file and
// line (docs/formats.md, "Scenes"): the text holds no NUL byte (tinyobjloader would end the line
// there); every v, vt and vn coordinate is a finite number within ±kMaxModelCoordinate (it reads
// "nan" as 0); every index of a face, line or point is an integer naming an existing vertex,
// texture coordinate or normal (it reads an index past the int range as −1, the last vertex);
// every mtllib file lies inside the model's folder.
void CheckObjText(std::string_view text, const std::string& source, const std::filesystem::path& folder) {
  if (const size_t nul = text.find('\0'); nul != std::string_view::npos) {
    const size_t line = 1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n'));
    ThrowInputError("{}:{}: a NUL byte; an OBJ file is text", source, line);
  }
  int64_t total_v = 0, total_vt = 0, total_vn = 0;
  ForEachLine(text, [&](size_t, std::string_view line) {
    const std::string_view k = Keyword(line);
    total_v += k == "v";
    total_vt += k == "vt";
    total_vn += k == "vn";
  });
  int64_t v = 0, vt = 0, vn = 0;  // defined so far (negative indices count back from there)
  ForEachLine(text, [&](size_t number, std::string_view line) {
    const std::string_view k = Keyword(line);
    if (k.empty()) return;
    const std::vector<std::string_view> args = SplitSpaces(line.substr(k.size()));
    auto numbers = [&](size_t least, size_t most, const char* what) {
      if (args.size() < least || args.size() > most) {
        ThrowInputError("{}:{}: {}: {} numbers; expected {}…{} ({})", source, number, k, args.size(), least, most, what);
      }
      for (std::string_view a : args) {
        double value = 0.0;
        if (!ObjNumber(a, &value)) {
          ThrowInputError("{}:{}: {}: \"{}\": expected a finite number within ±{:g}", source, number, k, a,
                          kMaxModelCoordinate);
        }
      }
    };
    if (k == "v") {
      numbers(3, 7, "x y z, then an optional w or r g b");
      ++v;
    } else if (k == "vt") {
      numbers(1, 3, "u [v [w]]");
      ++vt;
    } else if (k == "vn") {
      numbers(3, 3, "x y z");
      ++vn;
    } else if (k == "f" || k == "l" || k == "p") {
      if (k == "f" && args.size() < 3) {
        ThrowInputError("{}:{}: f: {} corners; expected at least 3", source, number, args.size());
      }
      for (std::string_view corner : args) {
        // v, v/vt, v//vn or v/vt/vn
        std::vector<std::string_view> parts;
        for (size_t i = 0;;) {
          const size_t slash = corner.find('/', i);
          parts.push_back(corner.substr(i, slash == std::string_view::npos ? std::string_view::npos : slash - i));
          if (slash == std::string_view::npos) break;
          i = slash + 1;
        }
        if (parts.size() > 3 || (parts.size() == 2 && parts[1].empty())) {
          ThrowInputError("{}:{}: {}: corner \"{}\": expected v, v/vt, v//vn or v/vt/vn", source, number, k, corner);
        }
        const char* pools[3] = {"vertex", "texture coordinate", "normal"};
        const char* plurals[3] = {"vertices", "texture coordinates", "normals"};
        const int64_t totals[3] = {total_v, total_vt, total_vn};
        const int64_t so_far[3] = {v, vt, vn};
        for (size_t p = 0; p < parts.size(); ++p) {
          if (p == 1 && parts[p].empty() && parts.size() == 3) continue;  // v//vn
          const std::string_view t = parts[p];
          const bool negative = !t.empty() && t[0] == '-';
          const std::string_view digits = t.substr(negative ? 1 : 0);
          const bool integer = !digits.empty() && digits.size() <= 18 &&
                               std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
          const int64_t magnitude = integer ? std::strtoll(std::string(digits).c_str(), nullptr, 10) : 0;
          const int64_t most = negative ? so_far[p] : totals[p];
          if (!integer || magnitude < 1 || magnitude > most) {
            ThrowInputError("{}:{}: {}: {} index \"{}\" out of range; expected 1…{} (the file has {} {}) or −1…−{} "
                            "(counting back from this line)",
                            source, number, k, pools[p], t, totals[p], totals[p], plurals[p], so_far[p]);
          }
        }
      }
    } else if (k == "mtllib") {
      for (const std::string& name : MtllibNames(line)) {
        ResolveInsideFolder(folder, name, fmt::format("{}:{}: mtllib", source, number), kModelFolder);
      }
    }
  });
}

// tinyobjloader's material reader for mtllib: each file resolved inside the model's folder and
// read within kModelFileBound (tinyobjloader's own opens any path, unbounded). `fixed_text`,
// when given, is what every mtllib reads (LoadObjFromText). Remembers which file each material
// came from, for errors about its textures.
class FolderMaterialReader : public tinyobj::MaterialReader {
 public:
  FolderMaterialReader(std::filesystem::path folder, std::string obj_source, const std::string* fixed_text)
      : folder_(std::move(folder)), obj_source_(std::move(obj_source)), fixed_text_(fixed_text) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* material_map, std::string* warn, std::string* err) override {
    std::string text, source;
    if (fixed_text_) {
      if (fixed_read_) return true;  // as tinyobjloader's stream reader: the text is read once
      fixed_read_ = true;
      text = *fixed_text_;
      source = name;
    } else {
      const std::filesystem::path file =
          ResolveInsideFolder(folder_, name, fmt::format("{}: mtllib", obj_source_), kModelFolder);
      std::error_code ec;
      if (!std::filesystem::exists(file, ec)) {
        if (warn) *warn += fmt::format("material file {} not found\n", file.string());
        return false;
      }
      text = ReadTextFile(file, kModelFileBound);
      source = file.string();
    }
    std::istringstream stream(text);
    tinyobj::LoadMtl(material_map, materials, &stream, warn, err);
    material_sources.resize(materials->size(), source);
    return true;
  }

  std::vector<std::string> material_sources;  // the MTL file of each material

 private:
  std::filesystem::path folder_;
  std::string obj_source_;
  const std::string* fixed_text_;
  bool fixed_read_ = false;
};

struct ParsedObj {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::vector<std::string> material_sources;
};

ParsedObj ParseObj(const std::string& text, const std::string& source, const std::filesystem::path& folder,
                   const std::string* fixed_mtl_text) {
  CheckObjText(text, source, folder);
  ParsedObj obj;
  FolderMaterialReader reader(folder, source, fixed_mtl_text);
  std::istringstream stream(text);
  std::string warn, err;
  if (!tinyobj::LoadObj(&obj.attrib, &obj.shapes, &obj.materials, &warn, &err, &stream, &reader,
                        /*triangulate=*/true, /*default_vcols_fallback=*/false)) {
    ThrowInputError("{}: not a readable OBJ file: {}", source, err.empty() ? "unknown error" : err);
  }
  if (!warn.empty()) spdlog::debug("{}: {}", source, warn);
  obj.material_sources = std::move(reader.material_sources);
  obj.material_sources.resize(obj.materials.size(), source);
  return obj;
}

// `obj` was parsed from the OBJ named `file` (for errors and mesh names); textures are looked up
// beside it.
void AppendObj(const ParsedObj& obj, const std::filesystem::path& file, const Eigen::Affine3d& world_from_model,
               int object_id, Scene& scene) {
  const auto& attrib = obj.attrib;
  const auto& materials = obj.materials;
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : ".";
  // One texture per material (or none when its map_Kd cannot be found).
  std::vector<int> material_texture(materials.size(), -1);
  for (size_t i = 0; i < materials.size(); ++i) {
    std::string name = materials[i].diffuse_texname;
    if (name.empty()) continue;
    std::replace(name.begin(), name.end(), '\\', '/');
    const std::filesystem::path path = ResolveInsideFolder(
        folder, name, fmt::format("{}: material \"{}\": map_Kd", obj.material_sources[i], materials[i].name),
        kModelFolder);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      spdlog::warn("{}: material \"{}\": texture {} not found; using its diffuse colour", file.string(),
                   materials[i].name, path.string());
      continue;
    }
    // A special or oversized file is an error (ReadTextFile); one OpenCV cannot decode is a warning.
    const std::string bytes = ReadTextFile(path, kImageFileBound);
    cv::Mat image;
    try {
      image = DecodeImage(bytes, path.string(), cv::IMREAD_COLOR);
    } catch (const InputError& e) {
      spdlog::warn("{}: material \"{}\": {}; using its diffuse colour", file.string(), materials[i].name, e.what());
      continue;
    }
    scene.textures.push_back(TextureFromMat(name, image));
    material_texture[i] = static_cast<int>(scene.textures.size()) - 1;
  }
  const size_t before = scene.meshes.size();
  for (const auto& shape : obj.shapes) {
    // One mesh per material used by the shape; a vertex per face corner.
    std::map<int, Mesh> by_material;
    const auto& indices = shape.mesh.indices;
    size_t first_corner = 0;  // faces may have other corner counts than 3 (then skipped)
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); first_corner += shape.mesh.num_face_vertices[f], ++f) {
      if (shape.mesh.num_face_vertices[f] != 3 || first_corner + 3 > indices.size()) continue;
      const int material = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
      Mesh& mesh = by_material[material];
      const int base = static_cast<int>(mesh.positions.size());
      for (size_t k = 0; k < 3; ++k) {
        const tinyobj::index_t idx = indices[first_corner + k];
        // In size_t: an index read from the file times 3 may not fit an int.
        const size_t v = static_cast<size_t>(idx.vertex_index) * 3;
        if (idx.vertex_index < 0 || v + 2 >= attrib.vertices.size()) {
          ThrowInputError("{}: shape \"{}\": vertex index out of range", file.string(), shape.name);
        }
        mesh.positions.emplace_back(attrib.vertices[v], attrib.vertices[v + 1], attrib.vertices[v + 2]);
        const size_t t = static_cast<size_t>(idx.texcoord_index) * 2;
        if (idx.texcoord_index >= 0 && t + 1 < attrib.texcoords.size()) {
          // OBJ's v runs upwards; lfd's textures have v = 0 at the top row.
          mesh.uvs.emplace_back(attrib.texcoords[t], 1.0f - attrib.texcoords[t + 1]);
        } else {
          mesh.uvs.emplace_back(0.0f, 0.0f);
        }
      }
      mesh.triangles.emplace_back(base, base + 1, base + 2);
    }
    for (auto& [material, mesh] : by_material) {
      mesh.name = shape.name.empty() ? file.stem().string() : shape.name;
      mesh.object_id = object_id;
      mesh.world_from_object = world_from_model;
      if (material >= 0 && material < static_cast<int>(materials.size())) {
        const auto& m = materials[static_cast<size_t>(material)];
        mesh.colour = Eigen::Vector3f(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
        mesh.texture = material_texture[static_cast<size_t>(material)];
        if (mesh.texture >= 0) mesh.colour = Eigen::Vector3f::Ones();  // map_Kd carries the colour
      } else {
        mesh.colour = Eigen::Vector3f::Constant(0.8f);
      }
      scene.meshes.push_back(std::move(mesh));
    }
  }
  if (scene.meshes.size() == before) ThrowInputError("{}: the model has no triangles", file.string());
}

}  // namespace

bool IsModelFile(const std::filesystem::path& file) {
  const std::string ext = Lower(file.extension().string());
  return ext == ".gltf" || ext == ".glb" || ext == ".obj";
}

void LoadModel(const std::filesystem::path& file, const Eigen::Affine3d& world_from_model, int object_id,
               Scene& scene) {
  const std::string ext = Lower(file.extension().string());
  if (ext == ".gltf" || ext == ".glb") {
    // Read here, so a missing file gets lfd's clear error rather than tinygltf's.
    return LoadGltf(ReadTextFile(file, kModelFileBound), ext == ".glb", file.has_parent_path() ? file.parent_path() : ".",
                    file.string(), world_from_model, object_id, scene);
  }
  if (ext == ".obj") {
    const ParsedObj obj = ParseObj(ReadTextFile(file, kModelFileBound), file.string(),
                                   file.has_parent_path() ? file.parent_path() : ".", nullptr);
    return AppendObj(obj, file, world_from_model, object_id, scene);
  }
  ThrowInputError("{}: unsupported model format \"{}\" (expected .gltf, .glb or .obj)", file.string(), ext);
}

void LoadGltfFromMemory(std::string_view bytes, bool binary, const std::filesystem::path& base_folder,
                        const std::string& source, Scene& scene) {
  LoadGltf(bytes, binary, base_folder, source, Eigen::Affine3d::Identity(), 0, scene);
}

void LoadObjFromText(const std::string& obj_text, const std::string& mtl_text, const std::filesystem::path& base_folder,
                     const std::string& source, Scene& scene) {
  const ParsedObj obj = ParseObj(obj_text, source, base_folder, &mtl_text);
  AppendObj(obj, base_folder / std::filesystem::path(source).filename(), Eigen::Affine3d::Identity(), 0, scene);
}

}  // namespace lfd
