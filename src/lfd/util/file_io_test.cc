#include "lfd/util/file_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "lfd/util/error.h"
#include "lfd/util/json.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

TEST(FileIo, ReadNamesMissingFileAndFolders) {
  EXPECT_THROW(ReadTextFile("/no/such/file.txt"), InputError);
  EXPECT_THROW(ReadTextFile(std::filesystem::temp_directory_path()), InputError);
}

class ReadTextFileTest : public testing::TempDirTest {};

// Issue 26 item 6: `lfd display info /dev/zero` grew to 3.6 GB in 4 s. Special files are
// refused before anything is read, and a file is bounded by its size and while it is read.
TEST_F(ReadTextFileTest, SpecialFilesAreRefusedAndSizesBounded) {
  using ::testing::AllOf;
  using ::testing::HasSubstr;
  EXPECT_THAT(testing::InputErrorMessage([] { ReadTextFile("/dev/zero"); }),
              AllOf(HasSubstr("/dev/zero: is a character device"), HasSubstr("regular files")));
  EXPECT_THAT(testing::InputErrorMessage([] { ReadTextFile("/dev/null"); }), HasSubstr("character device"));
  // Through a symbolic link, as a JSON file.
  std::filesystem::create_symlink("/dev/zero", dir_ / "zero.json");
  EXPECT_THAT(testing::InputErrorMessage([&] { JsonValue::Load(dir_ / "zero.json"); }),
              HasSubstr("zero.json: is a character device"));
  // A FIFO would block the open until something writes to it.
  ASSERT_EQ(mkfifo((dir_ / "pipe.json").c_str(), 0600), 0);
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadTextFile(dir_ / "pipe.json"); }), HasSubstr("pipe.json: is a FIFO"));
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadTextFile(dir_); }), HasSubstr("is a folder"));
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadTextFile(dir_ / "missing" / "x.json"); }), HasSubstr("no such file"));

  // Bounded by the size before reading: a sparse file one byte over the JSON bound.
  const auto big = dir_ / "big.json";
  std::ofstream(big).close();
  std::filesystem::resize_file(big, kJsonFileBound.max_bytes + 1);
  EXPECT_THAT(testing::InputErrorMessage([&] { JsonValue::Load(big); }),
              AllOf(HasSubstr("big.json: 67108865 bytes, more than the 67108864 bytes (64.0 MiB) a JSON file may have")));
  std::ofstream(dir_ / "eleven.txt") << "eleven byte";
  EXPECT_EQ(ReadTextFile(dir_ / "eleven.txt", {11, "a test file"}), "eleven byte");
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadTextFile(dir_ / "eleven.txt", {10, "a test file"}); }),
              HasSubstr("11 bytes, more than the 10 bytes (0.0 MiB) a test file may have"));
  // And while reading: /proc files say they are empty, then hold more (a file that grows).
  EXPECT_THAT(testing::InputErrorMessage([] { ReadTextFile("/proc/self/maps", {16, "a test file"}); }),
              HasSubstr("/proc/self/maps: grew past the 16 bytes"));
  EXPECT_FALSE(ReadTextFile("/proc/self/maps").empty());
}

// Paths read from files resolve inside their folder after "..", absolute paths and symbolic links.
TEST_F(ReadTextFileTest, ResolveInsideFolderRefusesEscapes) {
  using ::testing::HasSubstr;
  const auto folder = dir_ / "model";
  std::filesystem::create_directories(folder / "sub");
  std::ofstream(dir_ / "secret.txt") << "x";
  std::filesystem::create_symlink(dir_ / "secret.txt", folder / "link.txt");
  std::filesystem::create_symlink(folder / "sub", folder / "inner");
  EXPECT_EQ(ResolveInsideFolder(folder, "sub/../a.bin", "m.gltf: uri", "the model's folder"),
            std::filesystem::canonical(folder) / "a.bin");
  EXPECT_EQ(ResolveInsideFolder(folder / "", "inner/b.bin", "m.gltf: uri", "the model's folder"),
            std::filesystem::canonical(folder) / "sub" / "b.bin");
  EXPECT_EQ(ResolveInsideFolder(folder, (folder / "c.bin").string(), "m.gltf: uri", "the model's folder"),
            std::filesystem::canonical(folder) / "c.bin");
  for (const std::string reference : {"../secret.txt", "link.txt", "/etc/passwd", "sub/../../secret.txt", ".", "sub/.."}) {
    EXPECT_THAT(testing::InputErrorMessage([&] { ResolveInsideFolder(folder, reference, "m.gltf: uri", "the model's folder"); }),
                HasSubstr("m.gltf: uri: \"" + reference + "\" lies outside the model's folder"))
        << reference;
  }
  EXPECT_THAT(testing::InputErrorMessage([&] { ResolveInsideFolder(folder, "", "m.gltf: uri", "the model's folder"); }),
              HasSubstr("an empty path"));
  EXPECT_THAT(testing::InputErrorMessage([&] { ResolveInsideFolder(folder, std::string("a\0b", 3), "m.gltf: uri", "the model's folder"); }),
              HasSubstr("NUL byte"));
  EXPECT_TRUE(LiesInsideFolder(folder, folder / "x"));
  EXPECT_FALSE(LiesInsideFolder(folder, folder));
  EXPECT_FALSE(LiesInsideFolder(folder, dir_ / "modelx"));  // a sibling whose name starts alike
}

}  // namespace
}  // namespace lfd
