#include "lfd/util/embedded_preset.h"

#include <algorithm>

#include "lfd/util/error.h"

namespace lfd {

std::vector<std::string> PresetNames(std::span<const EmbeddedPreset> presets) {
  std::vector<std::string> names;
  for (const auto& p : presets) names.emplace_back(p.name);
  std::sort(names.begin(), names.end());
  return names;
}

JsonValue ParsePreset(std::span<const EmbeddedPreset> presets, const std::string& name,
                      std::string_view kind) {
  for (const auto& p : presets) {
    if (p.name == name) return JsonValue::Parse(p.text, "preset " + name);
  }
  std::string known;
  for (const auto& n : PresetNames(presets)) known += (known.empty() ? "" : ", ") + n;
  ThrowInputError("unknown {} preset \"{}\" (expected a {} JSON file or one of: {})", kind, name,
                  kind, known);
}

}  // namespace lfd
