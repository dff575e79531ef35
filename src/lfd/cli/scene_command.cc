// lfd scene list | info | render-rig | render-display | render-view
#include <cstdio>
#include <memory>
#include <sstream>

#include "lfd/capture/rig_json.h"
#include "lfd/cli/commands.h"
#include "lfd/cli/retarget_setup.h"
#include "lfd/display/display_geometry.h"
#include "lfd/display/display_json.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/util/error.h"
#include "lfd/scene/scene_json.h"
#include "lfd/util/log.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
// "a:b" → [a, b).
std::pair<int, int> ParseRange(const std::string& option, const std::string& text) {
  const size_t colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument(text);
    size_t used_a = 0, used_b = 0;
    const int a = std::stoi(text.substr(0, colon), &used_a);
    const int b = std::stoi(text.substr(colon + 1), &used_b);
    if (used_a != colon || used_b != text.size() - colon - 1) throw std::invalid_argument(text);
    return {a, b};
  } catch (const std::exception&) {
    throw UsageError(option + ": expected FIRST:LAST (e.g. 0:4), got \"" + text + "\"");
  }
}

Eigen::Vector3d ParseVector3(const std::string& option, const std::string& text) {
  std::istringstream in(text);
  Eigen::Vector3d v;
  char c1 = 0, c2 = 0;
  if (!(in >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || !in.eof() || !v.allFinite()) {
    throw UsageError(option + ": expected x,y,z (three numbers), got \"" + text + "\"");
  }
  return v;
}

Eigen::Vector3d ParseEye(const std::string& option, const std::string& text) {
  const Eigen::Vector3d eye = ParseVector3(option, text);
  try {
    CheckEyePosition(eye);  // before any scene is loaded or frame rendered
  } catch (const InputError& e) {
    ThrowInputError("{}: {}", option, e.what());
  }
  return eye;
}

void AddPixelSamplesOption(CLI::App* command, int* per_axis) {
  command
      ->add_option("--pixel-samples", *per_axis,
                   "Rays per pixel side averaged into its colour (a box filter over the pixel, as a camera or "
                   "projector pixel integrates; 1: the centre ray alone)")
      ->check(CLI::Range(1, PixelSampling::kMaxPerAxis))
      ->capture_default_str();
}

void AddSceneCommands(CLI::App& app) {
  CLI::App* scene = app.add_subcommand("scene", "Scenes and the ray tracer (ground truth)");
  scene->require_subcommand(1);

  scene->add_subcommand("list", "List the built-in scenes")->callback([] {
    for (const auto& name : BuiltinSceneNames()) {
      const Scene s = MakeBuiltinScene(name);
      std::printf("%-8s %zu triangles, %.1f m deep\n", name.c_str(), s.TriangleCount(), s.roi.extents.z());
    }
  });

  struct InfoArgs {
    std::string scene;
    bool json = false;
  };
  auto info_args = std::make_shared<InfoArgs>();
  CLI::App* info = scene->add_subcommand("info", "Print a scene's bounds, region of interest and size");
  info->add_option("scene", info_args->scene, "Built-in name, scene JSON, or .gltf/.glb/.obj model")->required();
  info->add_flag("--json", info_args->json, "Print one JSON object instead of text");
  info->callback([info_args] {
    const Scene s = LoadScene(info_args->scene);
    std::printf("%s", info_args->json ? (SceneSummaryJson(s).dump(2) + "\n").c_str() : SceneSummaryText(s).c_str());
  });

  struct RigArgs {
    std::string scene, rig, out, observer_line;
    int frames = 1;
    PixelSampling sampling = PixelSampling::GroundTruth();
  };
  auto rig_args = std::make_shared<RigArgs>();
  CLI::App* rig = scene->add_subcommand("render-rig", "Ray-trace every camera of a rig into a capture folder");
  rig->add_option("--scene", rig_args->scene, "Scene")->required();
  rig->add_option("--rig", rig_args->rig, "Rig preset or rig JSON file")->required();
  rig->add_option("--out", rig_args->out, "Output capture folder")->required();
  rig->add_option("--frames", rig_args->frames, "Frames (objects move along their paths)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  rig->add_option("--on-observer-line", rig_args->observer_line,
                  "Display (preset or JSON): stand the cameras on its observer line, the scene placed in it as "
                  "for its module images (default: the camera centroid at the scene's viewpoint)");
  AddPixelSamplesOption(rig, &rig_args->sampling.per_axis);
  rig->callback([rig_args] {
    ScopedTimer timer("scene render-rig");
    const Scene s = LoadScene(rig_args->scene);
    const Rig loaded = LoadRig(rig_args->rig);
    const Rig placed = rig_args->observer_line.empty()
                           ? PlaceRigInScene(loaded, s)
                           : PlaceRigOnObserverLine(loaded, s, LoadDisplay(rig_args->observer_line));
    WriteRigCapture(s, placed, rig_args->frames, rig_args->out, rig_args->sampling);
    spdlog::info("wrote {} ({} cameras × {} frames)", rig_args->out, placed.cameras.size(), rig_args->frames);
  });

  struct DisplayArgs {
    std::string scene, display, out, modules, retarget = "none", retarget_options;
    int node = -1;
    PixelSampling sampling = PixelSampling::GroundTruth();
  };
  auto display_args = std::make_shared<DisplayArgs>();
  CLI::App* render_display = scene->add_subcommand(
      "render-display", "Ray-trace display module images along their rendering rays (with true depth)");
  render_display->add_option("--scene", display_args->scene, "Scene")->required();
  render_display->add_option("--display", display_args->display, "Display preset or JSON file")->required();
  render_display->add_option("--out", display_args->out, "Output folder")->required();
  auto* modules = render_display->add_option("--modules", display_args->modules, "Module range FIRST:LAST (default all)");
  render_display->add_option("--node", display_args->node, "Render node N's modules only")
      ->check(CLI::NonNegativeNumber)
      ->excludes(modules);
  AddRetargetOptions(render_display, &display_args->retarget, &display_args->retarget_options);
  AddPixelSamplesOption(render_display, &display_args->sampling.per_axis);
  render_display->callback([display_args] {
    ScopedTimer timer("scene render-display");
    const Display d = LoadDisplay(display_args->display);
    auto [first, last] = std::pair<int, int>(0, d.num_modules());
    if (!display_args->modules.empty()) std::tie(first, last) = ParseRange("--modules", display_args->modules);
    if (display_args->node >= 0) std::tie(first, last) = d.ModulesOfNode(display_args->node);
    const Scene scene = LoadScene(display_args->scene);
    const SceneRetarget r =
        RetargetScene(scene, d, ParseRetargetChoice(display_args->retarget, display_args->retarget_options));
    WriteDisplayRender(scene, d, first, last, display_args->out, r.retarget(), display_args->sampling);
    spdlog::info("wrote {} (modules {}:{})", display_args->out, first, last);
  });

  struct ViewArgs {
    std::string scene, display, eye, out, depth_out, retarget = "none", retarget_options;
    int width = 0, height = 0;
    PixelSampling sampling = PixelSampling::GroundTruth();
  };
  auto view_args = std::make_shared<ViewArgs>();
  CLI::App* view = scene->add_subcommand("render-view", "Ray-trace a pinhole view from an eye through the screen");
  view->add_option("--scene", view_args->scene, "Scene")->required();
  view->add_option("--display", view_args->display, "Display preset or JSON file")->required();
  view->add_option("--eye", view_args->eye, "Eye position x,y,z in display mm (z > 0)")->required();
  view->add_option("--out", view_args->out, "Output PNG")->required();
  view->add_option("--depth-out", view_args->depth_out, "Also write display-space depth (mm) as PFM");
  view->add_option("--width", view_args->width, "Width in pixels (default: the 2D-equivalent width)")
      ->check(CLI::Range(1, 16384));
  view->add_option("--height", view_args->height, "Height in pixels (default: the 2D-equivalent height)")
      ->check(CLI::Range(1, 16384));
  AddRetargetOptions(view, &view_args->retarget, &view_args->retarget_options);
  AddPixelSamplesOption(view, &view_args->sampling.per_axis);
  view->callback([view_args] {
    RequireExtension("--out", view_args->out, ".png");
    if (!view_args->depth_out.empty()) RequireExtension("--depth-out", view_args->depth_out, ".pfm");
    const Eigen::Vector3d eye = ParseEye("--eye", view_args->eye);
    const Display d = LoadDisplay(view_args->display);
    const int w = view_args->width > 0 ? view_args->width : d.equivalent_width();
    const int h = view_args->height > 0 ? view_args->height : d.equivalent_height();
    const Scene scene = LoadScene(view_args->scene);
    const SceneRetarget r = RetargetScene(scene, d, ParseRetargetChoice(view_args->retarget, view_args->retarget_options));
    WriteEyeView(scene, d, eye, w, h, view_args->out, view_args->depth_out, r.retarget(), view_args->sampling);
    spdlog::info("wrote {} ({}×{})", view_args->out, w, h);
  });
}

}  // namespace lfd::cli
