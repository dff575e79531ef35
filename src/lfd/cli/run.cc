#include <cstdio>

#include <opencv2/core.hpp>

#include "lfd/cli/commands.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/version.h"
#include "lfd/util/log.h"
#include "lfd/util/parallel.h"

namespace lfd::cli {

void RequireExtension(const std::string& option, const std::string& path, const std::string& extension) {
  if (!path.ends_with(extension)) {
    throw UsageError(option + ": expected a " + extension + " file name, got \"" + path + "\"");
  }
}

int Run(int argc, char** argv) {
  CLI::App app{"lfd: an engine for projection-based light field displays", "lfd"};
  app.set_version_flag("--version", std::string("lfd ") + LfdVersion());
  std::string command_line = "lfd";
  for (int i = 1; i < argc; ++i) command_line += std::string(" ") + argv[i];
  SetOutputMarkerCommand(command_line);
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand
  bool verbose = false, quiet = false;
  int threads = 0;
  app.add_flag("-v,--verbose", verbose, "Show debug messages and timings");
  app.add_flag("-q,--quiet", quiet, "Show only warnings and errors");
  app.add_option("--threads", threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  app.parse_complete_callback([&] {
    InitLogging(quiet ? Verbosity::kQuiet : verbose ? Verbosity::kVerbose : Verbosity::kNormal);
    SetNumThreads(threads);
  });

  AddDisplayCommands(app);
  AddRigCommands(app);
  AddSceneCommands(app);
  AddConvertCommand(app);
  AddReduceCommands(app);
  AddQualityCommand(app);
  AddEmulateCommands(app);
  AddStudyCommands(app);
  AddDemoCommand(app);
  AddRetargetCommands(app);
  AddClusterCommands(app);
  AddInteractCommands(app);
  AddGlCommands(app);
  AddServeCommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "lfd: error: %s\nRun 'lfd --help' (or 'lfd COMMAND --help') for usage.\n",
                 e.what());
    return 2;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "lfd: error: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "lfd: error: %s\n", e.what());
    return 1;
  } catch (const cv::Exception& e) {
    // OpenCV refusing what it was handed is bad input (a damaged image or video), not a bug
    // of lfd; the loaders name the file where they can, this names OpenCV's complaint.
    std::fprintf(stderr, "lfd: error: OpenCV refused the input: %s (in %s)\n", e.err.c_str(), e.func.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lfd: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace lfd::cli
