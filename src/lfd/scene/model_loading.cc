#include "lfd/scene/model_loading.h"

#include <algorithm>
#include <cstring>
#include <map>

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>
#include <tiny_obj_loader.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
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

// tinygltf image callback: decode with OpenCV instead of stb_image.
bool DecodeGltfImage(tinygltf::Image* image, const int, std::string* err, std::string*, int, int,
                     const unsigned char* bytes, int size, void*) {
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(cv::Mat(1, size, CV_8UC1, const_cast<unsigned char*>(bytes)), cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    decoded.release();
  }
  if (decoded.empty()) {
    if (err) *err += "cannot decode image \"" + image->uri + "\"; ";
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
    mesh.positions.emplace_back(positions.Get(i, 0), positions.Get(i, 1), positions.Get(i, 2));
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
  LFD_REQUIRE(bytes.size() < (1ull << 31), "{}: larger than 2 GB", what);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(DecodeGltfImage, nullptr);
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
  std::function<void(int, const Eigen::Affine3d&, int)> visit = [&](int node_index, const Eigen::Affine3d& parent, int depth) {
    if (node_index < 0 || node_index >= static_cast<int>(model.nodes.size()) || depth > 64) {
      ThrowInputError("{}: node {} does not exist (or the node graph has a cycle)", what, node_index);
    }
    const auto& node = model.nodes[static_cast<size_t>(node_index)];
    const Eigen::Affine3d transform = parent * NodeTransform(node);
    if (!transform.matrix().allFinite()) ThrowInputError("{}: node {} has a non-finite transform", what, node_index);
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model.meshes.size())) ThrowInputError("{}: mesh {} does not exist", what, node.mesh);
      const auto& mesh = model.meshes[static_cast<size_t>(node.mesh)];
      for (const auto& prim : mesh.primitives) {
        AddGltfPrimitive(model, prim, mesh.name.empty() ? "mesh" + std::to_string(node.mesh) : mesh.name, transform,
                         object_id, texture_of_image, what, scene);
      }
    }
    for (int child : node.children) visit(child, transform, depth + 1);
  };
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (s >= static_cast<int>(model.scenes.size())) {
      ThrowInputError("{}: \"scene\": {} does not exist (the file has {} scenes)", what, s, model.scenes.size());
    }
    for (int n : model.scenes[static_cast<size_t>(s)].nodes) visit(n, world_from_model, 0);
  } else {
    for (size_t n = 0; n < model.nodes.size(); ++n) visit(static_cast<int>(n), world_from_model, 0);
  }
  if (scene.meshes.size() == before) ThrowInputError("{}: the model has no triangle meshes", what);
}

// `reader` has parsed the OBJ named `file` (for errors); textures are looked up beside it.
void AppendObj(const tinyobj::ObjReader& reader, const std::filesystem::path& file,
               const Eigen::Affine3d& world_from_model, int object_id, Scene& scene) {
  if (!reader.Warning().empty()) spdlog::debug("{}: {}", file.string(), reader.Warning());
  const auto& attrib = reader.GetAttrib();
  const auto& materials = reader.GetMaterials();
  // One texture per material (or none when its map_Kd cannot be found).
  std::vector<int> material_texture(materials.size(), -1);
  for (size_t i = 0; i < materials.size(); ++i) {
    std::string name = materials[i].diffuse_texname;
    if (name.empty()) continue;
    std::replace(name.begin(), name.end(), '\\', '/');
    const std::filesystem::path path = file.parent_path() / name;
    cv::Mat image;
    try {
      image = cv::imread(path.string(), cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      spdlog::warn("{}: texture {}: OpenCV: {}", file.string(), path.string(), e.err);
    }
    if (image.empty()) {
      spdlog::warn("{}: material \"{}\": texture {} not found or unreadable; using its diffuse colour",
                   file.string(), materials[i].name, path.string());
      continue;
    }
    scene.textures.push_back(TextureFromMat(name, image));
    material_texture[i] = static_cast<int>(scene.textures.size()) - 1;
  }
  const size_t before = scene.meshes.size();
  for (const auto& shape : reader.GetShapes()) {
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
    return LoadGltf(ReadTextFile(file), ext == ".glb", file.parent_path(), file.string(), world_from_model, object_id,
                    scene);
  }
  if (ext == ".obj") {
    ReadTextFile(file);
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.mtl_search_path = file.parent_path().string();
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(file.string(), config)) {
      ThrowInputError("{}: not a readable OBJ file: {}", file.string(), reader.Error());
    }
    return AppendObj(reader, file, world_from_model, object_id, scene);
  }
  ThrowInputError("{}: unsupported model format \"{}\" (expected .gltf, .glb or .obj)", file.string(), ext);
}

void LoadGltfFromMemory(std::string_view bytes, bool binary, const std::filesystem::path& base_folder,
                        const std::string& source, Scene& scene) {
  LoadGltf(bytes, binary, base_folder, source, Eigen::Affine3d::Identity(), 0, scene);
}

void LoadObjFromText(const std::string& obj_text, const std::string& mtl_text, const std::filesystem::path& base_folder,
                     const std::string& source, Scene& scene) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(obj_text, mtl_text, config)) {
    ThrowInputError("{}: not a readable OBJ file: {}", source, reader.Error());
  }
  AppendObj(reader, base_folder / std::filesystem::path(source).filename(), Eigen::Affine3d::Identity(), 0, scene);
}

}  // namespace lfd
