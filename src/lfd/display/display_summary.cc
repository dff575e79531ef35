#include "lfd/display/display_summary.h"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

namespace lfd {
namespace {

double ModuleDistanceMm(const Display& display) {
  std::vector<double> z;
  for (int i = 0; i < display.num_modules(); ++i) z.push_back(-display.module(i).centre().z());
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

}  // namespace

nlohmann::json DisplaySummaryJson(const Display& d) {
  nlohmann::json j;
  j["name"] = d.name();
  j["description"] = d.description();
  j["modules"] = d.num_modules();
  j["module_resolution"] = {d.module(0).width(), d.module(0).height()};
  j["module_distance_mm"] = ModuleDistanceMm(d);
  j["fov_deg"] = d.fov_deg();
  j["angular_resolution_deg"] = d.angular_resolution_deg();
  j["horizontal_diffusion_deg"] = d.horizontal_diffusion_deg();
  j["screen_mm"] = {d.screen_width_mm(), d.screen_height_mm()};
  j["pixel_size_mm"] = d.pixel_size_mm();
  j["equivalent_resolution"] = {d.equivalent_width(), d.equivalent_height()};
  j["mirrors"] = d.mirrors();
  j["eta"] = d.eta();
  j["observer_distance_mm"] = d.observer().z();
  j["observer_height_mm"] = d.observer().y();
  j["comfortable_depth_mm"] = {{"front", d.comfortable_front_mm()}, {"back", d.comfortable_back_mm()}};
  j["spatial_resolution_mm"] = {{"screen", d.SpatialResolutionMm(0.0)},
                                {"front_limit", d.SpatialResolutionMm(d.comfortable_front_mm())},
                                {"back_limit", d.SpatialResolutionMm(d.comfortable_back_mm())}};
  j["depth_budget_mm"] = d.depth_budget_mm();
  j["nodes"] = d.num_nodes();
  j["modules_per_node"] = d.modules_per_node();
  return j;
}

std::string DisplaySummaryText(const Display& d) {
  std::string s;
  auto line = [&](const char* key, const std::string& value) {
    s += fmt::format("  {:<26}{}\n", key, value);
  };
  s += fmt::format("display {}{}\n", d.name(), d.description().empty() ? "" : ": " + d.description());
  line("modules", fmt::format("{} of {}×{} px, {:.1f} mm behind the screen", d.num_modules(),
                              d.module(0).width(), d.module(0).height(), ModuleDistanceMm(d)));
  line("field of view", fmt::format("{:.2f}°", d.fov_deg()));
  line("angular resolution", fmt::format("{:.3f}° (diffusion {:.3f}°)", d.angular_resolution_deg(),
                                         d.horizontal_diffusion_deg()));
  line("screen", fmt::format("{:.1f} × {:.1f} mm", d.screen_width_mm(), d.screen_height_mm()));
  line("screen pixel size s0", fmt::format("{:.3f} mm", d.pixel_size_mm()));
  line("2D-equivalent resolution", fmt::format("{}×{}", d.equivalent_width(), d.equivalent_height()));
  line("side mirrors", d.mirrors() ? "yes" : "no");
  line("observer line", fmt::format("z = {:.0f} mm, y = {:.0f} mm (eta {:.2f})", d.observer().z(),
                                    d.observer().y(), d.eta()));
  line("comfortable depth", fmt::format("{:.1f} mm in front, {:.1f} mm behind",
                                        d.comfortable_front_mm(), d.comfortable_back_mm()));
  line("s(z)", fmt::format("{:.3f} mm at the screen, {:.3f} mm at the front limit, {:.3f} mm at "
                           "the back limit",
                           d.SpatialResolutionMm(0.0), d.SpatialResolutionMm(d.comfortable_front_mm()),
                           d.SpatialResolutionMm(d.comfortable_back_mm())));
  line("depth budget", fmt::format("{:.1f} mm", d.depth_budget_mm()));
  line("render nodes", fmt::format("{} × {} modules", d.num_nodes(), d.modules_per_node()));
  return s;
}

}  // namespace lfd
