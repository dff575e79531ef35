#pragma once
// Rig files (docs/formats.md, "Rig JSON") and the shipped rig presets.

#include <filesystem>
#include <string>
#include <vector>

#include "lfd/capture/rig.h"
#include "lfd/util/json.h"

namespace lfd {

Rig RigFromJson(const JsonValue& json);
nlohmann::json RigToJson(const Rig& rig);
Rig LoadRigFile(const std::filesystem::path& file);
void WriteRigFile(const Rig& rig, const std::filesystem::path& file);

std::vector<std::string> RigPresetNames();
Rig LoadRigPreset(const std::string& name);
// A preset name, or else a path to a rig JSON file.
Rig LoadRig(const std::string& name_or_file);

}  // namespace lfd
