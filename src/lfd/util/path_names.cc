#include "lfd/util/path_names.h"

#include <unordered_map>

#include "lfd/util/error.h"

namespace lfd {

std::string UnsafePathNameReason(std::string_view name) {
  if (name.empty()) return "it is empty";
  if (name == "." || name == "..") return "\".\" and \"..\" name folders, not files";
  if (name.size() > 200) return "it is longer than 200 characters";
  for (const char c : name) {
    if (c == '/' || c == '\\') return "it holds a path separator";
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return "it holds a control character";
  }
  return "";
}

void RequireSafePathName(std::string_view name, std::string_view what) {
  const std::string reason = UnsafePathNameReason(name);
  if (!reason.empty()) {
    // The name is quoted with its control characters escaped, so the message stays one line.
    std::string shown;
    for (const char c : name.substr(0, 80)) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        shown += fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
      } else {
        shown += c;
      }
    }
    ThrowInputError("{}: \"{}\" cannot name a file: {} (expected a plain name such as \"cam003\")", what, shown,
                    reason);
  }
}

void RequireUniqueSafePathNames(const std::vector<std::string>& names, std::string_view what) {
  std::unordered_map<std::string_view, size_t> seen;
  for (size_t i = 0; i < names.size(); ++i) {
    RequireSafePathName(names[i], fmt::format("{}[{}]", what, i));
    const auto [it, inserted] = seen.emplace(names[i], i);
    if (!inserted) {
      ThrowInputError("{}[{}]: name \"{}\" is also the name of entry {}; names must be unique", what, i, names[i],
                      it->second);
    }
  }
}

}  // namespace lfd
