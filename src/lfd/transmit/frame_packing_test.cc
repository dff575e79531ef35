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
      const PackLayout back = PackLayout::FromJson(JsonValue::Parse(layout.ToJson().dump(), "layout"));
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
  auto parse = [](const nlohmann::json& j) { return PackLayout::FromJson(JsonValue::Parse(j.dump(), "l.json")); };
  auto j = layout.ToJson();
  j["regions"][0]["box"][2] = 400;
  EXPECT_THAT(testing::InputErrorMessage([&] { parse(j); }), HasSubstr("does not fit"));
  EXPECT_THAT(testing::InputErrorMessage([&] { parse(nlohmann::json{{"format", 1}}); }), HasSubstr("l.json"));
  // Every field is checked, and named.
  struct Case {
    std::string field;
    nlohmann::json value;
    std::string expected;  // in the message
  };
  const std::vector<Case> cases = {
      {"mdoe", "mask", "mdoe"},
      {"mode", "bounding", "\"mask\" or \"bbox\""},
      {"width", 0, "width"},
      {"height", -4, "height"},
      {"width", 1 << 30, "width"},
      {"cameras", nlohmann::json::array(), "cameras"},
      {"cameras", {{20, 10}, {20, -1}}, "cameras[1][1]"},
      {"camera_names", {"a", "../../x"}, "camera_names[1]"},
      {"camera_names", {"a", "a"}, "unique"},
      {"camera_names", {"a"}, "camera_names"},
  };
  for (const Case& c : cases) {
    auto broken = layout.ToJson();
    broken[c.field] = c.value;
    EXPECT_THAT(testing::InputErrorMessage([&] { parse(broken); }), HasSubstr(c.expected)) << c.field;
  }
  auto overflow = layout.ToJson();
  overflow["regions"][0]["packed_y"] = 2147483647;
  EXPECT_THAT(testing::InputErrorMessage([&] { parse(overflow); }), HasSubstr("does not fit"));
  auto wrong_camera = layout.ToJson();
  wrong_camera["regions"][0]["camera"] = 7;
  EXPECT_THAT(testing::InputErrorMessage([&] { parse(wrong_camera); }), HasSubstr("regions[0].camera"));
  auto twice = layout.ToJson();
  twice["regions"].push_back(twice["regions"][0]);
  EXPECT_THAT(testing::InputErrorMessage([&] { parse(twice); }), HasSubstr("regions[1].camera: camera 1 already has a region (regions[0])"));
  PackLayout named = layout;
  named.camera_names = {"left", "right"};
  EXPECT_EQ(parse(named.ToJson()).camera_names, named.camera_names);
  EXPECT_THAT(testing::InputErrorMessage([&] { UnpackFrame(layout, cv::Mat(3, 3, CV_8UC3)); }), HasSubstr("3×3"));
  EXPECT_THAT(testing::InputErrorMessage([&] { PackFrame(layout, masks, {cv::Mat(10, 20, CV_8UC3)}); }),
              HasSubstr("1 camera images"));
}

}  // namespace
}  // namespace lfd
