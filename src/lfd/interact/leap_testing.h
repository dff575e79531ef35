#pragma once
// Where the interact tests find ../shared/data/leap (LFD_SHARED_DATA overrides the build's path).

#include <cstdlib>
#include <filesystem>

namespace lfd {

inline std::filesystem::path LeapData() {
  const char* env = std::getenv("LFD_SHARED_DATA");
  return std::filesystem::path(env ? env : LFD_SHARED_DATA) / "leap";
}

}  // namespace lfd
