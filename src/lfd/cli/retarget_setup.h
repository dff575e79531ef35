#pragma once
// `--retarget MODE|FILE.json` and `--retarget-options FILE` for the commands that take them
// (scene render-display / render-view, convert, retarget analyze, the study and the demo);
// what they mean is lfd/emulate/scene_retarget.h.

#include <string>

#include <CLI/CLI.hpp>

#include "lfd/cluster/live_run.h"
#include "lfd/emulate/scene_retarget.h"
#include "lfd/lightfield/capture_frames.h"

namespace lfd::cli {

// Adds --retarget MODE|FILE.json and --retarget-options FILE to a subcommand.
void AddRetargetOptions(CLI::App* command, std::string* retarget, std::string* options_file);

// The front end's retargeting for `--retarget` (all-in-focus nodes: lfd frontend, lfd cluster
// run, the demo's live run): a function per frame from the cameras; the capture is then placed
// by the function's placement (`display_from_world`) for every node.
FrontEndRetarget FrontEndRetargetOf(const RetargetChoice& choice, const Display& display, const CaptureFolder& capture,
                                    const std::string& capture_name, const DepthSweepOptions& sweep,
                                    Sim3d* display_from_world);

}  // namespace lfd::cli
