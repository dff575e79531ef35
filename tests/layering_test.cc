// docs/architecture.md's layer order, checked: no library source (tests excepted — they may use
// higher layers for ground truth) includes a subsystem above its own.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace {

namespace fs = std::filesystem;

// What each subsystem may include (besides itself): everything below it, per
// docs/architecture.md. util → geometry → display, capture → scene, lightfield → retarget →
// emulate, transmit → cluster → cli; interact (hands) on emulate and what is below it.
const std::map<std::string, std::set<std::string>> kMayInclude = {
    {"util", {}},
    {"geometry", {"util"}},
    {"display", {"geometry", "util"}},
    {"capture", {"geometry", "util"}},
    {"calibrate", {"display", "capture", "geometry", "util"}},
    {"scene", {"display", "capture", "geometry", "util"}},
    {"lightfield", {"display", "capture", "geometry", "util"}},
    {"retarget", {"lightfield", "display", "capture", "geometry", "util"}},
    {"emulate", {"retarget", "scene", "lightfield", "display", "capture", "geometry", "util"}},
    {"transmit", {"lightfield", "display", "capture", "geometry", "util"}},
    {"cluster", {"retarget", "transmit", "lightfield", "display", "capture", "geometry", "util"}},
    {"interact", {"emulate", "retarget", "scene", "lightfield", "display", "capture", "geometry", "util"}},
    {"gl", {"scene", "display", "capture", "geometry", "util"}},
    {"serve", {"emulate", "retarget", "transmit", "scene", "lightfield", "display", "capture", "geometry", "util"}},
    {"cli", {"serve", "calibrate", "gl", "interact", "cluster", "emulate", "retarget", "transmit", "scene", "lightfield", "display", "capture", "geometry", "util"}},
};

TEST(Layering, NoLibraryIncludesALayerAboveItsOwn) {
  const fs::path src = fs::path(LFD_SOURCE_DIR) / "src" / "lfd";
  const std::regex include(R"re(#include "lfd/([a-z_]+)/)re");
  int checked = 0;
  for (const auto& dir : fs::directory_iterator(src)) {
    const std::string subsystem = dir.path().filename().string();
    const auto allowed = kMayInclude.find(subsystem);
    ASSERT_NE(allowed, kMayInclude.end()) << "subsystem " << subsystem << " is not in docs/architecture.md's order";
    for (const auto& file : fs::directory_iterator(dir.path())) {
      const std::string name = file.path().filename().string();
      if (name.find("_test.") != std::string::npos) continue;
      std::ifstream in(file.path());
      for (std::string line; std::getline(in, line);) {
        std::smatch m;
        if (!std::regex_search(line, m, include) || m[1] == subsystem) continue;
        ++checked;
        EXPECT_TRUE(allowed->second.count(m[1])) << file.path().lexically_relative(src) << " includes lfd/" << m[1]
                                                 << "/, above " << subsystem << " in the layer order";
      }
    }
  }
  EXPECT_GT(checked, 50);
}

}  // namespace
