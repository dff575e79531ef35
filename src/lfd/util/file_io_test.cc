#include "lfd/util/file_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lfd/util/error.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

TEST(FileIo, AtomicWriteReplacesAndKeepsOldOnFailure) {
  const auto dir = std::filesystem::temp_directory_path() / "lfd_file_io_test";
  std::filesystem::remove_all(dir);
  const auto file = dir / "a.txt";
  WriteFileAtomic(file, "first");
  EXPECT_EQ(ReadTextFile(file), "first");
  WriteFileAtomic(file, "second");
  EXPECT_EQ(ReadTextFile(file), "second");
  if (geteuid() != 0) {  // root ignores permission bits
    chmod(dir.c_str(), 0500);
    EXPECT_THROW(WriteFileAtomic(file, "third"), InputError);
    chmod(dir.c_str(), 0700);
    EXPECT_EQ(ReadTextFile(file), "second");
  }
  // A target whose parent is a file cannot be written; the error names it.
  try {
    WriteFileAtomic(file / "child.txt", "x");
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("child.txt"), std::string::npos);
  }
  EXPECT_EQ(ReadTextFile(file), "second");
  std::filesystem::remove_all(dir);
}

TEST(FileIo, ReadNamesMissingFileAndFolders) {
  EXPECT_THROW(ReadTextFile("/no/such/file.txt"), InputError);
  EXPECT_THROW(ReadTextFile(std::filesystem::temp_directory_path()), InputError);
}

class StagingFolderTest : public testing::TempDirTest {};

// dir_: a fresh folder of this test's own (TempDirTest), removed after it.
TEST_F(StagingFolderTest, ReplacesOnlyWhatLfdWrote) {
  const auto& dir = dir_;
  const auto out = dir / "out";
  auto write = [&](const char* contents) {
    StagingFolder staging(out);
    WriteFileAtomic(staging.path() / "result.txt", contents);
    staging.Commit();
  };
  write("one");
  EXPECT_EQ(ReadTextFile(out / "result.txt"), "one");
  EXPECT_THAT(ReadTextFile(out / kOutputMarkerName), ::testing::HasSubstr("written by lfd"));
  write("two");  // its own folder: replaced
  EXPECT_EQ(ReadTextFile(out / "result.txt"), "two");

  // The user's folder: refused at once, and again at Commit if it appears meanwhile.
  const auto user = dir / "user";
  std::filesystem::create_directories(user);
  WriteFileAtomic(user / "notes.txt", "mine");
  EXPECT_THAT(testing::InputErrorMessage([&] { StagingFolder s(user); }), ::testing::HasSubstr("lfd did not write"));
  const auto later = dir / "later";
  {
    StagingFolder staging(later);
    std::filesystem::create_directories(later);
    WriteFileAtomic(later / "notes.txt", "mine");
    EXPECT_THAT(testing::InputErrorMessage([&] { staging.Commit(); }), ::testing::HasSubstr("lfd did not write"));
  }
  EXPECT_EQ(ReadTextFile(later / "notes.txt"), "mine");
  EXPECT_EQ(ReadTextFile(user / "notes.txt"), "mine");
  // A file in the way: refused, kept.
  WriteFileAtomic(dir / "file", "data");
  EXPECT_THAT(testing::InputErrorMessage([&] { StagingFolder s(dir / "file"); }), ::testing::HasSubstr("not a folder"));
  EXPECT_EQ(ReadTextFile(dir / "file"), "data");
  // Nothing is left behind by the refusals (no staging folders).
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

}  // namespace
}  // namespace lfd
