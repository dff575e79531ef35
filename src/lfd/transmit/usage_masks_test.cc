#include "lfd/transmit/usage_masks.h"

#include <gtest/gtest.h>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/plain_converter.h"

namespace lfd {
namespace {

TEST(UsageMasks, MaskedPixelsAreExactlyTheOnesConversionReads) {
  // Conversion from camera images whose unmasked pixels are scrambled equals conversion from
  // the original images: the masks hold every pixel any module pixel reads.
  const Display display = LoadDisplayPreset("desk");
  const Rig rig = LoadRigPreset("linear18");
  const ConversionGeometry geometry{&display, &rig, RigMatchedDisplayFromWorld(rig, display)};
  const EntryComputer computer(geometry);
  const UsageMasks masks = ComputeUsageMasks(computer, display, rig, 10, 12);
  std::vector<cv::Mat> cameras, scrambled;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    cv::Mat image(rig.cameras[i].height, rig.cameras[i].width, CV_8UC3);
    cv::randu(image, 0, 255);
    cameras.push_back(image);
    cv::Mat noise(image.size(), CV_8UC3);
    cv::randu(noise, 0, 255);
    cv::Mat s = noise.clone();
    image.copyTo(s, masks.masks[i]);
    scrambled.push_back(s);
  }
  const ConversionTable table = ConversionTable::Build(geometry, 10, 12);
  for (int m = 10; m < 12; ++m) {
    EXPECT_EQ(cv::norm(ConvertModule(table, m, cameras), ConvertModule(table, m, scrambled), cv::NORM_INF), 0.0);
  }
  EXPECT_GT(masks.ViewsUsed(), 1);
  EXPECT_LT(masks.UsedFraction(), 1.0);
  EXPECT_GT(masks.UsedFraction(), 0.0);
}

TEST(UsageMasks, NodesUseFewerViewsThanTheDisplay) {
  const Display display = LoadDisplayPreset("desk");
  DisplayDescription spec = display.spec();
  spec.modules_per_node = 8;
  spec.generated.reset();
  const Display four_nodes(spec);
  const Rig rig = LoadRigPreset("linear27");
  const UsageAnalysis a = AnalyzeUsage({&four_nodes, &rig, RigMatchedDisplayFromWorld(rig, four_nodes)});
  ASSERT_EQ(a.per_node.size(), 4u);
  for (const UsageMasks& node : a.per_node) {
    EXPECT_LE(node.ViewsUsed(), a.display.ViewsUsed());
    EXPECT_LE(node.UsedFraction(), a.display.UsedFraction() + 1e-12);
  }
  const auto j = UsageJson(a, four_nodes, rig);
  for (const char* key : {"views_used", "used_fraction", "per_node"}) EXPECT_TRUE(j.contains(key)) << key;
}

}  // namespace
}  // namespace lfd
