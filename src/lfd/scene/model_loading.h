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

// Appends the model's meshes (and textures) to `scene` with world_from_object =
// `world_from_model` · (node transform), all with object id `object_id`. Throws InputError
// naming the file on a missing file, a broken or unsupported model, or a model without
// triangles. A texture an OBJ material names but that cannot be found is a warning: that
// material falls back to its diffuse colour.
void LoadModel(const std::filesystem::path& file, const Eigen::Affine3d& world_from_model,
               int object_id, Scene& scene);

bool IsModelFile(const std::filesystem::path& file);  // .gltf, .glb or .obj

// The same from memory (what LoadModel does after reading the file; the fuzz targets call
// these): a glTF JSON or GLB, external URIs resolved in `base_folder`; an OBJ whose `mtllib`
// statements all read `mtl_text`, textures in `base_folder`. `source` names the input in
// errors. Identity transform, object id 0.
void LoadGltfFromMemory(std::string_view bytes, bool binary, const std::filesystem::path& base_folder,
                        const std::string& source, Scene& scene);
void LoadObjFromText(const std::string& obj_text, const std::string& mtl_text, const std::filesystem::path& base_folder,
                     const std::string& source, Scene& scene);

}  // namespace lfd
