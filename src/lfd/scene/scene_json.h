#pragma once
// Scene files (docs/formats.md, "Scene JSON"): model files placed in the world with a region
// of interest, lighting and background; and `lfd scene info`.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "lfd/scene/scene.h"
#include "lfd/util/json.h"

namespace lfd {

// Model paths in the JSON are relative to `base_folder`.
Scene SceneFromJson(const JsonValue& json, const std::filesystem::path& base_folder);
Scene LoadSceneFile(const std::filesystem::path& file);
// A built-in scene name, a scene JSON file, or a single model file (.gltf/.glb/.obj).
Scene LoadScene(const std::string& name_or_file);

// The defaults for a scene of one or more models: ROI = the models' bounds, viewpoint in
// front of it at 1.5× its largest extent.
void FitRegionOfInterest(Scene& scene);

nlohmann::json SceneSummaryJson(const Scene& scene);
std::string SceneSummaryText(const Scene& scene);

}  // namespace lfd
