#include "lfd/display/display_plot.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"
#include "lfd/util/output_files.h"

namespace lfd {
namespace {

const cv::Scalar kScreen(20, 20, 20);
const cv::Scalar kMirror(190, 160, 120);
const cv::Scalar kModule(200, 90, 20);
const cv::Scalar kLight(0, 140, 255);
const cv::Scalar kEmitted(120, 200, 255);
const cv::Scalar kObserver(40, 160, 40);
const cv::Scalar kOrigin(40, 40, 220);
const cv::Scalar kText(40, 40, 40);

// Display x–z (mm) to image pixels: x to the right, z downwards (modules at the top, viewers
// at the bottom, so light runs down the picture).
struct Canvas {
  double x_min, z_min, scale;
  int margin;
  cv::Point operator()(double x, double z) const {
    return {static_cast<int>(std::lround(margin + (x - x_min) * scale)),
            static_cast<int>(std::lround(margin + (z - z_min) * scale))};
  }
};

void Text(cv::Mat& image, const std::string& s, cv::Point at, double size = 0.6,
          const cv::Scalar& colour = kText) {
  cv::putText(image, s, at, cv::FONT_HERSHEY_SIMPLEX, size, colour, 1, cv::LINE_AA);
}

void DashedLine(cv::Mat& image, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const int dashes = std::max(1, static_cast<int>(length / 12.0));
  for (int i = 0; i < dashes; i += 2) {
    const double t0 = static_cast<double>(i) / dashes, t1 = static_cast<double>(i + 1) / dashes;
    cv::line(image, a + (b - a) * t0, a + (b - a) * t1, colour, thickness, cv::LINE_AA);
  }
}

}  // namespace

void DisplayPlotOptions::Check() const {
  LFD_REQUIRE(width_px >= 200 && width_px <= 10000, "plot width: expected 200…10000 px, got {}",
              width_px);
  LFD_REQUIRE(modules_with_rays >= 1, "plot: modules_with_rays must be ≥ 1, got {}",
              modules_with_rays);
  LFD_REQUIRE(rays_per_module >= 1, "plot: rays_per_module must be ≥ 1, got {}", rays_per_module);
}

cv::Mat RenderDisplayPlot(const Display& display, const DisplayPlotOptions& options) {
  options.Check();
  const double w = display.screen_width_mm();
  const Eigen::Vector3d v = display.observer();
  double module_z = 0.0;
  for (int i = 0; i < display.num_modules(); ++i) module_z = std::min(module_z, display.module(i).centre().z());

  // The ray fans: light paths to the screen, then the emitted ray up to the observer line.
  struct Fan {
    std::vector<std::vector<Eigen::Vector3d>> paths;
    std::vector<Eigen::Vector3d> emitted_end;
    std::vector<Eigen::Vector3d> origins;
  };
  std::vector<Fan> fans;
  const int n_fans = std::min(options.modules_with_rays, display.num_modules());
  for (int f = 0; f < n_fans; ++f) {
    const int module = n_fans == 1 ? display.num_modules() / 2
                                   : f * (display.num_modules() - 1) / (n_fans - 1);
    const ModuleProjection& m = display.module(module);
    Fan fan;
    for (int r = 0; r < options.rays_per_module; ++r) {
      const double u = options.rays_per_module == 1
                           ? 0.5 * m.width()
                           : (r + 0.5) * m.width() / options.rays_per_module;
      const Eigen::Vector2d pixel(u, 0.5 * m.height());
      const auto hit = TraceModulePixel(display, module, pixel);
      if (!hit) continue;
      fan.paths.push_back(LightPath(display, module, pixel));
      const Eigen::Vector3d dir = hit->EmittedDirection();
      fan.emitted_end.push_back(hit->point + dir * (v.z() / dir.z()));
      fan.origins.push_back(RenderingRay(display, *hit).origin);
    }
    fans.push_back(std::move(fan));
  }

  double x_lo = -0.5 * w, x_hi = 0.5 * w;
  for (const Fan& fan : fans) {
    for (const auto& e : fan.emitted_end) {
      x_lo = std::min(x_lo, e.x());
      x_hi = std::max(x_hi, e.x());
    }
  }
  const double z_lo = module_z * 1.08, z_hi = v.z() * 1.08;
  Canvas canvas;
  canvas.margin = 60;
  canvas.x_min = x_lo;
  canvas.z_min = z_lo;
  canvas.scale = (options.width_px - 2.0 * canvas.margin) / (x_hi - x_lo);
  const int height_px = std::clamp(
      static_cast<int>(std::lround((z_hi - z_lo) * canvas.scale)) + 2 * canvas.margin, 300, 6000);
  canvas.scale = std::min(canvas.scale, (height_px - 2.0 * canvas.margin) / (z_hi - z_lo));

  cv::Mat image(height_px, options.width_px, CV_8UC3, cv::Scalar(255, 255, 255));

  for (const Fan& fan : fans) {
    for (size_t r = 0; r < fan.paths.size(); ++r) {
      const auto& path = fan.paths[r];
      for (size_t i = 0; i + 1 < path.size(); ++i) {
        cv::line(image, canvas(path[i].x(), path[i].z()), canvas(path[i + 1].x(), path[i + 1].z()),
                 kLight, 1, cv::LINE_AA);
      }
      const Eigen::Vector3d& s = path.back();
      cv::line(image, canvas(s.x(), s.z()), canvas(fan.emitted_end[r].x(), fan.emitted_end[r].z()),
               kEmitted, 1, cv::LINE_AA);
      cv::circle(image, canvas(fan.origins[r].x(), fan.origins[r].z()), 3, kOrigin, cv::FILLED,
                 cv::LINE_AA);
    }
  }
  if (display.mirrors()) {
    for (double x : {-0.5 * w, 0.5 * w}) {
      cv::line(image, canvas(x, module_z), canvas(x, 0.0), kMirror, 4, cv::LINE_AA);
    }
    Text(image, "mirror", canvas(0.5 * w, 0.5 * module_z) + cv::Point(8, 0), 0.5, kMirror);
  }
  cv::line(image, canvas(-0.5 * w, 0.0), canvas(0.5 * w, 0.0), kScreen, 4, cv::LINE_AA);
  Text(image, "screen z = 0", canvas(0.5 * w, 0.0) + cv::Point(8, 5));
  for (int i = 0; i < display.num_modules(); ++i) {
    const Eigen::Vector3d& c = display.module(i).centre();
    cv::circle(image, canvas(c.x(), c.z()), 3, kModule, cv::FILLED, cv::LINE_AA);
  }
  Text(image, fmt::format("{} modules, z = {:.0f} mm", display.num_modules(), module_z),
       canvas(0.5 * w, module_z) + cv::Point(8, -8), 0.5, kModule);
  DashedLine(image, canvas(x_lo, v.z()), canvas(x_hi, v.z()), kObserver, 2);
  cv::drawMarker(image, canvas(v.x(), v.z()), kObserver, cv::MARKER_TRIANGLE_UP, 16, 2);
  Text(image, fmt::format("observer line z = {:.0f} mm (V)", v.z()),
       canvas(v.x(), v.z()) + cv::Point(14, 22), 0.55, kObserver);

  // Title, legend and a scale bar.
  Text(image,
       fmt::format("{}: FOV {:.1f} deg, angular resolution {:.2f} deg, screen {:.0f} x {:.0f} mm",
                   display.name(), display.fov_deg(), display.angular_resolution_deg(), w,
                   display.screen_height_mm()),
       cv::Point(15, 28), 0.7);
  const std::vector<std::pair<std::string, cv::Scalar>> legend = {
      {"module light to the screen (reflected at mirrors)", kLight},
      {"emitted ray beyond the screen", kEmitted},
      {"rendering-ray origin O on the observer line", kOrigin}};
  for (size_t i = 0; i < legend.size(); ++i) {
    const cv::Point at(15, height_px - 18 - 22 * static_cast<int>(legend.size() - 1 - i));
    cv::line(image, at + cv::Point(0, -5), at + cv::Point(30, -5), legend[i].second, 2, cv::LINE_AA);
    Text(image, legend[i].first, at + cv::Point(38, 0), 0.5);
  }
  // Scale bar: the 1-2-5 step nearest a fifth of the picture width.
  const double target = (x_hi - x_lo) / 5.0;
  const double decade = std::pow(10.0, std::floor(std::log10(target)));
  const double bar_mm = decade * (target / decade >= 5 ? 5 : target / decade >= 2 ? 2 : 1);
  const cv::Point bar_start(options.width_px - 40 - static_cast<int>(bar_mm * canvas.scale),
                            height_px - 25);
  cv::line(image, bar_start, bar_start + cv::Point(static_cast<int>(bar_mm * canvas.scale), 0),
           kText, 3);
  Text(image, fmt::format("{:.0f} mm", bar_mm), bar_start + cv::Point(0, -10), 0.5);
  Text(image, "top view: x to the right, z (towards the viewers) downwards", cv::Point(15, 50), 0.5);
  return image;
}

void WriteDisplayPlot(const Display& display, const std::filesystem::path& png,
                      const DisplayPlotOptions& options) {
  const cv::Mat image = RenderDisplayPlot(display, options);
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes)) ThrowInputError("{}: PNG encoding failed", png.string());
  WriteFileAtomic(png, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace lfd
