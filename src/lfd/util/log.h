#pragma once
// Logging goes to stderr through spdlog; stdout is kept for a command's results so that they
// can be piped (e.g. `lfd display info lfd72 --json | jq`).

#include <spdlog/spdlog.h>

namespace lfd {

enum class Verbosity { kQuiet, kNormal, kVerbose };

// Sets up the stderr logger: kQuiet shows warnings and errors, kNormal info and up, kVerbose
// debug and up. Safe to call more than once.
void InitLogging(Verbosity verbosity);

}  // namespace lfd
