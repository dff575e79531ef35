// The output-folder rule (DESIGN.md "Reliability rules"), through the CLI, for every command
// that writes a folder: `--out DIR` goes into DIR only when DIR does not exist, is empty, or
// holds lfd's marker (.lfd-output); anything else is refused with exit 1, an error naming DIR,
// and nothing in it touched.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>

#include "tests/cli_fixture.h"
#include "tests/cli_process.h"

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
    EXPECT_EQ(lfd::testing::FileText(user / "notes.txt"), "not lfd's");
    // Nothing is left beside it either (no staging folder).
    for (const auto& e : fs::directory_iterator(dir_)) {
      EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp-"))) << e.path();
    }

    // A file where the folder should go: refused, the file kept.
    const fs::path file = WriteFile("a_file", "data");
    const Result on_file = run(file);
    EXPECT_EQ(on_file.code, 1) << on_file.err;
    EXPECT_THAT(on_file.err, HasSubstr("not a folder"));
    EXPECT_EQ(lfd::testing::FileText(file), "data");

    // A new folder is written with the marker, which names the command.
    const fs::path fresh = dir_ / "fresh";
    const Result written = run(fresh);
    ASSERT_EQ(written.code, 0) << written.err;
    ASSERT_TRUE(fs::exists(fresh / ".lfd-output"));
    EXPECT_THAT(lfd::testing::FileText(fresh / ".lfd-output"), HasSubstr("\"command\": \"lfd "));

    // lfd's own folder is replaced whole when it holds only what its marker lists (a listed
    // file the user changed included) ...
    const std::set<std::string> written_files = Listing(fresh);
    const fs::path listed = dir_ / "fresh" / *std::find_if(written_files.begin(), written_files.end(), [&](const std::string& f) {
      return fs::is_regular_file(fresh / f) && f != ".lfd-output";
    });
    std::ofstream(listed) << "changed";
    const Result again = run(fresh);
    ASSERT_EQ(again.code, 0) << again.err;
    EXPECT_NE(lfd::testing::FileText(listed), "changed");
    EXPECT_TRUE(fs::exists(fresh / ".lfd-output"));
    // ... but a file the user dropped into it is never deleted (issue 26 item 2): refused by name.
    std::ofstream(fresh / "notes.txt") << "mine";
    const Result with_notes = run(fresh);
    EXPECT_EQ(with_notes.code, 1) << with_notes.err;
    EXPECT_THAT(with_notes.err, HasSubstr("notes.txt"));
    EXPECT_EQ(lfd::testing::FileText(fresh / "notes.txt"), "mine");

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

// Issue 26 item 1: `cp -a cap capcopy; lfd convert … --capture capcopy --out capcopy` exited 0
// and replaced the capture with module images. Every command refuses an output that is,
// contains or lies inside one of its inputs, before any work, and touches nothing.
TEST_F(CliOutput, AnOutputIsNeverAnInputInsideOneOrAroundOne) {
  MakeInputs();
  const std::set<std::string> capture_before = Listing(capture());
  const std::string convert = "convert --method plain --display " + display_ + " --capture " + capture() + " --modules 0:1 --out ";
  for (const std::string& out : {capture(), capture() + "/", capture() + "/frames/mods", dir_.string()}) {
    SCOPED_TRACE(out);
    const Result r = Run(convert + out);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("--out"));
    EXPECT_THAT(r.err, HasSubstr("an output is never an input"));
    if (out != dir_.string()) EXPECT_THAT(r.err, HasSubstr("--capture"));  // dir_ holds the display file too
    EXPECT_EQ(r.out, "");
  }
  EXPECT_EQ(Listing(capture()), capture_before);
  // The same through a symbolic link to the capture.
  fs::create_directory_symlink(capture(), dir_ / "alias");
  EXPECT_EQ(Run(convert + (dir_ / "alias").string()).code, 1);
  EXPECT_EQ(Listing(capture()), capture_before);
  // Module images into their own input folder; a file output onto its input; a display file.
  const std::set<std::string> modules_before = Listing(modules());
  const Result emulate = Run("emulate --display " + display_ + " --modules " + modules() + " --eye 0,0,400 --out " +
                             modules() + "/view.png");
  EXPECT_EQ(emulate.code, 1) << emulate.err;
  EXPECT_THAT(emulate.err, HasSubstr("lies inside the input"));
  EXPECT_EQ(Listing(modules()), modules_before);
  const fs::path png_input = WriteFile("plot.png", "a picture of the user's");
  const Result onto_png = Run("display plot " + png_input.string() + " --out " + png_input.string());
  EXPECT_EQ(onto_png.code, 1) << onto_png.err;
  EXPECT_THAT(onto_png.err, HasSubstr("is the input"));
  EXPECT_EQ(lfd::testing::FileText(png_input), "a picture of the user's");
  EXPECT_EQ(lfd::testing::FileText(display_), lfd::testing::kTinyDisplay);
  // A user's file named as a ZeroMQ ipc:// endpoint would be deleted by the bind.
  const fs::path notes = WriteFile("notes.txt", "mine");
  const Result ipc = Run("frontend --display " + display_ + " --capture " + capture() + " --endpoint ipc://" + notes.string());
  EXPECT_EQ(ipc.code, 1) << ipc.err;
  EXPECT_THAT(ipc.err, HasSubstr("is not a socket"));
  EXPECT_EQ(lfd::testing::FileText(notes), "mine");
  // Apart from its inputs it works.
  EXPECT_EQ(Run(convert + (dir_ / "converted").string()).code, 0);
}

// Issue 26 item 3: `render-display --out WORK` onto a viewer's work folder deleted its jobs and
// the user's captures; a command replaces only a folder of its own kind.
TEST_F(CliOutput, AFolderOfAnotherKindIsNeverReplaced) {
  MakeInputs();
  const std::set<std::string> capture_before = Listing(capture());
  const Result onto_capture = Run("scene render-display --scene layers --display " + display_ + " --out " + capture());
  EXPECT_EQ(onto_capture.code, 1) << onto_capture.err;
  EXPECT_THAT(onto_capture.err, HasSubstr("another kind"));
  EXPECT_THAT(onto_capture.err, HasSubstr("\"capture\""));
  EXPECT_EQ(Listing(capture()), capture_before);
  // Module images from a render and from a conversion are the same kind.
  EXPECT_EQ(Run("convert --method plain --display " + display_ + " --capture " + capture() + " --out " + modules()).code, 0);
}

// Issue 26 item 3 exactly: a viewer's work folder, with a capture the user put in it, and
// `render-display --out WORK`.
TEST_F(CliOutput, AViewersWorkFolderIsNeverReplaced) {
  MakeInputs();
  const fs::path work = dir_ / "work";
  {
    lfd::testing::Process server("serve --port 0 --work " + work.string(), dir_ / "serve.txt");
    ASSERT_TRUE(lfd::testing::WaitUntil([&] { return server.Out().find("http://") != std::string::npos; }))
        << server.Err();
    server.Signal(SIGTERM);
    ASSERT_EQ(server.WaitFor(60), 0);
  }
  fs::create_directories(work / "captures");
  fs::copy(capture(), work / "captures" / "mine", fs::copy_options::recursive);
  const std::set<std::string> before = Listing(work);
  const Result r = Run("scene render-display --scene layers --display " + display_ + " --out " + work.string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("\"viewer work folder\""));
  EXPECT_EQ(Listing(work), before);
  // The viewer itself takes it back, captures and all.
  lfd::testing::Process again("serve --port 0 --work " + work.string(), dir_ / "serve2.txt");
  EXPECT_TRUE(lfd::testing::WaitUntil([&] { return again.Out().find("http://") != std::string::npos; })) << again.Err();
  again.Signal(SIGINT);
  EXPECT_EQ(again.WaitFor(60), 0);
  EXPECT_TRUE(fs::exists(work / "captures" / "mine" / "capture.json"));
}

// `--out ''` rendered everything and then failed to move it into place: refused first.
TEST_F(CliOutput, AnEmptyOutputIsRefusedBeforeAnyWork) {
  for (const std::string& command : {"scene render-display --scene layers --display " + display_ + " --out ''",
                                     "scene render-view --scene layers --display " + display_ + " --eye 0,0,400 --out ''",
                                     "reduce analyze --display " + display_ + " --rig " + rig_ + " --masks-out ''"}) {
    SCOPED_TRACE(command);
    const Result r = Run(command);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("expected a path, got an empty string"));
    EXPECT_EQ(r.out, "");
  }
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp-")));
}

// Issue 26 item 4: SIGINT, SIGTERM or kill -9 of a render left `.X.tmp-PID-…` (up to 185 MB)
// forever. SIGINT and SIGTERM remove the run's staging; after kill -9 the next run into the
// same target removes it.
class CliInterrupt : public CliOutput {
 protected:
  // Starts a render of many modules into `out` and waits until its staging holds a module.
  std::unique_ptr<lfd::testing::Process> StartRender(const fs::path& out) {
    const std::string big_display = WriteFile("big.json", R"({"name": "big", "screen": {"width_mm": 160, "height_mm": 90},
      "modules": {"generate": {"count": 200, "resolution": [320, 180], "fov_deg": 40, "angular_resolution_deg": 0.1}},
      "observer": {"distance_mm": 400}, "nodes": {"modules_per_node": 8}})");
    auto p = std::make_unique<lfd::testing::Process>(
        "scene render-display --scene layers --display " + big_display + " --threads 1 --out " + out.string(), dir_ / "render.log");
    EXPECT_TRUE(lfd::testing::WaitUntil(
        [&] { return !StagingOf(out).empty() && fs::exists(StagingOf(out).front() / "module_000.png"); }, 120))
        << "no module image staged within 120 s: " << p->Err();
    return p;
  }
  std::vector<fs::path> StagingOf(const fs::path& out) {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(out.parent_path())) {
      if (e.path().filename().string().starts_with("." + out.filename().string() + ".tmp-")) found.push_back(e.path());
    }
    return found;
  }
};

TEST_F(CliInterrupt, SigintAndSigtermRemoveTheRunsStaging) {
  for (const int signal : {SIGTERM, SIGINT}) {
    SCOPED_TRACE(signal);
    const fs::path out = dir_ / "X";
    auto render = StartRender(out);
    ASSERT_EQ(StagingOf(out).size(), 1u);
    render->Signal(signal);
    EXPECT_EQ(render->WaitFor(60), -1);
    EXPECT_EQ(render->EndedBySignal(), signal);  // ended by that signal, as a shell expects
    EXPECT_EQ(StagingOf(out), std::vector<fs::path>{});
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(CliInterrupt, TheNextRunRemovesAKilledRunsStaging) {
  const fs::path out = dir_ / "X";
  auto render = StartRender(out);
  render->Kill();  // SIGKILL: no chance to clean up
  ASSERT_EQ(StagingOf(out).size(), 1u);
  const Result next = Run("scene render-display --scene layers --display " + display_ + " --out " + out.string());
  ASSERT_EQ(next.code, 0) << next.err;
  EXPECT_EQ(StagingOf(out), std::vector<fs::path>{});
  EXPECT_TRUE(fs::exists(out / "module_000.png"));
}

}  // namespace
