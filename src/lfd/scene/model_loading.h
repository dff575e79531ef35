#pragma once
// Loading models into a scene: glTF 2.0 (.gltf/.glb, through tinygltf: triangle primitives,
// base-colour textures and factors, node transforms) and OBJ with MTL (through tinyobjloader:
// diffuse colour and map_Kd textures).

#include <filesystem>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "lfd/scene/scene.h"

namespace lfd {

// What a model may hold (docs/formats.md, "Scenes"): a model file and each glTF buffer at most
// kModelFileBound bytes, each image kImageFileBound (file_io.h); every file a model names
// (glTF buffer and image URIs, OBJ mtllib and map_Kd) inside the model's folder, after URL
// decoding and symbolic links; a glTF node hierarchy at most kMaxGltfNodeDepth levels deep
// (a root is level 1); vertex coordinates (OBJ v, vt, vn; glTF POSITION) finite and within
// ±kMaxModelCoordinate, in the model's units (far beyond any model, far below float's limits).
inline constexpr int kMaxGltfNodeDepth = 64;
inline constexpr double kMaxModelCoordinate = 1e9;

// Appends the model's meshes (and textures) to `scene` with world_from_object =
// `world_from_model` · (node transform), all with object id `object_id`. Throws InputError
// naming the file on a missing file, a broken or unsupported model, a model that breaks the
// bounds above, or a model without triangles. A texture an OBJ material names but that cannot
// be found or decoded is a warning: that material falls back to its diffuse colour.
void LoadModel(const std::filesystem::path& file, const Eigen::Affine3d& world_from_model,
               int object_id, Scene& scene);

bool IsModelFile(const std::filesystem::path& file);  // .gltf, .glb or .obj

// The same from memory (what LoadModel does after reading the file; the fuzz targets call
// these): a glTF JSON or GLB, external URIs resolved in `base_folder` (and refused outside it);
// an OBJ whose `mtllib` statements all read `mtl_text` (their names still checked), textures in
// `base_folder`. `source` names the input in
// errors. Identity transform, object id 0.
void LoadGltfFromMemory(std::string_view bytes, bool binary, const std::filesystem::path& base_folder,
                        const std::string& source, Scene& scene);
void LoadObjFromText(const std::string& obj_text, const std::string& mtl_text, const std::filesystem::path& base_folder,
                     const std::string& source, Scene& scene);

}  // namespace lfd
