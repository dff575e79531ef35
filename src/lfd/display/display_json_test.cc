#include "lfd/display/display_json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

const char* kGood = R"({
  "name": "t",
  "screen": {"width_mm": 1000, "height_mm": 600},
  "modules": {"generate": {"count": 40, "resolution": [640, 480], "fov_deg": 40,
                           "angular_resolution_deg": 1.0}},
  "observer": {"distance_mm": 2000}
})";

std::string ErrorFor(const std::string& text) {
  try {
    DisplayFromJson(JsonValue::Parse(text, "bad.json"));
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError for " << text;
  return "";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(DisplayJson, GeneratedDisplayFillsWidthWhenDistanceIsOmitted) {
  const Display d = DisplayFromJson(JsonValue::Parse(kGood, "good.json"));
  EXPECT_EQ(d.num_modules(), 40);
  EXPECT_NEAR(d.fov_deg(), 40.0, 1e-6);
  EXPECT_NEAR(d.angular_resolution_deg(), 1.0, 1e-9);
  EXPECT_NEAR(d.module(0).centre().x(), -500.0 + 12.5, 1e-9);
  EXPECT_NEAR(d.pixel_size_mm(), 600.0 / 480.0, 1e-9);
  EXPECT_EQ(d.modules_per_node(), 1);
  EXPECT_DOUBLE_EQ(d.eta(), 1.0);
  EXPECT_TRUE(d.mirrors());
  // Derived comfortable depth: s(z) = 4·s0 there.
  EXPECT_NEAR(d.SpatialResolutionMm(d.comfortable_front_mm()), 4.0 * d.pixel_size_mm(), 1e-9);
}

TEST(DisplayJson, ListedPinholeModules) {
  const std::string text = R"({
    "screen": {"width_mm": 500, "height_mm": 300},
    "modules": {"list": [
      {"centre_mm": [-100, 0, -800], "resolution": [320, 240], "fov_deg": [40, 21]},
      {"centre_mm": [100, 0, -800], "resolution": [320, 240], "fov_deg": [40, 21],
       "rotation_deg": [-2, 0, 0], "principal_point_px": [161, 120]}
    ]},
    "mirrors": false,
    "observer": {"distance_mm": 1500, "height_mm": 50}
  })";
  const Display d = DisplayFromJson(JsonValue::Parse(text, "listed.json"));
  EXPECT_EQ(d.num_modules(), 2);
  EXPECT_FALSE(d.mirrors());
  EXPECT_NEAR(d.module(1).centre().x(), 100.0, 1e-9);
  EXPECT_NEAR(d.observer().y(), 50.0, 1e-12);
  EXPECT_NEAR(d.angular_resolution_deg(), 2 * std::atan(100.0 / 800.0) * 180 / M_PI, 1e-9);
}

TEST(DisplayJson, BadInputNamesTheField) {
  const std::string good = kGood;
  struct Case {
    std::string text;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {Replace(good, "\"height_mm\": 600", "\"depth_mm\": 600"), {"screen", "unknown field"}},
      {Replace(good, ", \"height_mm\": 600", ""), {"screen.height_mm", "missing field"}},
      {Replace(good, "\"width_mm\": 1000", "\"width_mm\": \"wide\""), {"screen.width_mm", "number"}},
      {Replace(good, "\"width_mm\": 1000", "\"width_mm\": -1000"), {"screen.width_mm", "positive"}},
      {Replace(good, "\"width_mm\": 1000", "\"width_mm\": 0"), {"screen.width_mm", "positive"}},
      {Replace(good, "\"count\": 40", "\"count\": 0"), {"modules.generate.count", "positive integer"}},
      {Replace(good, "\"count\": 40", "\"count\": 1"), {"modules.generate.count", "2…1024 modules"}},
      {Replace(good, "\"count\": 40", "\"count\": 2.5"), {"modules.generate.count", "integer"}},
      {Replace(good, "\"fov_deg\": 40", "\"fov_deg\": NaN"), {"bad.json:", "fov_deg", "NaN"}},
      {Replace(good, "\"fov_deg\": 40", "\"fov_deg\": 200"), {"modules.generate.fov_deg", "(0, 180)"}},
      {Replace(good, "[640, 480]", "[640]"), {"modules.generate.resolution", "[width, height]"}},
      {Replace(good, "[640, 480]", "[640, -480]"), {"modules.generate.resolution[1]", "positive"}},
      {Replace(good, "\"distance_mm\": 2000", "\"distance_mm\": -5"), {"observer.distance_mm", "positive"}},
      {Replace(good, "\"name\": \"t\",", "\"name\": \"t\", \"eta\": 1.5,"), {"eta", "[0, 1]"}},
      {Replace(good, "\"name\": \"t\",", "\"name\": \"t\", \"mirrors\": 1,"), {"mirrors", "true or false"}},
      {Replace(good, "\"angular_resolution_deg\": 1.0",
               "\"angular_resolution_deg\": 1.0, \"distance_mm\": 5000"),
       {"modules.generate", "wider than the screen"}},
      {Replace(good, "\"generate\": {", "\"list\": [], \"generate\": {"), {"modules", "exactly one"}},
      {Replace(good, "\"observer\": {\"distance_mm\": 2000}",
               "\"observer\": {\"distance_mm\": 2000}, \"nodes\": {\"modules_per_node\": 50}"),
       {"nodes.modules_per_node", "at most"}},
      {R"({"screen": {"width_mm": 500, "height_mm": 300}, "modules": {"list": []},
          "observer": {"distance_mm": 1500}})",
       {"modules.list", "at least 2"}},
      {R"({"screen": {"width_mm": 500, "height_mm": 300}, "modules": {"list": [
            {"centre_mm": [0, 0, 100], "resolution": [32, 24], "fov_deg": [40, 30]},
            {"centre_mm": [10, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30]}]},
          "observer": {"distance_mm": 1500}})",
       {"modules.list[0]", "behind the screen"}},
      {R"({"screen": {"width_mm": 500, "height_mm": 300}, "modules": {"list": [
            {"centre_mm": [0, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30],
             "rotation_deg": [180, 0, 0]},
            {"centre_mm": [10, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30]}]},
          "observer": {"distance_mm": 1500}})",
       {"modules.list[0]", "faces away from the screen"}},
      {R"({"screen": {"width_mm": 500, "height_mm": 300}, "modules": {"list": [
            {"resolution": [32, 24], "projection": [[1, 0, 0, 0], [0, 1, 0, 0], [1, 1, 0, 0]]},
            {"centre_mm": [10, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30]}]},
          "observer": {"distance_mm": 1500}})",
       {"modules.list[0]", "degenerate"}},
      {R"({"screen": {"width_mm": 500, "height_mm": 300}, "modules": {"list": [
            {"centre_mm": [0, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30],
             "warp": {"u": [0, -40, 0, 0, 0, 0, 0, 0, 0, 0], "v": [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}},
            {"centre_mm": [10, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30]}]},
          "observer": {"distance_mm": 1500}})",
       {"modules.list[0]", "warp folds over"}},
      {"[1, 2, 3]", {"bad.json", "expected an object"}},
      {"{\"screen\": ", {"bad.json:1:", "not valid JSON"}},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorFor(c.text);
    for (const auto& e : c.expected) EXPECT_THAT(error, HasSubstr(e)) << c.text;
  }
}

// Issue 26 item 8: `screen.width_mm: 1e308` printed a 2D-equivalent resolution of
// -2147483648×600 (a double beyond int converted), 1e6 wrote a 669194×600 PNG. Lengths are
// bounded, and the derived resolution is checked in double before it becomes an int.
TEST(DisplayJson, PhysicalSizesAndDerivedResolutionsAreBounded) {
  const std::string lfd72 = R"({"screen": {"width_mm": 1593.9, "height_mm": 896.6},
    "modules": {"generate": {"count": 72, "resolution": [800, 600], "distance_mm": 1585.0, "fov_deg": 50.0,
                             "angular_resolution_deg": 0.8}},
    "observer": {"distance_mm": 2500.0, "height_mm": 0.0}})";
  const Display d = DisplayFromJson(JsonValue::Parse(lfd72, "lfd72.json"));
  EXPECT_EQ(d.equivalent_width(), 1066);
  const std::string generated = Replace(lfd72, "\"distance_mm\": 1585.0, ", "");
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {Replace(generated, "1593.9", "1e308"), {"bad.json: screen.width_mm: expected 1…100000 mm, got 1e+308"}},
      {Replace(generated, "1593.9", "1e6"), {"screen.width_mm: expected 1…100000 mm, got 1000000"}},
      {Replace(generated, "896.6", "0.001"), {"screen.height_mm: expected 1…100000 mm"}},
      // Within the bounds, but 100 m at lfd72's pixel footprint is 66919 pixels wide.
      {Replace(generated, "1593.9", "1e5"),
       {"bad.json: screen:", "2D-equivalent resolution of 66919×600", "expected 1…16384 pixels per side"}},
      {Replace(lfd72, "\"distance_mm\": 1585.0", "\"distance_mm\": 1e300"), {"modules.generate"}},
      {Replace(lfd72, "\"distance_mm\": 2500.0", "\"distance_mm\": 1e300"), {"observer.distance_mm: expected 0…100000 mm"}},
      {Replace(lfd72, "\"height_mm\": 0.0", "\"height_mm\": -1e200"), {"observer.height_mm"}},
      {Replace(lfd72, "\"observer\": {", "\"comfortable_depth_mm\": {\"front\": 1e200, \"back\": 1}, \"observer\": {"),
       {"comfortable_depth_mm.front"}},
      {R"({"screen": {"width_mm": 500, "height_mm": 300}, "modules": {"list": [
            {"centre_mm": [-1e200, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30]},
            {"centre_mm": [10, 0, -100], "resolution": [32, 24], "fov_deg": [40, 30]}]},
          "observer": {"distance_mm": 1500}, "mirrors": false})",
       {"modules.list[0]: module centre", "within ±100000 mm"}},
  };
  for (const auto& [text, expected] : cases) {
    const std::string error = ErrorFor(text);
    for (const auto& e : expected) EXPECT_THAT(error, HasSubstr(e)) << text;
  }
  // The largest screen that keeps within the resolution bound still loads.
  const Display wide = DisplayFromJson(JsonValue::Parse(Replace(generated, "1593.9", "24000"), "wide.json"));
  EXPECT_LE(wide.equivalent_width(), Display::kMaxEquivalentResolution);
  EXPECT_GT(wide.equivalent_width(), 16000);
}

// Issue 26 item 9 and the vague error for a file of bytes 0–255, through the display loader:
// the preset with "\0garbage" appended, random bytes, truncations — each an InputError naming
// the file.
TEST(DisplayJson, TrailingBytesGarbageAndTruncationsAreRefusedNamingTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "lfd_display_json_garbage";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string preset = LoadDisplayJson("lfd72").raw().dump(2);
  auto load_error = [&](const std::string& bytes) {
    std::ofstream(dir / "d.json", std::ios::binary) << bytes;
    try {
      LoadDisplayFile(dir / "d.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string(testing::kNoError);
  };
  EXPECT_EQ(LoadDisplayFile([&] { std::ofstream(dir / "ok.json") << preset; return dir / "ok.json"; }()).num_modules(), 72);
  EXPECT_THAT(load_error(preset + std::string("\0garbage", 8)), AllOf(HasSubstr("d.json:"), HasSubstr("a NUL byte")));
  std::string all_bytes;
  for (int b = 0; b < 256; ++b) all_bytes += static_cast<char>(b);
  EXPECT_THAT(load_error(all_bytes),
              AllOf(HasSubstr("d.json:1:1: not valid JSON: a NUL byte"), HasSubstr("expected JSON text")));
  testing::ExpectGarbageRefusedNamingTheFile(preset, "d.json", 7, 8, load_error);
  std::filesystem::remove_all(dir);
}

TEST(DisplayJson, LoadDisplayTellsPresetsFromFiles) {
  EXPECT_EQ(LoadDisplay("lfd72").num_modules(), 72);
  EXPECT_THAT([] { LoadDisplay("/no/such/display.json"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("/no/such/display.json")));
  EXPECT_THAT([] { LoadDisplay("nonsense"); },
              ::testing::ThrowsMessage<InputError>(AllOf(HasSubstr("unknown display preset"),
                                                         HasSubstr("desk"))));
}

}  // namespace
}  // namespace lfd
