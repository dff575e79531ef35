#include "lfd/cluster/render_node.h"

#include <fmt/format.h>

#include "lfd/display/depth_retarget.h"
#include "lfd/util/error.h"
#include "lfd/util/json.h"
#include "lfd/util/timer.h"

namespace lfd {

RenderNode::RenderNode(const Display& display, int node, const Rig& rig, const Sim3d& display_from_world,
                       const RenderNodeOptions& options)
    : display_(display), rig_(rig), options_(options), decoder_(rig) {
  LFD_REQUIRE(node >= 0 && node < display.num_nodes(), "--node {}: display {} has nodes 0…{}", node, display.name(),
              display.num_nodes() - 1);
  LFD_REQUIRE(!options.placed_for_retarget || options.all_in_focus,
              "render node: a retargeting placement needs all-in-focus conversion");
  std::tie(first_, last_) = display.ModulesOfNode(node);
  if (options.all_in_focus) {
    all_in_focus_ = std::make_unique<AllInFocusConverter>(ConversionGeometry{&display, &rig, display_from_world}, first_,
                                                          last_, options.all_in_focus_options);
    all_in_focus_->PlanAll();  // the first frame costs what later ones do
  } else {
    table_.emplace(ConversionTable::Build({&display, &rig, display_from_world}, first_, last_));
    plan_.emplace(*table_, rig);
  }
}

RenderNode::~RenderNode() = default;

std::optional<std::vector<cv::Mat>> RenderNode::Render(const FrameMessage& message, NodeFrameTimings* timings) {
  Timer t;
  const std::optional<std::vector<cv::Mat>> decoded = decoder_.Decode(message);
  if (!decoded) return std::nullopt;
  const std::vector<cv::Mat>& cameras = *decoded;
  const double decode = t.ElapsedSeconds();
  t.Restart();
  std::vector<cv::Mat> modules(static_cast<size_t>(last_ - first_));
  if (all_in_focus_) {
    if (message.retarget_json != retarget_json_) {
      LFD_REQUIRE(message.retarget_json.empty() || options_.placed_for_retarget,
                  "frame {} carries a retargeting function, and this node's placement is not the front end's "
                  "retargeting placement: take the configuration from the front end (--control)",
                  message.frame_id);
      std::optional<DepthRetarget> r;
      if (!message.retarget_json.empty()) {
        r = DepthRetarget::FromJson(
            JsonValue::Parse(message.retarget_json, fmt::format("frame {} retargeting function", message.frame_id)));
      }
      all_in_focus_->SetRetarget(r);
      retarget_json_ = message.retarget_json;
    }
    all_in_focus_->Prepare(cameras);
    for (int m = first_; m < last_; ++m) {
      DepthSweepResult result;
      all_in_focus_->Convert(m, &result);
      modules[static_cast<size_t>(m - first_)] = result.colour;
    }
    if (!retarget_json_.empty()) ++retargeted_;
  } else {
    for (int m = first_; m < last_; ++m) plan_->Convert(m, cameras, &modules[static_cast<size_t>(m - first_)]);
  }
  if (timings) {
    timings->decode_s = decode;
    timings->convert_s = t.ElapsedSeconds();
  }
  return modules;
}

}  // namespace lfd
