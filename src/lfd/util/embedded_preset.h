#pragma once
// Files compiled into the binary (cmake/lfd_helpers.cmake lfd_embed_files writes the arrays),
// so that `lfd` finds them wherever it runs: the presets shipped as JSON, the viewer's page.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lfd/util/json.h"

namespace lfd {

struct EmbeddedFile {
  std::string_view name;  // a preset's file stem; a web asset's file name
  std::string_view text;
};
using EmbeddedPreset = EmbeddedFile;

// Names of the presets, sorted.
std::vector<std::string> PresetNames(std::span<const EmbeddedPreset> presets);
// The parsed preset `name`; InputError naming it and listing the known ones (`kind` is e.g.
// "display") when there is none.
JsonValue ParsePreset(std::span<const EmbeddedPreset> presets, const std::string& name,
                      std::string_view kind);

}  // namespace lfd
