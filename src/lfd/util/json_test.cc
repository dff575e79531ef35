#include "lfd/util/json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::InputErrorMessage;

TEST(JsonValue, ReadsNestedFieldsWithComments) {
  const JsonValue root = JsonValue::Parse(R"({
    // a comment
    "a": {"b": [1, 2.5, 3]}, /* another */ "flag": true, "name": "x"
  })", "test.json");
  EXPECT_EQ(root.Get("a").Get("b").Size(), 3u);
  EXPECT_DOUBLE_EQ(root.Get("a").Get("b").At(1).AsDouble(), 2.5);
  EXPECT_EQ(root.Get("a").Get("b").At(1).path(), "a.b[1]");
  EXPECT_TRUE(root.Get("flag").AsBool());
  EXPECT_EQ(root.Get("name").AsString(), "x");
  const auto arr = root.Get("a").Get("b").AsDoubleArray<3>();
  EXPECT_DOUBLE_EQ(arr[2], 3.0);
  EXPECT_FALSE(root.Find("missing").has_value());
}

TEST(JsonValue, ErrorsNameFileFieldAndExpectation) {
  const JsonValue root = JsonValue::Parse(
      R"({"count": -3, "size": "big", "list": [1, 2], "frac": 1.5, "s": 3})", "cfg.json");
  EXPECT_THAT(InputErrorMessage([&] { root.Get("count").AsPositiveInt(); }),
              AllOf(HasSubstr("cfg.json"), HasSubstr("count"), HasSubstr("positive integer"),
                    HasSubstr("-3")));
  EXPECT_THAT(InputErrorMessage([&] { root.Get("size").AsDouble(); }),
              AllOf(HasSubstr("size"), HasSubstr("expected a number"), HasSubstr("\"big\"")));
  EXPECT_THAT(InputErrorMessage([&] { root.Get("nothing"); }),
              AllOf(HasSubstr("cfg.json"), HasSubstr("nothing"), HasSubstr("missing field")));
  EXPECT_THAT(InputErrorMessage([&] { root.Get("list").AsDoubleArray<3>(); }),
              AllOf(HasSubstr("list"), HasSubstr("array of 3")));
  EXPECT_THAT(InputErrorMessage([&] { root.Get("frac").AsInt(); }), HasSubstr("integer"));
  EXPECT_THAT(InputErrorMessage([&] { root.Get("s").AsString(); }), HasSubstr("a string"));
  EXPECT_THAT(InputErrorMessage([&] { root.Get("list").At(5); }), HasSubstr("list"));
  EXPECT_THAT(InputErrorMessage([&] { root.ExpectOnlyKeys({"count", "size"}); }),
              AllOf(HasSubstr("unknown field"), HasSubstr("frac")));
}

TEST(JsonValue, ParseErrorsGiveLineColumnAndField) {
  const std::string text = "{\n  \"a\": 1,\n  \"fov_deg\": NaN\n}";
  EXPECT_THAT(InputErrorMessage([&] { JsonValue::Parse(text, "d.json"); }),
              AllOf(HasSubstr("d.json:3:"), HasSubstr("fov_deg"), HasSubstr("NaN")));
  EXPECT_THAT(InputErrorMessage([&] { JsonValue::Parse("{\"a\": [1, 2", "e.json"); }),
              HasSubstr("e.json:1:"));
}

TEST(JsonValue, RejectsGarbage) {
  // Byte soup, empty input, truncated documents and wrong top-level types must all give an
  // InputError and never crash.
  const std::vector<std::string> inputs = {"", "\x01\x02\xff", "{", "[1,,2]", "{\"a\":}",
                                           "nul", "{\"a\": 1e99999}", "\"unterminated"};
  for (const auto& input : inputs) {
    EXPECT_THROW(
        {
          const JsonValue v = JsonValue::Parse(input, "garbage.json");
          v.Get("a").AsDouble();
        },
        InputError)
        << "input: " << input;
  }
}

TEST(JsonValue, LoadNamesMissingFile) {
  EXPECT_THAT(InputErrorMessage([] { JsonValue::Load("/nonexistent/dir/x.json"); }),
              AllOf(HasSubstr("/nonexistent/dir/x.json"), HasSubstr("no such file")));
}

TEST(JsonValue, WriteJsonFileRoundTrips) {
  const auto dir = std::filesystem::temp_directory_path() / "lfd_json_test";
  std::filesystem::remove_all(dir);
  const auto file = dir / "sub" / "out.json";
  WriteJsonFile(file, nlohmann::json{{"x", 1.25}});
  EXPECT_DOUBLE_EQ(JsonValue::Load(file).Get("x").AsDouble(), 1.25);
  // No temporary files are left behind.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir / "sub")) ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lfd
