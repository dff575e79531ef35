#include "lfd/cli/output_checks.h"

#include <filesystem>
#include <string>
#include <vector>

#include "lfd/cli/commands.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"

namespace lfd::cli {
namespace {

// What the user gave the option, or the default it shows in --help when not given.
std::vector<std::string> ValuesOf(const CLI::Option& option) {
  if (option.count() > 0) return option.results();
  if (!option.get_default_str().empty()) return {option.get_default_str()};
  return {};
}

// ZeroMQ's ipc:// transport removes whatever is at the path before it binds there: a
// user's file named as an endpoint would be deleted.
void RequireIpcEndpointIsNoFile(const std::string& option, const std::string& value) {
  if (!value.starts_with("ipc://")) return;
  const std::filesystem::path path = value.substr(6);
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::symlink_status(path, ec);
  if (ec || status.type() == std::filesystem::file_type::not_found ||
      status.type() == std::filesystem::file_type::socket) {
    return;
  }
  ThrowInputError("{} {}: {} exists and is not a socket; ZeroMQ would delete it to bind there. Choose another path",
                  option, value, path.string());
}

std::string NameOf(const CLI::Option& option) {
  return option.get_positional() ? option.get_name(/*positional=*/true) : option.get_name();
}

}  // namespace

bool IsOutputOption(const CLI::Option& option) {
  if (option.get_positional()) return false;
  const std::string name = option.get_name();
  return name == "--out" || name.ends_with("-out") || name == "--work" || name == "--record" ||
         name == "--picture" || name == "--window-capture" || name == "--table";
}

void CheckOutputsAgainstInputs(const CLI::App& app) {
  std::vector<NamedPath> outputs, inputs;
  for (const CLI::App* a = &app; a;) {
    for (const CLI::Option* option : a->get_options()) {
      if (option->get_type_size() == 0) continue;  // a flag
      for (const std::string& value : ValuesOf(*option)) {
        // convert --table reads a table that exists and writes one that does not.
        std::error_code ec;
        const bool output = IsOutputOption(*option) && !(option->get_name() == "--table" && std::filesystem::exists(value, ec));
        if (output && value.empty()) {
          throw UsageError(NameOf(*option) + ": expected a path, got an empty string");
        }
        RequireIpcEndpointIsNoFile(NameOf(*option), value);
        (output ? outputs : inputs).push_back({NameOf(*option), value});
      }
    }
    const std::vector<CLI::App*> chosen = a->get_subcommands();  // the ones on the command line
    a = chosen.empty() ? nullptr : chosen.front();
  }
  for (const NamedPath& output : outputs) RequireOutputApartFromInputs(output, inputs);
}

}  // namespace lfd::cli
