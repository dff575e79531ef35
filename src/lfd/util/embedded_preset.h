#pragma once

#include <string_view>

namespace lfd {

// A preset JSON file compiled into the binary (see cmake/lfd_helpers.cmake).
struct EmbeddedPreset {
  std::string_view name;
  std::string_view json;
};

}  // namespace lfd
