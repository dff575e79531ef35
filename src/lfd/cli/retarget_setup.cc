#include "lfd/cli/retarget_setup.h"

namespace lfd::cli {

void AddRetargetOptions(CLI::App* command, std::string* retarget, std::string* options_file) {
  command->add_option("--retarget", *retarget,
                      "Depth retargeting: none (the scene shrunk until its depth fits), fill (screen-filling "
                      "scale, depth as it is), linear, log, adaptive, or a retarget.json to use as given")
      ->capture_default_str();
  command->add_option("--retarget-options", *options_file, "Retargeting options (JSON; docs/retargeting.md)");
}

FrontEndRetarget FrontEndRetargetOf(const RetargetChoice& choice, const Display& display, const CaptureFolder& capture,
                                    const std::string& capture_name, const DepthSweepOptions& sweep,
                                    Sim3d* display_from_world) {
  FrontEndRetarget r{choice.mode, choice.given, CaptureRetargetGeometryOf(display, capture, capture_name), sweep,
                     choice.options};
  *display_from_world = r.geometry.placed_from_world;
  return r;
}

}  // namespace lfd::cli
