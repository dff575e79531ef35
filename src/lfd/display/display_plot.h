#pragma once
// `lfd display plot`: a top-down picture (x–z plane) of the display: screen, modules, side
// mirrors, observer line, and a fan of light rays from a few modules, reflected where they
// hit a mirror and continued to the observer line.

#include <filesystem>

#include <opencv2/core.hpp>

#include "lfd/display/display.h"

namespace lfd {

struct DisplayPlotOptions {
  int width_px = 1600;           // image width; the height follows the display's proportions
  int modules_with_rays = 5;     // modules whose ray fans are drawn, spread across the row
  int rays_per_module = 9;       // columns per fan, spread across the viewport

  void Check() const;  // InputError on values out of range
};

// BGR 8-bit image.
cv::Mat RenderDisplayPlot(const Display& display, const DisplayPlotOptions& options = {});
// Renders and writes a PNG atomically.
void WriteDisplayPlot(const Display& display, const std::filesystem::path& png,
                      const DisplayPlotOptions& options = {});

}  // namespace lfd
