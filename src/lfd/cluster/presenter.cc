#include "lfd/cluster/presenter.h"

#include <fmt/format.h>

#include "lfd/util/error.h"
#include "lfd/util/image_io.h"

namespace lfd {

void FolderPresenter::Present(const FrameMessage&, int first_module, const std::vector<cv::Mat>& modules) {
  for (size_t k = 0; k < modules.size(); ++k) {
    WritePng(folder_ / fmt::format("module_{:03d}.png", first_module + static_cast<int>(k)), modules[k]);
  }
}

void LastFramePresenter::Present(const FrameMessage&, int first_module, const std::vector<cv::Mat>& modules) {
  first_module_ = first_module;
  modules_.resize(modules.size());
  for (size_t k = 0; k < modules.size(); ++k) modules[k].copyTo(modules_[k]);
}

void ShmRingPresenter::Present(const FrameMessage& frame, int first_module, const std::vector<cv::Mat>& modules) {
  LFD_REQUIRE(!modules.empty(), "shared-memory ring {}: no module images; expected the node's modules", name_);
  if (!ring_) {
    ring_ = std::make_unique<ShmRingWriter>(
        name_, ShmRingGeometry{slots_, static_cast<int>(modules.size()), modules[0].cols, modules[0].rows, first_module});
  }
  ring_->Write(frame.frame_id, frame.capture_time_ns, modules);
}

}  // namespace lfd
