#include "lfd/display/display_perturbation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lfd/display/display_json.h"
#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

Display Perturbed(const PerturbationOptions& o, nlohmann::json* json = nullptr) {
  const nlohmann::json j = PerturbedDisplayJson(LoadDisplayJson("lfd72"), LoadDisplayPreset("lfd72"), o);
  if (json) *json = j;
  return DisplayFromJson(JsonValue::Parse(j.dump(), "true.json"));
}

TEST(DisplayPerturbation, MovesEveryModuleByItsSeedAndLoadsAsACalibratedDisplay) {
  const Display design = LoadDisplayPreset("lfd72");
  PerturbationOptions o;
  o.seed = 7;
  nlohmann::json a, b, c;
  const Display truth = Perturbed(o, &a);
  Perturbed(o, &b);
  o.seed = 8;
  Perturbed(o, &c);
  EXPECT_EQ(a, b);  // the seed decides
  EXPECT_NE(a, c);
  ASSERT_EQ(truth.num_modules(), 72);
  EXPECT_EQ(truth.mirrors(), design.mirrors());
  EXPECT_DOUBLE_EQ(truth.horizontal_diffusion_deg(), design.horizontal_diffusion_deg());
  double moved = 0;
  for (int m = 0; m < 72; ++m) {
    const double d = (truth.module(m).centre() - design.module(m).centre()).norm();
    EXPECT_LT(d, 5 * 3.0 * std::sqrt(3.0)) << "module " << m;
    moved += d;
    EXPECT_TRUE(truth.module(m).has_warp() || truth.module(m).warp().IsIdentity());
    EXPECT_GT(truth.module(m).warp().MinJacobianDeterminant(800, 600), 0.5);
  }
  EXPECT_GT(moved / 72, 2.0);  // a few mm on average (σ 3 mm a coordinate)
  // Where each module's light reaches the screen: the design is off by pixels to tens of pixels.
  const HitPointError e = ScreenHitPointError(truth, design);
  EXPECT_GT(e.rms_px_all, 5.0);
  EXPECT_GT(e.worst_module_rms_px, e.rms_px_all);
  EXPECT_EQ(e.rms_px.size(), 72u);
  EXPECT_LT(ScreenHitPointError(truth, truth).rms_px_all, 1e-9);
}

TEST(DisplayPerturbation, NoPerturbationIsTheDesign) {
  PerturbationOptions none;
  none.position_mm = none.rotation_deg = none.focal_percent = none.principal_px = none.distortion_px = 0;
  EXPECT_LT(ScreenHitPointError(LoadDisplayPreset("lfd72"), Perturbed(none)).rms_px_all, 1e-6);
}

TEST(DisplayPerturbation, RefusesOptionsThatAreNotAPerturbation) {
  PerturbationOptions o;
  o.rotation_deg = -1;
  EXPECT_THAT(testing::InputErrorMessage([&] { o.Check(); }), HasSubstr("rotation_deg is -1"));
  o.rotation_deg = 45;
  EXPECT_THAT(testing::InputErrorMessage([&] { o.Check(); }), HasSubstr("a display, not a wreck"));
}

}  // namespace
}  // namespace lfd
