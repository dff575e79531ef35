#include <cstdio>

#include <opencv2/core.hpp>

#include "lfd/cli/commands.h"
#include "lfd/cli/interrupts.h"
#include "lfd/cli/output_checks.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"
#include "lfd/util/version.h"
#include "lfd/util/log.h"
#include "lfd/util/parallel.h"

namespace lfd::cli {

void RequireExtension(const std::string& option, const std::string& path, const std::string& extension) {
  if (!path.ends_with(extension)) {
    throw UsageError(option + ": expected a " + extension + " file name, got \"" + path + "\"");
  }
}

namespace {

// The option of that name on the command line's chain of subcommands, or null.
const CLI::Option* GivenOption(const CLI::App& app, const std::string& name) {
  for (const CLI::Option* o : app.get_options()) {
    if (o->get_name() == name && o->count() > 0) return o;
  }
  for (const CLI::App* sub : app.get_subcommands()) {
    if (const CLI::Option* o = GivenOption(*sub, name)) return o;
  }
  return nullptr;
}

// CLI11 says only "Could not convert: --count = 1e99"; say what was expected.
std::string ExplainConversionError(const CLI::App& app, const CLI::ConversionError& e) {
  const std::string message = e.what(), prefix = "Could not convert: ";
  const size_t equals = message.find(" = ");
  if (!message.starts_with(prefix) || equals == std::string::npos) return message;
  const std::string name = message.substr(prefix.size(), equals - prefix.size());
  const std::string value = message.substr(equals + 3);
  const CLI::Option* option = GivenOption(app, name);
  const std::string type = option ? option->get_type_name() : "";
  const bool integer = type.starts_with("INT") || type.starts_with("UINT");
  const bool digits = !value.empty() && value.find_first_not_of("0123456789", value[0] == '-' || value[0] == '+') == std::string::npos;
  const std::string expected = integer && digits ? "within the range of this option's integer type"
                               : type.starts_with("UINT")  ? "a whole number ≥ 0 (digits only: no sign, fraction or exponent)"
                               : type.starts_with("INT")   ? "a whole number (digits only: no fraction or exponent)"
                               : type.starts_with("FLOAT") ? "a number"
                                                           : "a value of type " + (type.empty() ? "?" : type);
  return fmt::format("{}: \"{}\" is not {}{}", name, value, expected,
                     option && !option->get_description().empty() ? "; the option: " + option->get_description() : "");
}

}  // namespace

int Run(int argc, char** argv) {
  InstallInterruptHandling();  // before any thread starts, so that all inherit the blocked signals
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
    CheckOutputsAgainstInputs(app);  // before any command's work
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
  } catch (const CLI::ConversionError& e) {
    std::fprintf(stderr, "lfd: error: %s\nRun 'lfd --help' (or 'lfd COMMAND --help') for usage.\n",
                 ExplainConversionError(app, e).c_str());
    return 2;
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
