#pragma once
// Presets shipped as JSON files and compiled into the binary (cmake/lfd_helpers.cmake writes
// the arrays), so that `lfd` finds them wherever it runs.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lfd/util/json.h"

namespace lfd {

struct EmbeddedPreset {
  std::string_view name;
  std::string_view json;
};

// Names of the presets, sorted.
std::vector<std::string> PresetNames(std::span<const EmbeddedPreset> presets);
// The parsed preset `name`; InputError naming it and listing the known ones (`kind` is e.g.
// "display") when there is none.
JsonValue ParsePreset(std::span<const EmbeddedPreset> presets, const std::string& name,
                      std::string_view kind);

}  // namespace lfd
