#pragma once
// Where a render node puts its module images (docs/cluster.md "Presentation"): a folder (the
// newest frame's module_NNN.png), a shared-memory ring for a display driver (shm_ring.h), or
// a window spanning the node's projector outputs (window_presenter.h).

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/cluster/frame_message.h"
#include "lfd/cluster/shm_ring.h"

namespace lfd {

class Presenter {
 public:
  virtual ~Presenter() = default;
  // The node's module images of one frame, modules first_module, first_module + 1, ….
  virtual void Present(const FrameMessage& frame, int first_module, const std::vector<cv::Mat>& modules) = 0;
};

class FolderPresenter : public Presenter {
 public:
  explicit FolderPresenter(std::filesystem::path folder) : folder_(std::move(folder)) {}
  void Present(const FrameMessage& frame, int first_module, const std::vector<cv::Mat>& modules) override;

 private:
  std::filesystem::path folder_;
};

// Keeps (copies) the newest frame's module images: what lfd cluster run assembles.
class LastFramePresenter : public Presenter {
 public:
  void Present(const FrameMessage& frame, int first_module, const std::vector<cv::Mat>& modules) override;
  int first_module() const { return first_module_; }
  const std::vector<cv::Mat>& modules() const { return modules_; }

 private:
  int first_module_ = 0;
  std::vector<cv::Mat> modules_;
};

class ShmRingPresenter : public Presenter {
 public:
  // The ring is made at the first frame, to the modules' size.
  ShmRingPresenter(std::string name, int slots = 3) : name_(std::move(name)), slots_(slots) {}
  void Present(const FrameMessage& frame, int first_module, const std::vector<cv::Mat>& modules) override;

 private:
  std::string name_;
  int slots_;
  std::unique_ptr<ShmRingWriter> ring_;
};

}  // namespace lfd
