#pragma once
// The verbs of `lfd reduce` (display-aware data reduction, thesis 3.5–3.6), one function each,
// spread over reduce_command.cc (analyze, fov-study), reduce_encode_command.cc and
// reduce_pack_command.cc (pack, unpack).

#include <CLI/CLI.hpp>

#include "lfd/capture/rig.h"
#include "lfd/display/display.h"
#include "lfd/geometry/rigid3.h"
#include "lfd/lightfield/capture_frames.h"
#include "lfd/transmit/frame_packing.h"

namespace lfd::cli {

void AddReduceAnalyzeCommand(CLI::App& reduce);
void AddReduceFovStudyCommand(CLI::App& reduce);
void AddReduceEncodeCommand(CLI::App& reduce);
void AddReducePackCommand(CLI::App& reduce);
void AddReduceUnpackCommand(CLI::App& reduce);
void AddReduceRdStudyCommand(CLI::App& reduce);

// Where a capture's scene sits in the display: the capture's own placement, or (rig_matched)
// the rig stood on the display's observer line.
Sim3d CapturePlacement(const Display& display, const CaptureFolder& capture, bool rig_matched);

// "mask" or "bbox" (CLI11 has checked the spelling).
PackMode ParsePackMode(const std::string& mode);

}  // namespace lfd::cli
