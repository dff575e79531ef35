#include "lfd/emulate/conversion_quality.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lfd/display/display_json.h"
#include "lfd/scene/builtin_scenes.h"
#include "lfd/util/error.h"
#include "lfd/util/json.h"

namespace lfd {
namespace {

// A small display (N_cc = 40° / 2.5° = 16) and linear rigs spanning its field of view.
const Display& SmallDisplay() {
  static const Display d = DisplayFromJson(JsonValue::Parse(R"({"name": "small",
    "screen": {"width_mm": 160, "height_mm": 90},
    "modules": {"generate": {"count": 16, "resolution": [128, 72], "fov_deg": 40, "angular_resolution_deg": 2.5}},
    "observer": {"distance_mm": 400}, "nodes": {"modules_per_node": 4}})", "small"));
  return d;
}

Rig SpanningRig(int count) {
  LinearRigOptions o;
  o.count = count;
  o.distance = 1.0;
  o.baseline = 2.0 * std::tan(20.0 * M_PI / 180.0);
  o.width = 256;
  o.height = 192;
  o.fov_deg = 50.0;
  return MakeLinearRig("linear" + std::to_string(count), o);
}

ConversionQualityOptions ThreeEyes() {
  ConversionQualityOptions o;
  o.eyes = 3;
  return o;
}

TEST(ConversionQuality, ScreenPlaneContentIsExactWithFewCameras) {
  // Plain conversion takes the screen point as the scene point (thesis Figure 2.11), so
  // content on the screen converts correctly however far apart the cameras are.
  const Scene scene = MakeBuiltinScene("screen");
  const QualityReference reference = MakeQualityReference(scene, SmallDisplay(), ThreeEyes());
  const RigQuality q = MeasurePlainConversion(scene, SmallDisplay(), SpanningRig(4), reference, ThreeEyes());
  ASSERT_EQ(q.scores.eyes.size(), 3u);
  EXPECT_GT(q.scores.mean_vs_truth.psnr_db, 30.0);
  EXPECT_GT(q.scores.mean_vs_truth.ssim, 0.9);
}

TEST(ConversionQuality, DeepContentNeedsDenseCameras) {
  const Scene scene = MakeBuiltinScene("layers");
  const QualityReference reference = MakeQualityReference(scene, SmallDisplay(), ThreeEyes());
  const RigQuality sparse = MeasurePlainConversion(scene, SmallDisplay(), SpanningRig(4), reference, ThreeEyes());
  const RigQuality dense = MeasurePlainConversion(scene, SmallDisplay(), SpanningRig(16), reference, ThreeEyes());
  EXPECT_NEAR(sparse.spacing_deg, 40.0 / 3, 0.5);
  EXPECT_NEAR(sparse.spacing_in_phi, 40.0 / 3 / 2.5, 0.2);
  EXPECT_NEAR(dense.fov_coverage, 1.0, 0.03);
  EXPECT_GT(dense.scores.mean_vs_truth.psnr_db, sparse.scores.mean_vs_truth.psnr_db + 3.0)
      << "sparse " << sparse.scores.mean_vs_truth.psnr_db << " dB, dense " << dense.scores.mean_vs_truth.psnr_db << " dB";
  EXPECT_GT(dense.scores.mean_vs_truth.ssim, sparse.scores.mean_vs_truth.ssim);
  // The pinhole view also holds the display's own depth blur, so it is further from any
  // conversion than the emulated truth is.
  EXPECT_LT(dense.scores.mean_vs_pinhole.psnr_db, dense.scores.mean_vs_truth.psnr_db);
  EXPECT_NEAR(CamerasNeeded(SmallDisplay()), 16.0, 1e-9);
}

TEST(ConversionQuality, RefusesRigsItCannotConvertFrom) {
  const Scene scene = MakeBuiltinScene("screen");
  const QualityReference reference = MakeQualityReference(scene, SmallDisplay(), ThreeEyes());
  Rig one = SpanningRig(2);
  one.cameras.pop_back();
  EXPECT_THROW(MeasurePlainConversion(scene, SmallDisplay(), one, reference, ThreeEyes()), InputError);
  ConversionQualityOptions none;
  none.eyes = 0;
  EXPECT_THROW(MakeQualityReference(scene, SmallDisplay(), none), InputError);
}

}  // namespace
}  // namespace lfd
