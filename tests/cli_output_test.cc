// The output-folder rule (DESIGN.md "Reliability rules"), through the CLI, for every command
// that writes a folder: `--out DIR` goes into DIR only when DIR does not exist, is empty, or
// holds lfd's marker (.lfd-output); anything else is refused with exit 1, an error naming DIR,
// and nothing in it touched.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "tests/cli_fixture.h"

namespace {

using ::testing::HasSubstr;
using lfd::testing::Cli;
using lfd::testing::Result;
namespace fs = std::filesystem;

std::set<std::string> Listing(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(folder)) names.insert(e.path().lexically_relative(folder).string());
  return names;
}

std::string Slurp(const fs::path& file) {
  std::ifstream in(file);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class CliOutput : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    display_ = WriteFile("tiny.json", lfd::testing::kTinyDisplay);
    rig_ = WriteFile("tiny_rig.json", lfd::testing::kTinyRig);
  }

  // Checks every case of the rule for the command `args_before_out + " " + out_flag + " DIR"`.
  void CheckOutputFolderRule(const std::string& command) {
    SCOPED_TRACE(command);
    auto run = [&](const fs::path& out) { return Run(command + " " + out.string()); };

    // A folder holding a file lfd did not write: refused, nothing touched.
    const fs::path user = dir_ / "user_folder";
    fs::create_directories(user / "sub");
    std::ofstream(user / "notes.txt") << "not lfd's";
    std::ofstream(user / "sub" / "thesis.tex") << "mine";
    const std::set<std::string> before = Listing(user);
    const Result refused = run(user);
    EXPECT_EQ(refused.code, 1) << refused.err;
    EXPECT_THAT(refused.err, HasSubstr(user.string()));
    EXPECT_THAT(refused.err, HasSubstr("lfd did not write"));
    EXPECT_EQ(Listing(user), before);
    EXPECT_EQ(Slurp(user / "notes.txt"), "not lfd's");
    // Nothing is left beside it either (no staging folder).
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp-"))) << e.path();
    }

    // A file where the folder should go: refused, the file kept.
    const fs::path file = WriteFile("a_file", "data");
    const Result on_file = run(file);
    EXPECT_EQ(on_file.code, 1) << on_file.err;
    EXPECT_THAT(on_file.err, HasSubstr("not a folder"));
    EXPECT_EQ(Slurp(file), "data");

    // A new folder is written with the marker, which names the command.
    const fs::path fresh = dir_ / "fresh";
    const Result written = run(fresh);
    ASSERT_EQ(written.code, 0) << written.err;
    ASSERT_TRUE(fs::exists(fresh / ".lfd-output"));
    EXPECT_THAT(Slurp(fresh / ".lfd-output"), HasSubstr("command: lfd "));

    // lfd's own folder is replaced whole: a file left in it from before is gone.
    std::ofstream(fresh / "stale.png") << "old";
    const Result again = run(fresh);
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_FALSE(fs::exists(fresh / "stale.png"));
    EXPECT_TRUE(fs::exists(fresh / ".lfd-output"));

    // An empty folder is fine.
    const fs::path empty = dir_ / "empty";
    fs::create_directories(empty);
    const Result into_empty = run(empty);
    EXPECT_EQ(into_empty.code, 0) << into_empty.err;
    EXPECT_TRUE(fs::exists(empty / ".lfd-output"));

    fs::remove_all(user);
    fs::remove_all(fresh);
    fs::remove_all(empty);
    fs::remove(file);
  }

  // A capture of the layers scene by the tiny rig, and the tiny display's module images.
  void MakeInputs() {
    ASSERT_EQ(Run("scene render-rig --scene layers --rig " + rig_ + " --frames 1 --out " + capture()).code, 0);
    ASSERT_EQ(Run("scene render-display --scene layers --display " + display_ + " --out " + modules()).code, 0);
  }
  std::string capture() const { return (dir_ / "capture").string(); }
  std::string modules() const { return (dir_ / "modules").string(); }

  std::string display_, rig_;
};

TEST_F(CliOutput, RenderDisplay) { CheckOutputFolderRule("scene render-display --scene layers --display " + display_ + " --out"); }

TEST_F(CliOutput, RenderRig) { CheckOutputFolderRule("scene render-rig --scene layers --rig " + rig_ + " --frames 1 --out"); }

TEST_F(CliOutput, Convert) {
  MakeInputs();
  CheckOutputFolderRule("convert --method plain --display " + display_ + " --capture " + capture() + " --out");
}

TEST_F(CliOutput, ConvertAllInFocus) {
  MakeInputs();
  CheckOutputFolderRule("convert --method all-in-focus --display " + display_ + " --capture " + capture() + " --out");
  CheckOutputFolderRule("convert --method all-in-focus --display " + display_ + " --capture " + capture() + " --out " +
                        (dir_ / "images").string() + " --depth-out");
}

TEST_F(CliOutput, ReduceAnalyzeMasks) {
  CheckOutputFolderRule("reduce analyze --display " + display_ + " --rig " + rig_ + " --masks-out");
}

TEST_F(CliOutput, ReducePackAndUnpack) {
  MakeInputs();
  CheckOutputFolderRule("reduce pack --display " + display_ + " --capture " + capture() + " --out");
  const std::string packed = (dir_ / "packed").string();
  ASSERT_EQ(Run("reduce pack --display " + display_ + " --capture " + capture() + " --out " + packed).code, 0);
  CheckOutputFolderRule("reduce unpack " + packed + " --out");
}

TEST_F(CliOutput, EmulateSweepToAFolder) {
  MakeInputs();
  CheckOutputFolderRule("emulate --display " + display_ + " --modules " + modules() + " --sweep 2 --out");
}

TEST_F(CliOutput, Quality) {
  CheckOutputFolderRule("quality --display " + display_ + " --scene layers --rig " + rig_ +
                        " --eyes 1 --no-ssim --out");
}

// The demo is refused before any work (it would otherwise take most of a minute).
TEST_F(CliOutput, DemoRefusesAUserFolderAtOnce) {
  const fs::path user = dir_ / "home";
  fs::create_directories(user);
  std::ofstream(user / "notes.txt") << "not lfd's";
  const Result r = Run("demo --out " + user.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr(user.string()));
  EXPECT_EQ(Listing(user), std::set<std::string>{"notes.txt"});
  EXPECT_EQ(r.out, "");  // refused before the display summary was printed
}

}  // namespace
