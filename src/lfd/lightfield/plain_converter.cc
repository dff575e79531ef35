#include "lfd/lightfield/plain_converter.h"

#include <algorithm>

#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

// What the gather needs of a camera image, kept in one small array (not cv::Mat headers).
struct ImageView {
  const uint8_t* data;
  size_t step;
  int cols, rows;
};

// Bilinear sample in 1/16 px fixed point; returns colour × 256.
inline void Bilinear(const ImageView& image, uint16_t u, uint16_t v, uint32_t* c) {
  const int xs = static_cast<int>(u) - ConversionEntry::kSubpixel / 2;  // pixel centres at +½
  const int ys = static_cast<int>(v) - ConversionEntry::kSubpixel / 2;
  const int x0 = xs >> 4, y0 = ys >> 4, fx = xs & 15, fy = ys & 15;
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const uint8_t* r0 = image.data + image.step * static_cast<size_t>(y0);
  const uint8_t* r1 = image.data + image.step * static_cast<size_t>(y1);
  const uint32_t w00 = (16 - fx) * (16 - fy), w01 = fx * (16 - fy), w10 = (16 - fx) * fy, w11 = fx * fy;
  for (int k = 0; k < 3; ++k) {
    c[k] = w00 * r0[3 * x0 + k] + w01 * r0[3 * x1 + k] + w10 * r1[3 * x0 + k] + w11 * r1[3 * x1 + k];
  }
}

// Entries index cameras by number; a frame with fewer images must not be read past its end.
void CheckCameraCount(const ConversionTable& table, const std::vector<cv::Mat>& cameras) {
  LFD_REQUIRE(static_cast<int>(cameras.size()) == table.camera_count(),
              "conversion: {} camera images for a table made for {} cameras", cameras.size(), table.camera_count());
}

std::vector<ImageView> Views(const std::vector<cv::Mat>& cameras) {
  std::vector<ImageView> views;
  for (const cv::Mat& m : cameras) views.push_back({m.data, m.step[0], m.cols, m.rows});
  return views;
}

inline void Gather(const ConversionEntry& e, const ImageView* cameras, uint8_t* bgr) {
  if (e.empty()) {
    bgr[0] = bgr[1] = bgr[2] = 0;
    return;
  }
  uint32_t a[3], b[3];
  Bilinear(cameras[e.camera[0]], e.u[0], e.v[0], a);
  Bilinear(cameras[e.camera[1]], e.u[1], e.v[1], b);
  // Blend with 12-bit weights: (a·w + b·(4096 − w)) / 2^20, all in 32 bits (a, b ≤ 255·256).
  const uint32_t w0 = (static_cast<uint32_t>(e.weight0) + 8) >> 4, w1 = 4096 - w0;
  for (int k = 0; k < 3; ++k) bgr[k] = static_cast<uint8_t>((a[k] * w0 + b[k] * w1 + (1u << 19)) >> 20);
}

}  // namespace

void ApplyEntry(const ConversionEntry& e, const std::vector<cv::Mat>& cameras, uint8_t* bgr) {
  const std::vector<ImageView> views = Views(cameras);
  Gather(e, views.data(), bgr);
}

void CheckCameraImages(const Rig& rig, const std::vector<cv::Mat>& cameras) {
  LFD_REQUIRE(cameras.size() == rig.cameras.size(), "conversion: {} camera images for rig {} with {} cameras",
              cameras.size(), rig.name, rig.cameras.size());
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Camera& c = rig.cameras[i];
    LFD_REQUIRE(cameras[i].type() == CV_8UC3 && cameras[i].cols == c.width && cameras[i].rows == c.height,
                "conversion: camera {} image is {}×{}, expected {}×{} colour", c.name, cameras[i].cols,
                cameras[i].rows, c.width, c.height);
  }
}

cv::Mat ConvertModule(const ConversionTable& table, int module, const std::vector<cv::Mat>& cameras) {
  CheckCameraCount(table, cameras);
  const std::vector<ImageView> views = Views(cameras);
  const std::vector<ConversionEntry>& entries = table.entries(module);
  const int w = table.width(module), h = table.height(module);
  cv::Mat out(h, w, CV_8UC3);
  ParallelFor(h, 16, [&](int64_t begin, int64_t end, int) {
    for (int64_t y = begin; y < end; ++y) {
      uint8_t* row = out.ptr<uint8_t>(static_cast<int>(y));
      const ConversionEntry* e = &entries[static_cast<size_t>(y) * w];
      for (int x = 0; x < w; ++x) Gather(e[x], views.data(), row + 3 * x);
    }
  });
  return out;
}

cv::Mat ConvertModuleOnTheFly(const EntryComputer& computer, const Display& display, int module,
                              const std::vector<cv::Mat>& cameras) {
  const ModuleProjection& p = display.module(module);
  const std::vector<ImageView> views = Views(cameras);
  cv::Mat out(p.height(), p.width(), CV_8UC3);
  ParallelFor(p.height(), 8, [&](int64_t begin, int64_t end, int) {
    for (int64_t y = begin; y < end; ++y) {
      uint8_t* row = out.ptr<uint8_t>(static_cast<int>(y));
      for (int x = 0; x < p.width(); ++x) {
        Gather(computer.Compute(module, Eigen::Vector2d(x + 0.5, y + 0.5)), views.data(), row + 3 * x);
      }
    }
  });
  return out;
}

}  // namespace lfd
