// lfd convert: capture frames → module images, by plain conversion (thesis 2.7.3) or
// all-in-focus conversion (depth along every display ray, thesis 4.5.2).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>

#include "lfd/cli/commands.h"
#include "lfd/cli/retarget_setup.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/retarget/capture_retarget.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/image_io.h"
#include "lfd/util/json.h"
#include "lfd/util/log.h"
#include "lfd/util/progress.h"
#include "lfd/util/timer.h"

namespace lfd::cli {
namespace {

// What the sweep covers, once the first frame has given the scene's range.
void LogSweepRange(const AllInFocusConverter& converter, int first, int last) {
  const auto& scene = converter.scene_depth_range();
  spdlog::info("all-in-focus sweep of modules {}:{}: depth {:.0f} … {:.0f} mm ({}), {} planes{}, {} levels", first,
               last, converter.depth_min_mm(), converter.depth_max_mm(),
               scene ? fmt::format("the scene's {:.0f} … {:.0f} mm and the comfortable range", scene->depth_min,
                                   scene->depth_max)
                     : "as given",
               converter.planes(), converter.spacing().inverse_origin ? " in inverse depth" : "",
               converter.options().sweep.levels);
}

}  // namespace

void AddConvertCommand(CLI::App& app) {
  struct Args {
    std::string method = "plain", display, capture, frames, modules, table, out, depth_out, options;
    std::string retarget = "none", retarget_options;
    int frame = -1;
    bool on_the_fly = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* convert = app.add_subcommand("convert", "Convert captured multiview frames into module images");
  convert->add_option("--method", a->method, "Conversion method")->check(CLI::IsMember({"plain", "all-in-focus"}))->capture_default_str();
  convert->add_option("--display", a->display, "Display preset or JSON file")->required();
  convert->add_option("--capture", a->capture, "Capture folder")->required();
  auto* frame = convert->add_option("--frame", a->frame, "Frame index (default 0)")->check(CLI::NonNegativeNumber);
  convert->add_option("--frames", a->frames, "Frame range FIRST:LAST")->excludes(frame);
  convert->add_option("--modules", a->modules, "Module range FIRST:LAST (default all)");
  convert->add_option("--table", a->table,
                      "Conversion table file: read when it exists (refused if it does not match), written otherwise");
  convert->add_flag("--on-the-fly", a->on_the_fly, "Compute the geometry per pixel instead of using a table");
  convert->add_option("--depth-out", a->depth_out,
                      "all-in-focus: also write each ray's display depth (module_NNN.depth.pfm, mm) to this folder");
  convert->add_option("--options", a->options, "all-in-focus: options file (JSON, docs/all-in-focus.md)");
  convert->add_option("--out", a->out, "Output folder (module_NNN.png; frames/NNNNNN/ for a range)")->required();
  AddRetargetOptions(convert, &a->retarget, &a->retarget_options);
  convert->callback([a] {
    ScopedTimer timer("convert");
    const bool aif = a->method == "all-in-focus";
    LFD_REQUIRE(aif || (a->depth_out.empty() && a->options.empty()),
                "--depth-out and --options are all-in-focus options (--method all-in-focus)");
    LFD_REQUIRE(!aif || (!a->on_the_fly && a->table.empty()),
                "--table and --on-the-fly are plain-conversion options (--method plain)");
    const RetargetChoice retarget_choice = ParseRetargetChoice(a->retarget, a->retarget_options);
    LFD_REQUIRE(aif || !retarget_choice.active(),
                "--retarget needs depth along the rays: use it with --method all-in-focus");
    RequireReplaceableOutputFolder(a->out, output_kind::kModuleImages);  // refused before the table is built
    if (!a->depth_out.empty()) {
      // Two staged folders at one place (or one inside the other) would replace each other.
      const auto out = std::filesystem::weakly_canonical(std::filesystem::absolute(a->out));
      const auto depth = std::filesystem::weakly_canonical(std::filesystem::absolute(a->depth_out));
      auto inside = [](const std::filesystem::path& a, const std::filesystem::path& b) {
        const auto [ia, ib] = std::mismatch(b.begin(), b.end(), a.begin(), a.end());
        return ia == b.end();  // b is a prefix of a
      };
      LFD_REQUIRE(!inside(out, depth) && !inside(depth, out),
                  "--depth-out {} and --out {}: expected two separate folders, neither inside the other",
                  a->depth_out, a->out);
      RequireReplaceableOutputFolder(a->depth_out, output_kind::kDepthMaps);
    }
    const AllInFocusOptions aif_options =
        a->options.empty() ? AllInFocusOptions() : AllInFocusOptionsFromJson(JsonValue::Load(a->options));
    const Display d = LoadDisplay(a->display);
    const CaptureFolder capture = OpenCapture(a->capture);
    auto [first, last] = std::pair<int, int>(0, d.num_modules());
    if (!a->modules.empty()) std::tie(first, last) = ParseRange("--modules", a->modules);
    LFD_REQUIRE(first >= 0 && last <= d.num_modules() && first < last, "--modules {}:{}: expected a range within 0:{}",
                first, last, d.num_modules());
    auto [f0, f1] = std::pair<int, int>(a->frame < 0 ? 0 : a->frame, (a->frame < 0 ? 0 : a->frame) + 1);
    const bool range = !a->frames.empty();
    if (range) std::tie(f0, f1) = ParseRange("--frames", a->frames);
    LFD_REQUIRE(f0 >= 0 && f1 <= capture.frames && f0 < f1, "frames {}:{}: the capture has {} frames", f0, f1,
                capture.frames);
    // With retargeting the capture is placed at the screen-filling scale and each frame's
    // function is measured from it (the front end, thesis 4.5.1), smoothed over a video.
    std::optional<CaptureRetargetGeometry> retarget_geometry;
    if (retarget_choice.active()) retarget_geometry = CaptureRetargetGeometryOf(d, capture, a->capture);
    RetargetSmoother smoother(retarget_choice.options.max_change_mm_per_frame);
    const ConversionGeometry geometry{&d, &capture.rig,
                                      retarget_geometry ? retarget_geometry->placed_from_world
                                                        : CaptureDisplayFromWorld(capture, d)};
    std::optional<ConversionTable> table;
    std::optional<EntryComputer> computer;
    std::optional<AllInFocusConverter> all_in_focus;
    if (aif) {
      // Plans (rays and cameras, 48 bytes a ray) are kept from frame to frame only for a range.
      all_in_focus.emplace(geometry, first, last, aif_options,
                           range ? AllInFocusConverter::Plans::kKeep : AllInFocusConverter::Plans::kPerCall);
    } else if (a->on_the_fly) {
      computer.emplace(geometry);
    } else if (!a->table.empty() && std::filesystem::exists(a->table)) {
      table = ConversionTable::Load(a->table, geometry);
      LFD_REQUIRE(table->first_module() <= first && table->last_module() >= last,
                  "{}: the table holds modules {}:{}, not {}:{}", a->table, table->first_module(), table->last_module(),
                  first, last);
    } else {
      Timer build;
      table = ConversionTable::Build(geometry, first, last);
      spdlog::info("built the conversion table for modules {}:{} in {:.2f} s ({:.1f} MB)", first, last,
                   build.ElapsedSeconds(), table->bytes() / 1e6);
      if (!a->table.empty()) table->Save(a->table);
    }
    std::optional<GatherPlan> plan;  // the table laid out for the gather: the per-frame path
    if (table) plan.emplace(*table, capture.rig);
    StagingFolder staging(a->out, output_kind::kModuleImages);
    std::optional<StagingFolder> depth_staging;
    if (!a->depth_out.empty()) depth_staging.emplace(a->depth_out, output_kind::kDepthMaps);
    DepthSweepResult swept;
    ProgressReporter progress("convert", static_cast<int64_t>(f1 - f0) * (last - first));
    CaptureFrameReader reader(capture);
    for (int f = f0; f < f1; ++f) {
      const std::vector<cv::Mat> cameras = reader.Read(f);
      CheckCameraImages(capture.rig, cameras);
      const std::filesystem::path frame_folder = range ? std::filesystem::path("frames") / fmt::format("{:06d}", f) : "";
      const std::filesystem::path folder = staging.path() / frame_folder;
      if (all_in_focus) {
        all_in_focus->Prepare(cameras);
        if (f == f0) LogSweepRange(*all_in_focus, first, last);
      }
      if (retarget_geometry) {
        const DepthRetarget r =
            retarget_choice.given ? *retarget_choice.given
                                  : smoother.Next(RetargetFromCapture(retarget_choice.mode, *retarget_geometry, cameras,
                                                                      aif_options.sweep, retarget_choice.options)
                                                      .retarget);
        all_in_focus->SetRetarget(r);
        WriteJsonFile(folder / "retarget.json", r.ToJson());
      }
      for (int m = first; m < last; ++m) {
        cv::Mat image;
        if (all_in_focus) {
          all_in_focus->Convert(m, &swept);
          image = swept.colour;
          if (depth_staging) WritePfm(depth_staging->path() / frame_folder / fmt::format("module_{:03d}.depth.pfm", m), swept.depth);
        } else if (plan) {
          plan->Convert(m, cameras, &image);
        } else {
          image = ConvertModuleOnTheFly(*computer, d, m, cameras);
        }
        WritePng(folder / fmt::format("module_{:03d}.png", m), image);
        progress.Advance();
      }
      const nlohmann::json render = {{"format", "lfd-display-render"}, {"version", 1},       {"method", a->method},
                                     {"capture", a->capture},           {"frame", f},          {"display", d.name()},
                                     {"modules", {first, last}}};
      nlohmann::json colour_render = render;
      colour_render["colour"] = "module_{module:03d}.png";
      WriteJsonFile(folder / "render.json", colour_render);
      if (depth_staging) {
        nlohmann::json depth_render = render;
        depth_render["depth"] = "module_{module:03d}.depth.pfm";
        depth_render["depth_unit"] = "display-space z (mm) of the depth found along each rendering ray; +inf: no ray";
        depth_render["options"] = AllInFocusOptionsToJson(aif_options);
        WriteJsonFile(depth_staging->path() / frame_folder / "render.json", depth_render);
      }
    }
    progress.Done();
    staging.Commit();
    if (depth_staging) depth_staging->Commit();
    spdlog::info("wrote {} (frames {}:{}, modules {}:{})", a->out, f0, f1, first, last);
  });
}

}  // namespace lfd::cli
