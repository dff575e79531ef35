#include <gtest/gtest.h>

#include "lfd/display/display_json.h"
#include "lfd/display/display_summary.h"
#include "lfd/util/error.h"

namespace lfd {
namespace {

struct Expected {
  const char* name;
  int modules;
  int width, height;
  double fov_deg, angular_resolution_deg;
  int nodes, modules_per_node;
};

// The numbers of thesis 4.6 (lfd72), 3.5.1 (cinema80), chapter 5 (desk) and 3.5.3 (fovNN).
const Expected kExpected[] = {
    {"lfd72", 72, 800, 600, 50, 0.8, 18, 4},      {"cinema80", 80, 1280, 800, 45, 0.75, 10, 8},
    {"desk", 32, 1024, 576, 60, 1.0, 1, 32},      {"fov27", 72, 800, 600, 27, 0.8, 18, 4},
    {"fov38", 72, 800, 600, 38, 0.8, 18, 4},      {"fov48", 72, 800, 600, 48, 0.8, 18, 4},
    {"fov59", 72, 800, 600, 59, 0.8, 18, 4},      {"fov69", 72, 800, 600, 69, 0.8, 18, 4},
    {"fov79", 72, 800, 600, 79, 0.8, 18, 4},      {"fov89", 72, 800, 600, 89, 0.8, 18, 4},
};

TEST(DisplayPresets, MatchTheThesisNumbers) {
  ASSERT_EQ(DisplayPresetNames().size(), std::size(kExpected));
  for (const Expected& e : kExpected) {
    SCOPED_TRACE(e.name);
    const Display d = LoadDisplayPreset(e.name);
    EXPECT_EQ(d.name(), e.name);
    EXPECT_EQ(d.num_modules(), e.modules);
    EXPECT_EQ(d.module(0).width(), e.width);
    EXPECT_EQ(d.module(0).height(), e.height);
    EXPECT_NEAR(d.fov_deg(), e.fov_deg, 0.01 * e.fov_deg);
    EXPECT_NEAR(d.angular_resolution_deg(), e.angular_resolution_deg,
                0.01 * e.angular_resolution_deg);
    EXPECT_EQ(d.num_nodes(), e.nodes);
    EXPECT_EQ(d.modules_per_node(), e.modules_per_node);
  }
}

TEST(DisplayPresets, Lfd72HasThe2DEquivalentResolutionOfThesis46) {
  const Display d = LoadDisplayPreset("lfd72");
  EXPECT_EQ(d.equivalent_width(), 1066);
  EXPECT_EQ(d.equivalent_height(), 600);
  EXPECT_NEAR(d.screen_width_mm() / d.screen_height_mm(), 16.0 / 9.0, 1e-3);
  EXPECT_NEAR(d.depth_budget_mm(), 1000.0, 1e-9);
}

TEST(DisplayPresets, SummaryJsonHasTheDocumentedKeys) {
  const auto j = DisplaySummaryJson(LoadDisplayPreset("cinema80"));
  for (const char* key : {"modules", "module_resolution", "fov_deg", "angular_resolution_deg",
                          "screen_mm", "pixel_size_mm", "observer_distance_mm", "depth_budget_mm",
                          "nodes"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["modules"], 80);
  EXPECT_EQ(j["nodes"], 10);
}

TEST(DisplayPresets, UnknownNameListsTheKnownOnes) {
  try {
    LoadDisplayPreset("lfd73");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lfd73"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("lfd72"), std::string::npos);
  }
}

}  // namespace
}  // namespace lfd
