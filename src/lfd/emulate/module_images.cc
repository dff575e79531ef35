#include "lfd/emulate/module_images.h"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "lfd/util/error.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"

namespace lfd {

void CheckModuleImages(const ModuleImages& images, const Display& display, const std::string& source) {
  LFD_REQUIRE(static_cast<int>(images.images.size()) == display.num_modules(),
              "{}: {} module images for display {} with {} modules", source, images.images.size(),
              display.name(), display.num_modules());
  for (int m = 0; m < display.num_modules(); ++m) {
    const cv::Mat& image = images.images[static_cast<size_t>(m)];
    const ModuleProjection& p = display.module(m);
    LFD_REQUIRE(image.type() == CV_8UC3, "{}: module {}: expected an 8-bit colour image", source, m);
    LFD_REQUIRE(image.cols == p.width() && image.rows == p.height(),
                "{}: module {}: image is {}×{}, expected the module's {}×{}", source, m, image.cols, image.rows,
                p.width(), p.height());
  }
}

ModuleImages LoadModuleImages(const std::filesystem::path& given, const Display& display, bool any_display) {
  // A command's output folder that keeps its module images in modules/ (lfd gl run --out) is taken as that folder.
  const bool nested = !std::filesystem::exists(given / "module_000.png") && std::filesystem::exists(given / "modules" / "module_000.png");
  const std::filesystem::path folder = nested ? given / "modules" : given;
  const auto render_json = folder / "render.json";
  if (std::filesystem::exists(render_json)) {
    const JsonValue j = JsonValue::Load(render_json);
    if (!any_display && j.Has("display") && j.Get("display").AsString() != display.name()) {
      j.Get("display").FailMessage(fmt::format("the module images were made for display \"{}\", not \"{}\"",
                                               j.Get("display").AsString(), display.name()));
    }
    if (j.Has("modules")) {
      const JsonValue range = j.Get("modules");
      if (range.At(0).AsInt() != 0 || range.At(1).AsInt() != display.num_modules()) {
        range.FailMessage(fmt::format("holds modules {}:{}, but the emulator needs all of 0:{}", range.At(0).AsInt(),
                                      range.At(1).AsInt(), display.num_modules()));
      }
    }
  }
  ModuleImages images;
  for (int m = 0; m < display.num_modules(); ++m) {
    const auto file = folder / fmt::format("module_{:03d}.png", m);
    cv::Mat image = ReadImage(file, cv::IMREAD_COLOR);
    const ModuleProjection& p = display.module(m);
    LFD_REQUIRE(image.cols == p.width() && image.rows == p.height(),
                "{}: image is {}×{}, expected module {}'s {}×{}", file.string(), image.cols, image.rows, m,
                p.width(), p.height());
    images.images.push_back(std::move(image));
  }
  return images;
}

}  // namespace lfd
