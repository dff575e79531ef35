#include "lfd/transmit/frame_packing.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lfd/capture/rig_json.h"
#include "lfd/display/display_json.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

TEST(FramePacking, ConversionFromUnpackedReducedFrameIsBitIdentical) {
  const Display display = LoadDisplayPreset("desk");
  const Rig rig = LoadRigPreset("linear27");
  const ConversionGeometry geometry{&display, &rig, RigMatchedDisplayFromWorld(rig, display)};
  const EntryComputer computer(geometry);
  std::vector<cv::Mat> cameras;
  for (const Camera& c : rig.cameras) {
    cv::Mat image(c.height, c.width, CV_8UC3);
    cv::randu(image, 0, 255);
    cameras.push_back(image);
  }
  // The whole display (modules 0–31 of desk) and one 8-module "node".
  for (const auto& [first, last] : std::vector<std::pair<int, int>>{{0, 32}, {8, 16}}) {
    const UsageMasks masks = ComputeUsageMasks(computer, display, rig, first, last);
    for (PackMode mode : {PackMode::kBoundingBox, PackMode::kMask}) {
      const PackLayout layout = MakePackLayout(masks, mode);
      const cv::Mat packed = PackFrame(layout, masks, cameras);
      EXPECT_LT(packed.total(), 27u * 960 * 720 / 2) << "the packed frame is much smaller than the cameras";
      const PackLayout back = PackLayout::FromJson(layout.ToJson(), "layout");
      const std::vector<cv::Mat> unpacked = UnpackFrame(back, packed);
      for (int m : {first, (first + last) / 2, last - 1}) {
        const ConversionTable table = ConversionTable::Build(geometry, m, m + 1);
        EXPECT_EQ(cv::norm(ConvertModule(table, m, cameras), ConvertModule(table, m, unpacked), cv::NORM_INF), 0.0)
            << "modules " << first << ":" << last << " module " << m;
      }
    }
  }
}

TEST(FramePacking, BadLayoutsAndFramesAreRefused) {
  UsageMasks masks;
  masks.masks = {cv::Mat::zeros(10, 20, CV_8U), cv::Mat::zeros(10, 20, CV_8U)};
  masks.masks[1](cv::Rect(5, 0, 4, 10)).setTo(255);
  const PackLayout layout = MakePackLayout(masks, PackMode::kMask);
  EXPECT_EQ(layout.regions.size(), 1u);
  EXPECT_EQ(layout.height, 4);
  EXPECT_EQ(layout.width, 10);
  auto j = layout.ToJson();
  j["regions"][0]["box"][2] = 400;
  EXPECT_THAT(testing::InputErrorMessage([&] { PackLayout::FromJson(j, "l.json"); }), HasSubstr("does not fit"));
  EXPECT_THAT(testing::InputErrorMessage([&] { PackLayout::FromJson(nlohmann::json{{"format", 1}}, "l.json"); }),
              HasSubstr("l.json"));
  EXPECT_THAT(testing::InputErrorMessage([&] { UnpackFrame(layout, cv::Mat(3, 3, CV_8UC3)); }), HasSubstr("3×3"));
  EXPECT_THAT(testing::InputErrorMessage([&] { PackFrame(layout, masks, {cv::Mat(10, 20, CV_8UC3)}); }),
              HasSubstr("1 camera images"));
}

}  // namespace
}  // namespace lfd
