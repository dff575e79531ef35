#include "lfd/util/output_files.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/testing.h"

namespace lfd {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
constexpr std::string_view kKind = output_kind::kModuleImages;

class OutputFiles : public testing::TempDirTest {
 protected:
  // Writes `files` (relative names) into a staged `out` of `kind` and commits it.
  void WriteOutput(const fs::path& out, std::vector<std::string> files, std::string_view kind = kKind) {
    StagingFolder staging(out, kind);
    for (const std::string& f : files) WriteFileAtomic(staging.path() / f, "lfd's " + f);
    staging.Commit();
  }
  // No staging folder or temporary file is left in dir_.
  void ExpectNoStaging() {
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp-"))) << e.path();
    }
  }
  // A PID that belonged to a process that has ended (a child reaped at once).
  static pid_t DeadPid() {
    const pid_t child = fork();
    if (child == 0) _exit(0);
    waitpid(child, nullptr, 0);
    return child;
  }
};

TEST_F(OutputFiles, AtomicWriteReplacesAndKeepsOldOnFailure) {
  const auto file = dir_ / "a.txt";
  WriteFileAtomic(file, "first");
  EXPECT_EQ(ReadTextFile(file), "first");
  WriteFileAtomic(file, "second");
  EXPECT_EQ(ReadTextFile(file), "second");
  if (geteuid() != 0) {  // root ignores permission bits
    chmod(dir_.c_str(), 0500);
    EXPECT_THROW(WriteFileAtomic(file, "third"), InputError);
    chmod(dir_.c_str(), 0700);
    EXPECT_EQ(ReadTextFile(file), "second");
  }
  // A target whose parent is a file cannot be written; the error names it.
  EXPECT_THAT(testing::InputErrorMessage([&] { WriteFileAtomic(file / "child.txt", "x"); }), HasSubstr("child.txt"));
  EXPECT_THAT(testing::InputErrorMessage([&] { WriteFileAtomic("", "x"); }), HasSubstr("expected a file name"));
  EXPECT_EQ(ReadTextFile(file), "second");
  ExpectNoStaging();
}

TEST_F(OutputFiles, TheMarkerListsEveryFileAndTheKind) {
  const fs::path out = dir_ / "out";
  WriteOutput(out, {"a.png", "sub/b.png"});
  const nlohmann::json marker = nlohmann::json::parse(ReadTextFile(out / kOutputMarkerName));
  EXPECT_EQ(marker["kind"], std::string(kKind));
  EXPECT_EQ(marker["files"], nlohmann::json({"a.png", "sub/", "sub/b.png"}));
  EXPECT_THAT(marker["written_by"].get<std::string>(), HasSubstr("lfd "));
  // Its own folder of its own kind is replaced whole.
  WriteOutput(out, {"c.png"});
  EXPECT_FALSE(fs::exists(out / "a.png"));
  EXPECT_FALSE(fs::exists(out / "sub"));
  EXPECT_EQ(ReadTextFile(out / "c.png"), "lfd's c.png");
  ExpectNoStaging();
}

// Issue 26 item 2: a user's notes.txt and mydata/ dropped into a folder lfd wrote were deleted
// by the next run into it. Now the run refuses, names the first foreign file and touches nothing.
TEST_F(OutputFiles, AUsersFileInsideAnLfdFolderIsNeverDeleted) {
  const fs::path out = dir_ / "out";
  WriteOutput(out, {"module_000.png"});
  WriteFileAtomic(out / "notes.txt", "mine");
  std::string error = testing::InputErrorMessage([&] { WriteOutput(out, {"module_000.png"}); });
  EXPECT_THAT(error, HasSubstr(out.string()));
  EXPECT_THAT(error, HasSubstr("notes.txt"));
  EXPECT_THAT(error, HasSubstr("lfd did not write"));
  EXPECT_EQ(ReadTextFile(out / "notes.txt"), "mine");
  EXPECT_EQ(ReadTextFile(out / "module_000.png"), "lfd's module_000.png");

  fs::remove(out / "notes.txt");
  fs::create_directories(out / "mydata");
  error = testing::InputErrorMessage([&] { WriteOutput(out, {"module_000.png"}); });
  EXPECT_THAT(error, HasSubstr("mydata/"));
  EXPECT_TRUE(fs::is_directory(out / "mydata"));
  // A file the user put inside a folder lfd wrote counts as well.
  fs::remove(out / "mydata");
  WriteOutput(out, {"sub/module_000.png"});
  WriteFileAtomic(out / "sub" / "thesis.tex", "mine");
  EXPECT_THAT(testing::InputErrorMessage([&] { WriteOutput(out, {"x.png"}); }), HasSubstr("sub/thesis.tex"));
  EXPECT_EQ(ReadTextFile(out / "sub" / "thesis.tex"), "mine");
  ExpectNoStaging();
}

// A file dropped in while the output is being made is found at commit time, and kept.
TEST_F(OutputFiles, AFileDroppedInDuringTheRunIsKept) {
  const fs::path out = dir_ / "out";
  WriteOutput(out, {"a.png"});
  {
    StagingFolder staging(out, kKind);
    WriteFileAtomic(out / "notes.txt", "mine");
    EXPECT_THAT(testing::InputErrorMessage([&] { staging.Commit(); }), HasSubstr("notes.txt"));
  }
  EXPECT_EQ(ReadTextFile(out / "notes.txt"), "mine");
  EXPECT_EQ(ReadTextFile(out / "a.png"), "lfd's a.png");
  // A folder that appears while the output is made, holding a user's file, is kept too.
  const fs::path later = dir_ / "later";
  {
    StagingFolder staging(later, kKind);
    fs::create_directories(later);
    WriteFileAtomic(later / "notes.txt", "mine");
    EXPECT_THAT(testing::InputErrorMessage([&] { staging.Commit(); }), HasSubstr("lfd did not write"));
  }
  EXPECT_EQ(ReadTextFile(later / "notes.txt"), "mine");
  ExpectNoStaging();
}

// Issue 26 item 3: render-display --out WORK deleted a viewer's work folder (its jobs and the
// user's captures). A command replaces only a folder of its own kind.
TEST_F(OutputFiles, AFolderOfAnotherKindIsNeverReplaced) {
  const fs::path capture = dir_ / "capture";
  WriteOutput(capture, {"rig.json"}, output_kind::kCapture);
  const std::string error = testing::InputErrorMessage([&] { WriteOutput(capture, {"module_000.png"}); });
  EXPECT_THAT(error, HasSubstr("another kind"));
  EXPECT_THAT(error, HasSubstr("\"capture\""));
  EXPECT_THAT(error, HasSubstr("\"module images\""));
  EXPECT_EQ(ReadTextFile(capture / "rig.json"), "lfd's rig.json");

  const fs::path work = dir_ / "work";
  ClaimWorkFolder(work, output_kind::kViewerWork);
  fs::create_directories(work / "captures" / "mine");
  WriteFileAtomic(work / "captures" / "mine" / "capture.json", "{}");
  EXPECT_THAT(testing::InputErrorMessage([&] { WriteOutput(work, {"module_000.png"}); }), HasSubstr("another kind"));
  EXPECT_TRUE(fs::exists(work / "captures" / "mine" / "capture.json"));
  // The viewer takes its own work folder back, with the user's captures in it.
  ClaimWorkFolder(work, output_kind::kViewerWork);
  EXPECT_TRUE(fs::exists(work / "captures" / "mine" / "capture.json"));
  // But not a folder of module images, nor a user's folder.
  EXPECT_THAT(testing::InputErrorMessage([&] { ClaimWorkFolder(capture, output_kind::kViewerWork); }),
              HasSubstr("another kind"));
  fs::create_directories(dir_ / "user");
  WriteFileAtomic(dir_ / "user" / "notes.txt", "mine");
  EXPECT_THAT(testing::InputErrorMessage([&] { ClaimWorkFolder(dir_ / "user", output_kind::kViewerWork); }),
              HasSubstr("lfd did not write"));
  ExpectNoStaging();
}

TEST_F(OutputFiles, UsersFoldersFilesLinksAndOldMarkersAreRefused) {
  const fs::path user = dir_ / "user";
  fs::create_directories(user);
  WriteFileAtomic(user / "notes.txt", "mine");
  EXPECT_THAT(testing::InputErrorMessage([&] { StagingFolder s(user, kKind); }), HasSubstr("lfd did not write"));
  // A marker as lfd wrote them before they listed their files: lfd cannot tell its files.
  const fs::path old = dir_ / "old";
  fs::create_directories(old);
  WriteFileAtomic(old / kOutputMarkerName, "written by lfd 0.1.0\ncommand: lfd scene render-display\n");
  WriteFileAtomic(old / "module_000.png", "png");
  EXPECT_THAT(testing::InputErrorMessage([&] { StagingFolder s(old, kKind); }), HasSubstr("without the list"));
  EXPECT_EQ(ReadTextFile(old / "module_000.png"), "png");
  WriteFileAtomic(dir_ / "file", "data");
  EXPECT_THAT(testing::InputErrorMessage([&] { StagingFolder s(dir_ / "file", kKind); }), HasSubstr("not a folder"));
  EXPECT_EQ(ReadTextFile(dir_ / "file"), "data");
  fs::create_directory_symlink(user, dir_ / "link");
  EXPECT_THAT(testing::InputErrorMessage([&] { StagingFolder s(dir_ / "link", kKind); }), HasSubstr("symbolic link"));
  EXPECT_THAT(testing::InputErrorMessage([&] { StagingFolder s("", kKind); }), HasSubstr("expected a path"));
  // An empty folder and a trailing slash are fine.
  fs::create_directories(dir_ / "empty");
  WriteOutput(dir_ / "empty/", {"a.png"});
  EXPECT_TRUE(fs::exists(dir_ / "empty" / "a.png"));
  EXPECT_EQ(ReadTextFile(user / "notes.txt"), "mine");
  ExpectNoStaging();
}

// Issue 26 item 1: `convert --capture capcopy --out capcopy` deleted the capture.
TEST_F(OutputFiles, AnOutputIsNeverAnInputInsideOneOrAroundOne) {
  const fs::path capture = dir_ / "cap";
  fs::create_directories(capture / "frames");
  WriteFileAtomic(capture / "rig.json", "{}");
  const std::vector<NamedPath> inputs = {{"--capture", capture}, {"--display", dir_ / "no_such.json"}};
  auto refusal = [&](const fs::path& out) {
    return testing::InputErrorMessage([&] { RequireOutputApartFromInputs({"--out", out}, inputs); });
  };
  EXPECT_THAT(refusal(capture), HasSubstr("is the input"));
  EXPECT_THAT(refusal(dir_ / "cap" / ".." / "cap/"), HasSubstr("is the input"));
  EXPECT_THAT(refusal(capture / "frames" / "mods"), HasSubstr("lies inside the input"));
  EXPECT_THAT(refusal(dir_), HasSubstr("contains the input"));
  EXPECT_THAT(refusal(capture), HasSubstr("--capture"));
  fs::create_directory_symlink(capture, dir_ / "alias");
  EXPECT_THAT(refusal(dir_ / "alias"), HasSubstr("is the input"));
  EXPECT_THAT(refusal(""), HasSubstr("expected a path"));
  // A file input: the same file is refused, a sibling is not.
  const std::vector<NamedPath> file_input = {{"--display", capture / "rig.json"}};
  EXPECT_THROW(RequireOutputApartFromInputs({"--out", capture / "rig.json"}, file_input), InputError);
  EXPECT_NO_THROW(RequireOutputApartFromInputs({"--out", capture / "other.json"}, file_input));
  EXPECT_NO_THROW(RequireOutputApartFromInputs({"--out", dir_ / "mods"}, inputs));
  EXPECT_NO_THROW(RequireOutputApartFromInputs({"--out", dir_ / "cap2"}, inputs));  // a name sharing a prefix
}

// Issue 26 item 4: kill -9 left `.X.tmp-PID-…` forever. The next run into X removes the
// staging of dead lfd processes, and only those.
TEST_F(OutputFiles, TheNextRunRemovesStaleStagingOfDeadProcessesOnly) {
  const fs::path out = dir_ / "X";
  WriteOutput(out, {"a.png"});
  auto staging_folder = [&](const std::string& name, bool marked) {
    fs::create_directories(dir_ / name / "frames");
    WriteFileAtomic(dir_ / name / "frames" / "big.png", "a staged module image");
    if (marked) {
      WriteFileAtomic(dir_ / name / kOutputMarkerName,
                      nlohmann::json({{"kind", kKind}, {"files", {"frames/", "frames/big.png"}}}).dump());
    }
    return dir_ / name;
  };
  const pid_t dead = DeadPid();
  const fs::path stale = staging_folder(fmt::format(".X.tmp-{}-1a2b3c4d", dead), true);
  const fs::path stale_old = staging_folder(fmt::format(".X.tmp-{}-1a2b3c4d.old", dead), true);
  const fs::path old_with_notes = staging_folder(fmt::format(".X.tmp-{}-2a2b3c4d.old", dead), true);
  WriteFileAtomic(old_with_notes / "notes.txt", "mine");  // dropped in before the commit died
  const fs::path stale_file = dir_ / fmt::format(".X.tmp-{}-0000ab99.mp4", dead);
  WriteFileAtomic(stale_file, "half a video");
  fs::create_directories(dir_ / fmt::format(".X.tmp-{}-3a2b3c4d", dead) / "sub");  // raced by an interrupt: no file
  const fs::path alive = staging_folder(fmt::format(".X.tmp-{}-1a2b3c4d", getppid()), true);
  const fs::path unmarked = staging_folder(fmt::format(".X.tmp-{}-5e5e5e5e", dead), false);
  const fs::path other_target = staging_folder(fmt::format(".Y.tmp-{}-5e5e5e5e", dead), true);
  const fs::path users = staging_folder(fmt::format(".X.tmp-{}-backup", dead), true);
  const fs::path longer = staging_folder(fmt::format(".X.tmp-{}-deadbeef00", dead), true);
  WriteOutput(out, {"a.png"});
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(stale_old));
  EXPECT_FALSE(fs::exists(stale_file));
  EXPECT_FALSE(fs::exists(dir_ / fmt::format(".X.tmp-{}-3a2b3c4d", dead)));
  EXPECT_EQ(ReadTextFile(old_with_notes / "notes.txt"), "mine");  // never deleted
  EXPECT_TRUE(fs::exists(alive / "frames" / "big.png"));         // its process runs
  EXPECT_TRUE(fs::exists(unmarked / "frames" / "big.png"));      // holds files, no marker
  EXPECT_TRUE(fs::exists(other_target / "frames" / "big.png"));  // another target's
  EXPECT_TRUE(fs::exists(users / "frames" / "big.png"));         // not lfd's name pattern
  EXPECT_TRUE(fs::exists(longer / "frames" / "big.png"));        // nor this
  EXPECT_EQ(RemoveStaleStagingBeside(out), 0);
}

// A commit killed after moving the previous output aside: the next run puts it back.
TEST_F(OutputFiles, APreviousOutputMovedAsideByADeadCommitIsPutBack) {
  const fs::path out = dir_ / "X";
  WriteOutput(out, {"a.png"});
  const fs::path aside = dir_ / fmt::format(".X.tmp-{}-1a2b3c4d.old", DeadPid());
  fs::rename(out, aside);
  RemoveStaleStagingBeside(out);
  EXPECT_EQ(ReadTextFile(out / "a.png"), "lfd's a.png");
  EXPECT_FALSE(fs::exists(aside));
}

// What SIGINT and SIGTERM call: this process's staging folders and temporary files go.
TEST_F(OutputFiles, RemoveActiveStagingRemovesThisRunsStaging) {
  StagingFolder staging(dir_ / "out", kKind);
  WriteFileAtomic(staging.path() / "module_000.png", "png");
  const fs::path temporary = TemporaryPathBeside(dir_ / "video.mp4", ".mp4");
  WriteFileAtomic(dir_ / "kept.txt", "kept");  // finished: not staging any more
  std::ofstream(temporary) << "half";
  ASSERT_TRUE(fs::exists(staging.path()));
  RemoveActiveStaging();
  EXPECT_FALSE(fs::exists(staging.path()));
  EXPECT_FALSE(fs::exists(temporary));
  EXPECT_EQ(ReadTextFile(dir_ / "kept.txt"), "kept");
  ExpectNoStaging();
}

// The demo stages its folder and commits folders inside the staging: the outer marker lists
// what the inner ones hold, so the whole report can be replaced by the next demo.
TEST_F(OutputFiles, NestedOutputsAreListedByTheOuterMarker) {
  const fs::path out = dir_ / "demo";
  for (int run = 0; run < 2; ++run) {
    StagingFolder outer(out, output_kind::kDemo);
    WriteOutput(outer.path() / "converted", {"module_000.png"});
    WriteFileAtomic(outer.path() / "index.html", "<html>");
    outer.Commit();
  }
  EXPECT_TRUE(fs::exists(out / "converted" / "module_000.png"));
  EXPECT_TRUE(fs::exists(out / "converted" / kOutputMarkerName));
  ExpectNoStaging();
}

}  // namespace
}  // namespace lfd
