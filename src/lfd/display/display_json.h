#pragma once
// Display description files (docs/formats.md, "Display JSON") and the shipped presets.

#include <filesystem>
#include <string>
#include <vector>

#include "lfd/display/display.h"
#include "lfd/util/json.h"

namespace lfd {

Display DisplayFromJson(const JsonValue& json);
Display LoadDisplayFile(const std::filesystem::path& file);

// Names of the presets compiled into lfd (from presets/displays/*.json), sorted.
std::vector<std::string> DisplayPresetNames();
// Throws InputError listing the known presets when `name` is not one.
Display LoadDisplayPreset(const std::string& name);
// A preset name, or else a path to a display JSON file.
Display LoadDisplay(const std::string& name_or_file);
// The same display's JSON, unparsed into a Display (e.g. to hand to render nodes).
JsonValue LoadDisplayJson(const std::string& name_or_file);

}  // namespace lfd
