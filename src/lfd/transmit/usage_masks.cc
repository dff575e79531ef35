#include "lfd/transmit/usage_masks.h"

#include <cmath>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "lfd/util/bilinear.h"
#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {

int UsageMasks::ViewsUsed() const {
  int n = 0;
  for (const cv::Mat& m : masks) n += cv::countNonZero(m) > 0;
  return n;
}

double UsageMasks::UsedFraction() const {
  double used = 0, total = 0;
  for (const cv::Mat& m : masks) {
    used += cv::countNonZero(m);
    total += static_cast<double>(m.total());
  }
  return total > 0 ? used / total : 0.0;
}

std::vector<double> UsageMasks::CameraFractions() const {
  std::vector<double> f;
  for (const cv::Mat& m : masks) f.push_back(static_cast<double>(cv::countNonZero(m)) / static_cast<double>(m.total()));
  return f;
}

std::vector<cv::Rect> UsageMasks::BoundingBoxes() const {
  std::vector<cv::Rect> boxes;
  for (const cv::Mat& m : masks) boxes.push_back(cv::countNonZero(m) > 0 ? cv::boundingRect(m) : cv::Rect());
  return boxes;
}

void UsageMasks::Merge(const UsageMasks& other) {
  if (masks.empty()) {
    for (const cv::Mat& m : other.masks) masks.push_back(m.clone());
    return;
  }
  for (size_t i = 0; i < masks.size(); ++i) cv::bitwise_or(masks[i], other.masks[i], masks[i]);
}

UsageMasks ComputeUsageMasks(const EntryComputer& computer, const Display& display, const Rig& rig, int first,
                             int last) {
  auto blank = [&] {
    UsageMasks m;
    for (const Camera& c : rig.cameras) m.masks.push_back(cv::Mat::zeros(c.height, c.width, CV_8U));
    return m;
  };
  // One set of masks per worker, OR-ed at the end (writes need no locks).
  std::vector<UsageMasks> per_thread(static_cast<size_t>(MaxThreadIndex()));
  std::mutex mutex;
  for (int module = first; module < last; ++module) {
    const ModuleProjection& p = display.module(module);
    ParallelFor(p.height(), 4, [&](int64_t begin, int64_t end, int thread) {
      UsageMasks& masks = per_thread[static_cast<size_t>(thread)];
      if (masks.masks.empty()) {
        std::lock_guard<std::mutex> lock(mutex);
        masks = blank();
      }
      for (int64_t v = begin; v < end; ++v) {
        for (int u = 0; u < p.width(); ++u) {
          const ConversionEntry e = computer.Compute(module, Eigen::Vector2d(u + 0.5, v + 0.5));
          if (e.empty()) continue;
          for (int k = 0; k < 2; ++k) {
            cv::Mat& m = masks.masks[e.camera[k]];
            // The texels the converter's bilinear sample reads (util/bilinear.h).
            const BilinearTexels t = TexelsOf(LocateBilinear(e.u[k], e.v[k]), m.cols, m.rows);
            m.at<uint8_t>(t.y0, t.x0) = m.at<uint8_t>(t.y0, t.x1) = m.at<uint8_t>(t.y1, t.x0) =
                m.at<uint8_t>(t.y1, t.x1) = 255;
          }
        }
      }
    });
  }
  UsageMasks out = blank();
  for (const UsageMasks& m : per_thread) {
    if (!m.masks.empty()) out.Merge(m);
  }
  return out;
}

UsageAnalysis AnalyzeUsage(const ConversionGeometry& geometry) {
  const EntryComputer computer(geometry);
  UsageAnalysis a;
  for (int node = 0; node < geometry.display->num_nodes(); ++node) {
    const auto [first, last] = geometry.display->ModulesOfNode(node);
    a.per_node.push_back(ComputeUsageMasks(computer, *geometry.display, *geometry.rig, first, last));
    a.display.Merge(a.per_node.back());
  }
  return a;
}

nlohmann::json UsageJson(const UsageAnalysis& a, const Display& display, const Rig& rig) {
  nlohmann::json per_camera = nlohmann::json::array();
  const auto fractions = a.display.CameraFractions();
  const auto boxes = a.display.BoundingBoxes();
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    per_camera.push_back({{"camera", rig.cameras[i].name},
                          {"used_fraction", fractions[i]},
                          {"bounding_box", {boxes[i].x, boxes[i].y, boxes[i].width, boxes[i].height}}});
  }
  nlohmann::json per_node = nlohmann::json::array();
  double views = 0, fraction = 0;
  for (size_t n = 0; n < a.per_node.size(); ++n) {
    const auto [first, last] = display.ModulesOfNode(static_cast<int>(n));
    per_node.push_back({{"node", n},
                        {"modules", {first, last}},
                        {"views_used", a.per_node[n].ViewsUsed()},
                        {"used_fraction", a.per_node[n].UsedFraction()}});
    views += a.per_node[n].ViewsUsed();
    fraction += a.per_node[n].UsedFraction();
  }
  const double nodes = static_cast<double>(std::max<size_t>(1, a.per_node.size()));
  return {{"display", display.name()},
          {"rig", rig.name},
          {"cameras", rig.cameras.size()},
          {"views_used", a.display.ViewsUsed()},
          {"used_fraction", a.display.UsedFraction()},
          {"mean_views_per_node", views / nodes},
          {"mean_used_fraction_per_node", fraction / nodes},
          {"per_camera", per_camera},
          {"per_node", per_node}};
}

Sim3d RigMatchedDisplayFromWorld(const Rig& rig, const Display& display) {
  // The scene centre: the rig's region of interest when it has one (captures), else its origin.
  const Eigen::Vector3d centre = rig.roi ? rig.roi->centre : Eigen::Vector3d::Zero();
  const double distance = RigDistance(rig, centre);
  LFD_REQUIRE(distance > 0, "rig {}: the cameras sit at the scene centre; cannot place it", rig.name);
  const double scale = display.observer().z() / distance;
  return Sim3d(scale, Eigen::Quaterniond::Identity(), -scale * centre);
}

}  // namespace lfd
