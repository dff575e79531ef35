#pragma once
// Checks every command gets before its work starts, from its parsed options alone
// (DESIGN.md "Reliability rules"): no output option is empty, and no output is an input, inside
// one or around one (issue 26: `convert --capture cap --out cap` deleted the capture).

#include <CLI/CLI.hpp>

namespace lfd::cli {

// True for the options that name what a command writes: --out, --…-out, --work, --record,
// --picture, --window-capture, --table (written when it does not exist, read when it does).
bool IsOutputOption(const CLI::Option& option);

// For the subcommand chain `app` selected: every output option given is a non-empty path
// (UsageError otherwise), apart from every path the other options and positionals name that
// exists (InputError naming both, lfd/util/output_files.h RequireOutputApartFromInputs); and no
// ipc:// endpoint names an existing file that is not a socket (ZeroMQ deletes it to bind).
void CheckOutputsAgainstInputs(const CLI::App& app);

}  // namespace lfd::cli
