#pragma once
// Loading models into a scene: glTF 2.0 (.gltf/.glb, through tinygltf: triangle primitives,
// base-colour textures and factors, node transforms) and OBJ with MTL (through tinyobjloader:
// diffuse colour and map_Kd textures).

#include <filesystem>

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

}  // namespace lfd
