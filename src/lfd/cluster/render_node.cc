#include "lfd/cluster/render_node.h"

#include "lfd/util/error.h"
#include "lfd/util/timer.h"

namespace lfd {

RenderNode::RenderNode(const Display& display, int node, const Rig& rig, const Sim3d& display_from_world)
    : display_(display), rig_(rig), decoder_(rig) {
  LFD_REQUIRE(node >= 0 && node < display.num_nodes(), "--node {}: display {} has nodes 0…{}", node, display.name(),
              display.num_nodes() - 1);
  std::tie(first_, last_) = display.ModulesOfNode(node);
  table_.emplace(ConversionTable::Build({&display, &rig, display_from_world}, first_, last_));
  plan_.emplace(*table_, rig);
}

std::optional<std::vector<cv::Mat>> RenderNode::Render(const FrameMessage& message, NodeFrameTimings* timings) {
  Timer t;
  const std::optional<std::vector<cv::Mat>> decoded = decoder_.Decode(message);
  if (!decoded) return std::nullopt;
  const std::vector<cv::Mat>& cameras = *decoded;
  const double decode = t.ElapsedSeconds();
  t.Restart();
  std::vector<cv::Mat> modules(static_cast<size_t>(last_ - first_));
  for (int m = first_; m < last_; ++m) plan_->Convert(m, cameras, &modules[static_cast<size_t>(m - first_)]);
  if (timings) {
    timings->decode_s = decode;
    timings->convert_s = t.ElapsedSeconds();
  }
  return modules;
}

}  // namespace lfd
