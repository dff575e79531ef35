#include "lfd/util/path_names.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "lfd/util/testing.h"

namespace lfd {
namespace {

using ::testing::HasSubstr;

TEST(PathNames, PlainNamesPass) {
  for (const char* name : {"cam000", "left camera", "a.png", "..hidden", "x..y", "ünïcode"}) {
    EXPECT_EQ(UnsafePathNameReason(name), "") << name;
  }
}

TEST(PathNames, NamesThatEscapeOrBreakAFolderAreRefused) {
  const std::vector<std::string> names = {"", ".", "..", "../../escape", "a/b", "/etc/passwd", "a\\b",
                                         std::string("a\0b", 3), "tab\there", std::string(201, 'x')};
  for (const std::string& name : names) {
    EXPECT_NE(UnsafePathNameReason(name), "") << name;
    const std::string message = testing::InputErrorMessage([&] { RequireSafePathName(name, "rig.json: cameras[0].name"); });
    EXPECT_THAT(message, HasSubstr("rig.json: cameras[0].name"));
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(PathNames, DuplicatesAreNamedByIndex) {
  RequireUniqueSafePathNames({"a", "b", "c"}, "layout.json: camera_names");
  const std::string message =
      testing::InputErrorMessage([] { RequireUniqueSafePathNames({"a", "b", "a"}, "layout.json: camera_names"); });
  EXPECT_THAT(message, HasSubstr("camera_names[2]"));
  EXPECT_THAT(message, HasSubstr("entry 0"));
  EXPECT_THAT(testing::InputErrorMessage([] { RequireUniqueSafePathNames({"a", "../x"}, "names"); }),
              HasSubstr("names[1]"));
}

}  // namespace
}  // namespace lfd
