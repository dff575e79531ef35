#include "lfd/emulate/emulator.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "lfd/display/display_geometry.h"
#include "lfd/util/bilinear.h"
#include "lfd/util/error.h"
#include "lfd/util/log.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kFwhmToSigma = 1.0 / 2.354820045;

// One module's contribution to one output column: its weight and the projective line along
// which the column's screen points land in its framebuffer, pixel(y) = (h0 + y·h1).xy / (h0 + y·h1).z.

// Bilinear sample at framebuffer position (x, y) (pixel centres at +0.5), edges clamped: the
// converter's sampler (util/bilinear.h), at the nearest 1/16 px. (x, y) lies in the module's
// viewport, so the fixed-point position fits easily.
inline void SampleModule(const cv::Mat& image, double x, double y, double weight, double* acc) {
  uint32_t c[3];
  // x, y ≥ 0 (in the viewport): truncating x·16 + ½ rounds, without lround's library call.
  SampleBilinear(image.data, image.step[0], image.cols, image.rows, static_cast<int>(x * kSubpixel + 0.5),
                 static_cast<int>(y * kSubpixel + 0.5), c);
  const double w = weight / 256.0;
  for (int k = 0; k < 3; ++k) acc[k] += w * c[k];
}

}  // namespace

struct Emulator::Contribution {
  const ModuleProjection* module;
  int module_index;
  double weight;
  Eigen::Vector3d h0, h1;
};

void EmulatorOptions::Check() const {
  LFD_REQUIRE((width == 0) == (height == 0), "emulator: give both width and height, or neither");
  LFD_REQUIRE(width >= 0 && height >= 0 && width <= 16384 && height <= 16384,
              "emulator: size must be within 1…16384, got {}×{}", width, height);
  LFD_REQUIRE(kernel_width >= 0.0 && kernel_width <= 20.0 && std::isfinite(kernel_width),
              "emulator: kernel width must be in (0, 20] angular resolutions, got {}", kernel_width);
}

Emulator::Emulator(const Display& display, const EmulatorOptions& options) : display_(display) {
  options.Check();
  width_ = options.width > 0 ? options.width : display.equivalent_width();
  height_ = options.height > 0 ? options.height : display.equivalent_height();
  kernel_ = options.kernel;
  const double phi = display.angular_resolution_deg() * kDeg;
  width_rad_ = options.kernel_width > 0 ? options.kernel_width * phi : display.horizontal_diffusion_deg() * kDeg;
  support_rad_ = kernel_ == DiffusionKernel::kGaussian ? 1.5 * width_rad_ : width_rad_;
  const int max_fold = display.mirrors() ? kMaxMirrorFolds : 0;
  double z_sum = 0;
  for (int m = 0; m < display.num_modules(); ++m) {
    const Eigen::Vector3d& c = display.module(m).centre();
    z_sum += c.z();
    for (int fold = -max_fold; fold <= max_fold; ++fold) {
      virtual_modules_.push_back({FoldX(c.x(), fold, display.screen_width_mm()), c.z(), m, fold});
    }
  }
  mean_z_ = z_sum / display.num_modules();
  std::sort(virtual_modules_.begin(), virtual_modules_.end(),
            [](const VirtualModule& a, const VirtualModule& b) { return a.x < b.x; });
}

Eigen::Vector2d Emulator::ScreenPoint(double i, double j) const {
  const double w = display_.screen_width_mm(), h = display_.screen_height_mm();
  return {-0.5 * w + i * w / width_, 0.5 * h - j * h / height_};
}

double Emulator::Weight(double angle) const {
  const double a = std::abs(angle);
  if (a > support_rad_) return 0.0;
  if (kernel_ == DiffusionKernel::kTriangle) return 1.0 - a / width_rad_;
  const double s = a / (width_rad_ * kFwhmToSigma);
  return std::exp(-0.5 * s * s);
}

std::vector<std::vector<Emulator::Contribution>> Emulator::Columns(const Eigen::Vector3d& eye) const {
  CheckEyePosition(eye);
  const double w = display_.screen_width_mm();
  // Per column: which modules light it towards the eye, and how much. The screen is diffuse
  // vertically, so this depends on the column alone (HPO).
  std::vector<std::vector<Contribution>> columns(static_cast<size_t>(width_));
  for (int i = 0; i < width_; ++i) {
    const double sx = ScreenPoint(i + 0.5, 0).x();
    const double eye_angle = std::atan2(eye.x() - sx, eye.z());
    const double ideal_x = sx + std::tan(eye_angle) * mean_z_;
    auto it = std::lower_bound(virtual_modules_.begin(), virtual_modules_.end(), ideal_x,
                               [](const VirtualModule& v, double x) { return v.x < x; });
    const long centre = std::distance(virtual_modules_.begin(), it);
    auto consider = [&](long k) {
      const VirtualModule& v = virtual_modules_[static_cast<size_t>(k)];
      const double emitted = std::atan2(sx - v.x, -v.z);
      const double weight = Weight(eye_angle - emitted);
      if (weight <= 0.0) return false;
      const ModuleProjection& m = display_.module(v.module);
      const Eigen::Matrix<double, 3, 4>& p = m.pixel_from_display();
      const double x_unfolded = UnfoldX(sx, v.fold, w);
      columns[static_cast<size_t>(i)].push_back({&m, v.module, weight, p.col(0) * x_unfolded + p.col(3), p.col(1)});
      return true;
    };
    // Walk outwards from the ideal position until the kernel's support is left on both sides
    // (two extra steps allow for modules at slightly different depths).
    for (int side : {-1, 1}) {
      int misses = 0;
      for (long k = side < 0 ? centre - 1 : centre; k >= 0 && k < static_cast<long>(virtual_modules_.size()); k += side) {
        misses = consider(k) ? 0 : misses + 1;
        if (misses > 2) break;
      }
    }
  }
  return columns;
}

std::vector<std::pair<int, int>> Emulator::ModuleColumnsSeen(const Eigen::Vector3d& eye) const {
  std::vector<std::pair<int, int>> seen(static_cast<size_t>(display_.num_modules()), {0, 0});
  const double h = display_.screen_height_mm();
  for (const std::vector<Contribution>& column : Columns(eye)) {
    for (const Contribution& c : column) {
      double lo = 1e300, hi = -1e300;
      for (const double sy : {-0.5 * h, 0.0, 0.5 * h}) {  // the column's line through the framebuffer
        const Eigen::Vector3d p = c.h0 + sy * c.h1;
        if (!(p.z() > 0.0)) continue;
        Eigen::Vector2d pixel(p.x() / p.z(), p.y() / p.z());
        if (c.module->has_warp()) pixel = c.module->warp().Apply(pixel, c.module->width(), c.module->height());
        lo = std::min(lo, pixel.x());
        hi = std::max(hi, pixel.x());
      }
      if (lo > hi) continue;
      // Two pixels either side: the bilinear sampler's neighbours and the line's curvature.
      const int u0 = std::max(0, static_cast<int>(std::floor(lo)) - 2);
      const int u1 = std::min(c.module->width(), static_cast<int>(std::ceil(hi)) + 3);
      if (u0 >= u1) continue;
      auto& r = seen[static_cast<size_t>(c.module_index)];
      r = r.first == r.second ? std::make_pair(u0, u1) : std::make_pair(std::min(r.first, u0), std::max(r.second, u1));
    }
  }
  return seen;
}

EmulatedView Emulator::Render(const ModuleImages& images, const Eigen::Vector3d& eye) const {
  CheckModuleImages(images, display_, "module images");
  const std::vector<std::vector<Contribution>> columns = Columns(eye);

  EmulatedView view;
  view.image = cv::Mat(height_, width_, CV_8UC3, cv::Scalar(0, 0, 0));
  std::atomic<int64_t> lit{0};
  ParallelFor(height_, 8, [&](int64_t begin, int64_t end, int) {
    int64_t lit_here = 0;
    for (int64_t j = begin; j < end; ++j) {
      const double sy = ScreenPoint(0, j + 0.5).y();
      auto* out = view.image.ptr<cv::Vec3b>(static_cast<int>(j));
      for (int i = 0; i < width_; ++i) {
        double acc[3] = {0, 0, 0};
        double total = 0.0;
        for (const Contribution& c : columns[static_cast<size_t>(i)]) {
          const Eigen::Vector3d h = c.h0 + sy * c.h1;
          if (!(h.z() > 0.0)) continue;
          Eigen::Vector2d pixel(h.x() / h.z(), h.y() / h.z());
          if (c.module->has_warp()) pixel = c.module->warp().Apply(pixel, c.module->width(), c.module->height());
          if (!c.module->InViewport(pixel)) continue;
          SampleModule(images.images[static_cast<size_t>(c.module_index)], pixel.x(), pixel.y(), c.weight, acc);
          total += c.weight;
        }
        if (total <= 0.0) continue;
        ++lit_here;
        for (int k = 0; k < 3; ++k) out[i][k] = static_cast<uint8_t>(std::min(255.0, acc[k] / total + 0.5));
      }
    }
    lit += lit_here;
  });
  view.lit_fraction = static_cast<double>(lit.load()) / (static_cast<double>(width_) * height_);
  if (view.lit_fraction < 0.5) {
    spdlog::warn("eye ({:.0f}, {:.0f}, {:.0f}) mm is outside the display's field of view ({:.1f}°): only {:.0f}% of "
                 "the screen is lit towards it",
                 eye.x(), eye.y(), eye.z(), display_.fov_deg(), 100.0 * view.lit_fraction);
  }
  return view;
}

}  // namespace lfd
