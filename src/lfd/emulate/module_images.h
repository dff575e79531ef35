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
// `any_display`: images made for another display of the same modules are shown through this
// one all the same (what a display shows when its module images were made for a wrong model
// of it: calibration's end-to-end check, docs/calibration.md).
ModuleImages LoadModuleImages(const std::filesystem::path& folder, const Display& display, bool any_display = false);

// Checks images already in memory (same rules as LoadModuleImages).
void CheckModuleImages(const ModuleImages& images, const Display& display, const std::string& source);

}  // namespace lfd
