#include "lfd/retarget/saliency.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"

namespace lfd {

void SaliencyOptions::Check() const {
  LFD_REQUIRE(clusters >= 1 && clusters <= 4096, "retarget option clusters = {}: expected 1…4096", clusters);
  LFD_REQUIRE(histogram_bins >= clusters && histogram_bins <= 65536 && histogram_bins % clusters == 0,
              "retarget option histogram_bins = {}: expected a multiple of clusters ({}) up to 65536", histogram_bins,
              clusters);
  LFD_REQUIRE(std::isfinite(colour_weight) && colour_weight >= 0.0,
              "retarget option colour_weight = {}: expected a finite value ≥ 0", colour_weight);
  LFD_REQUIRE(dilate_radius >= 0 && dilate_radius <= 64, "retarget option dilate_radius = {}: expected 0…64",
              dilate_radius);
}

std::array<int, 3> SaliencyModules(const Display& display) {
  const int n = display.num_modules();
  const int c = n / 2;
  return {std::max(0, c - n / 3), c, std::min(n - 1, c + n / 3)};
}

DepthSaliency MeasureSaliency(const std::vector<SaliencyView>& views, double z_far, double z_near, double observer_z,
                              const SaliencyOptions& o) {
  o.Check();
  LFD_REQUIRE(z_far < z_near && observer_z > z_near,
              "saliency: depth range [{}, {}] mm must be non-empty and in front of the observer at z = {}", z_far,
              z_near, observer_z);
  LFD_REQUIRE(!views.empty(), "saliency: no views");
  DepthSaliency s;
  s.z_far = z_far;
  s.z_near = z_near;
  std::vector<double> count(static_cast<size_t>(o.histogram_bins), 0.0), weight(count.size(), 0.0);
  // Gradient magnitudes first, for their mean over all views' surface pixels.
  std::vector<cv::Mat> gradients;
  double grad_sum = 0.0;
  int64_t surface = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    const SaliencyView& view = views[v];
    LFD_REQUIRE(!view.colour.empty() && view.colour.type() == CV_8UC3 && view.depth.type() == CV_32F &&
                    view.colour.size() == view.depth.size(),
                "saliency view {}: expected a CV_8UC3 colour and a CV_32F depth of one size", v);
    cv::Mat grey, gx, gy, mag;
    cv::cvtColor(view.colour, grey, cv::COLOR_BGR2GRAY);
    cv::Sobel(grey, gx, CV_32F, 1, 0, 3, 1.0 / 8);
    cv::Sobel(grey, gy, CV_32F, 0, 1, 3, 1.0 / 8);
    cv::magnitude(gx, gy, mag);
    if (o.dilate_radius > 0) {
      const int k = 2 * o.dilate_radius + 1;
      cv::dilate(mag, mag, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
    }
    for (int y = 0; y < mag.rows; ++y) {
      const float* z = view.depth.ptr<float>(y);
      const float* g = mag.ptr<float>(y);
      for (int x = 0; x < mag.cols; ++x) {
        if (std::isfinite(z[x])) {
          grad_sum += g[x];
          ++surface;
        }
      }
    }
    gradients.push_back(mag);
  }
  const double mean_grad = surface > 0 ? grad_sum / static_cast<double>(surface) : 0.0;
  const double bin_scale = o.histogram_bins / (z_near - z_far);
  for (size_t v = 0; v < views.size(); ++v) {
    for (int y = 0; y < gradients[v].rows; ++y) {
      const float* z = views[v].depth.ptr<float>(y);
      const float* g = gradients[v].ptr<float>(y);
      for (int x = 0; x < gradients[v].cols; ++x) {
        if (!std::isfinite(z[x])) continue;
        const int b = std::clamp(static_cast<int>((z[x] - z_far) * bin_scale), 0, o.histogram_bins - 1);
        count[static_cast<size_t>(b)] += 1.0;
        weight[static_cast<size_t>(b)] += mean_grad > 0.0 ? g[x] / mean_grad : 0.0;
      }
    }
  }
  const double total = std::max<double>(1.0, static_cast<double>(surface));
  s.histogram.resize(count.size());
  for (size_t b = 0; b < count.size(); ++b) s.histogram[b] = count[b] / total;
  const size_t n = static_cast<size_t>(o.clusters);
  s.occupancy.assign(n, 0.0);
  s.texture.assign(n, 0.0);
  s.saliency.assign(n, 0.0);
  for (size_t b = 0; b < count.size(); ++b) {
    const size_t c = std::min(n - 1, b * n / count.size());
    s.occupancy[c] += count[b] / total;
    s.texture[c] += weight[b] / total;  // sums to 1 over clusters (mean-normalised weights)
  }
  const double step = (z_near - z_far) / static_cast<double>(n);
  for (size_t c = 0; c < n; ++c) {
    double w = 1.0;
    if (o.nearness_weight) {
      const double d = observer_z - (z_far + (static_cast<double>(c) + 0.5) * step);
      w = std::pow((observer_z - z_near) / d, 2.0);
    }
    s.saliency[c] = w * (s.occupancy[c] + o.colour_weight * s.texture[c]);
  }
  return s;
}

}  // namespace lfd
