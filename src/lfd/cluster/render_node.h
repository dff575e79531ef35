#pragma once
// A render node's work per frame (thesis 2.5, 4.5.2): decode the multiview frame of a frame
// message and convert the node's own modules. Plain conversion here (the conversion table is
// built once, at start); the node process around it (lfd node) subscribes, presents and counts.

#include <chrono>
#include <memory>
#include <string>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/cluster/stream_coding.h"
#include "lfd/display/display.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/all_in_focus.h"
#include "lfd/lightfield/plain_converter.h"

namespace lfd {

// Where one frame's time went (seconds).
struct NodeFrameTimings {
  double decode_s = 0.0, convert_s = 0.0;
};

struct RenderNodeOptions {
  // All-in-focus conversion (lightfield/all_in_focus.h: depth along every ray, thesis 4.5.2)
  // instead of plain; it reads whole cameras, so its front end sends them (reduce none).
  bool all_in_focus = false;
  AllInFocusOptions all_in_focus_options;
  // display_from_world is the placed frame of the front end's retargeting (PlacedFromWorld):
  // frames carrying a retargeting function are converted through it (all-in-focus only).
  bool placed_for_retarget = false;
};

class RenderNode {
 public:
  // Node `node` of `display` (Display::ModulesOfNode); the rig and its placement in the display.
  RenderNode(const Display& display, int node, const Rig& rig, const Sim3d& display_from_world,
             const RenderNodeOptions& options = {});
  ~RenderNode();

  // The node's module images for one frame, in module order; nullopt while an H.264 stream
  // waits for its keyframe (StreamDecoder). InputError naming the frame when the message does
  // not hold the rig's cameras.
  std::optional<std::vector<cv::Mat>> Render(const FrameMessage& message, NodeFrameTimings* timings = nullptr);
  // A frame the node passes over (it fell behind): decoded only where the stream needs every
  // frame (H.264).
  void Absorb(const FrameMessage& message) { decoder_.Absorb(message); }
  const StreamDecoder& decoder() const { return decoder_; }

  int first_module() const { return first_; }
  int last_module() const { return last_; }
  uint64_t retargeted() const { return retargeted_; }  // frames converted through a received function

 private:
  const Display& display_;
  const Rig& rig_;
  int first_ = 0, last_ = 0;
  std::optional<ConversionTable> table_;
  std::optional<GatherPlan> plan_;
  RenderNodeOptions options_;
  std::unique_ptr<AllInFocusConverter> all_in_focus_;
  std::string retarget_json_;  // the function the converter holds
  uint64_t retargeted_ = 0;
  StreamDecoder decoder_;
};

}  // namespace lfd
