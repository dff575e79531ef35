#pragma once
// A display's module images as the emulator reads them: one 8-bit BGR image per module, from
// a folder written by `lfd scene render-display` or by a converter (module_NNN.png), checked
// against the display.

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/display/display.h"

namespace lfd {

struct ModuleImages {
  std::vector<cv::Mat> images;  // CV_8UC3, index = module
};

// Reads module_000.png … for every module of `display`. Throws InputError naming the file
// when one is missing, unreadable or not the module's resolution, and when the folder's
// render.json names another display or module range. A folder whose images are in its
// modules/ subfolder (what `lfd gl run --out` writes) is read from there.
ModuleImages LoadModuleImages(const std::filesystem::path& folder, const Display& display);

// Checks images already in memory (same rules as LoadModuleImages).
void CheckModuleImages(const ModuleImages& images, const Display& display, const std::string& source);

}  // namespace lfd
