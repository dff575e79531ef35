#pragma once
// `--retarget MODE|FILE.json` and `--retarget-options FILE` for the commands that take them
// (scene render-display / render-view, convert, retarget analyze, the study and the demo);
// what they mean is lfd/emulate/scene_retarget.h.

#include <string>

#include <CLI/CLI.hpp>

#include "lfd/emulate/scene_retarget.h"

namespace lfd::cli {

// Adds --retarget MODE|FILE.json and --retarget-options FILE to a subcommand.
void AddRetargetOptions(CLI::App* command, std::string* retarget, std::string* options_file);

}  // namespace lfd::cli
