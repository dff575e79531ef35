#include "lfd/util/json.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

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

// Issue 26 item 9: nlohmann's lexer took a NUL byte for the end of the input, so a document
// followed by "\0garbage" was accepted.
TEST(JsonValue, TrailingBytesOfAnyKindAreErrors) {
  const std::string nul(1, '\0');
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"a\": 1}" + nul + "garbage", "t.json:1:9: not valid JSON: a NUL byte"},
      {"{\"a\": 1}\n" + nul, "t.json:2:1: not valid JSON: a NUL byte"},
      {nul + "{\"a\": 1}", "t.json:1:1: not valid JSON: a NUL byte"},
      {"{\"a\": \"x" + nul + "y\"}", "t.json:1:9: not valid JSON: a NUL byte"},
      {"{\"a\": 1} garbage", "t.json:1:"},
      {"{\"a\": 1}{\"b\": 2}", "t.json:1:"},
      {"{\"a\": 1}\n]", "t.json:2:"},
  };
  for (const auto& c : cases) {  // not a structured binding: clang 14 cannot capture one
    EXPECT_THAT(InputErrorMessage([&] { JsonValue::Parse(c.first, "t.json"); }), HasSubstr(c.second)) << c.first;
  }
  // White space and comments after the document are not trailing bytes.
  EXPECT_EQ(JsonValue::Parse("{\"a\": 1}\n  // done\n/* end */\n", "t.json").Get("a").AsInt(), 1);
}

// Issue 26: a file of the bytes 0–255 said only ":1:1: unexpected end of input". Random bytes
// and every truncation of a document are InputErrors naming the file.
TEST(JsonValue, GarbageAndTruncationsNameTheFileAndWhatWasExpected) {
  std::string all_bytes;
  for (int b = 0; b < 256; ++b) all_bytes += static_cast<char>(b);
  EXPECT_THAT(InputErrorMessage([&] { JsonValue::Parse(all_bytes, "bytes.json"); }),
              AllOf(HasSubstr("bytes.json:1:1: not valid JSON: a NUL byte"), HasSubstr("expected JSON text")));
  std::string printable;  // the same without the NUL: the first stray byte is named
  for (int b = 1; b < 256; ++b) printable += static_cast<char>(b);
  EXPECT_THAT(InputErrorMessage([&] { JsonValue::Parse(printable, "bytes.json"); }),
              AllOf(HasSubstr("bytes.json:1:1: not valid JSON"), HasSubstr("syntax error")));
  std::mt19937 random(26);
  for (int trial = 0; trial < 500; ++trial) {
    std::string bytes(std::uniform_int_distribution<size_t>(0, 64)(random), '\0');
    for (char& c : bytes) c = static_cast<char>(random());
    if (trial % 2) bytes.insert(0, "{\"a\": ");
    try {
      JsonValue::Parse(bytes, "random.json");
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("random.json")) << trial;
    }
  }
  const std::string document = R"({"screen": {"width_mm": 1000, "height_mm": 600}, "list": [1, 2.5, "x", true, null]})";
  for (size_t n = 0; n < document.size(); ++n) {
    EXPECT_THAT(InputErrorMessage([&] { JsonValue::Parse(document.substr(0, n), "cut.json"); }),
                HasSubstr("cut.json:1:")) << n;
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
