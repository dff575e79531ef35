#include "lfd/util/file_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lfd/util/error.h"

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

}  // namespace
}  // namespace lfd
