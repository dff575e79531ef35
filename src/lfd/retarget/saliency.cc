#include "lfd/retarget/saliency.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "lfd/util/error.h"
#include "lfd/util/parallel.h"

namespace lfd {

void SaliencyOptions::Check() const {
  LFD_REQUIRE(clusters >= 1 && clusters <= 4096, "retarget option clusters = {}: expected 1…4096", clusters);
  LFD_REQUIRE(histogram_bins >= clusters && histogram_bins <= 65536 && histogram_bins % clusters == 0,
              "retarget option histogram_bins = {}: expected a multiple of clusters ({}) up to 65536", histogram_bins,
              clusters);
  LFD_REQUIRE(std::isfinite(colour_weight) && colour_weight >= 0.0,
              "retarget option colour_weight = {}: expected a finite value ≥ 0", colour_weight);
  LFD_REQUIRE(peak_window >= 0 && peak_window <= histogram_bins,
              "retarget option peak_window = {}: expected 0 … histogram_bins ({})", peak_window, histogram_bins);
  LFD_REQUIRE(std::isfinite(nearness_exponent) && nearness_exponent >= 0.0 && nearness_exponent <= 8.0,
              "retarget option nearness_exponent = {}: expected 0 … 8", nearness_exponent);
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
  // Per view (in parallel, each its own histograms, merged in order: the same sums whatever the
  // thread count): the dilated gradient magnitude |∂x| + |∂y| of the grey image (8-bit, Sobel
  // / 8), then every surface pixel's depth step, counted and summed with its gradient.
  for (size_t v = 0; v < views.size(); ++v) {
    const SaliencyView& view = views[v];
    LFD_REQUIRE(!view.colour.empty() && view.colour.type() == CV_8UC3 && view.depth.type() == CV_32F &&
                    view.colour.size() == view.depth.size(),
                "saliency view {}: expected a CV_8UC3 colour and a CV_32F depth of one size", v);
  }
  const size_t bins = static_cast<size_t>(o.histogram_bins);
  std::vector<std::vector<double>> counts(views.size(), std::vector<double>(bins, 0.0)), grads = counts;
  const double bin_scale = o.histogram_bins / (z_near - z_far);
  ParallelFor(static_cast<int64_t>(views.size()), 1, [&](int64_t begin, int64_t end, int) {
    cv::Mat grey, gx, gy, ax, ay, mag;
    for (int64_t v = begin; v < end; ++v) {
      const SaliencyView& view = views[static_cast<size_t>(v)];
      cv::cvtColor(view.colour, grey, cv::COLOR_BGR2GRAY);
      cv::Sobel(grey, gx, CV_16S, 1, 0, 3);
      cv::Sobel(grey, gy, CV_16S, 0, 1, 3);
      cv::convertScaleAbs(gx, ax, 1.0 / 8);
      cv::convertScaleAbs(gy, ay, 1.0 / 8);
      cv::add(ax, ay, mag);
      if (o.dilate_radius > 0) {
        const int k = 2 * o.dilate_radius + 1;
        cv::dilate(mag, mag, cv::getStructuringElement(cv::MORPH_RECT, {k, k}));
      }
      double* count = counts[static_cast<size_t>(v)].data();
      double* grad = grads[static_cast<size_t>(v)].data();
      // Integer sums keep the inner loop short (exact: at most 2^31 pixels of 255 each).
      std::vector<int64_t> view_count(bins, 0), view_grad(bins, 0);
      for (int y = 0; y < mag.rows; ++y) {
        const float* z = view.depth.ptr<float>(y);
        const uint8_t* g = mag.ptr<uint8_t>(y);
        for (int x = 0; x < mag.cols; ++x) {
          if (!std::isfinite(z[x])) continue;
          const float f = static_cast<float>((z[x] - z_far) * bin_scale);
          const int b = f <= 0.0f ? 0 : f >= static_cast<float>(bins - 1) ? static_cast<int>(bins - 1) : static_cast<int>(f);
          ++view_count[static_cast<size_t>(b)];
          view_grad[static_cast<size_t>(b)] += g[x];
        }
      }
      for (size_t b = 0; b < bins; ++b) {
        count[b] = static_cast<double>(view_count[b]);
        grad[b] = static_cast<double>(view_grad[b]);
      }
    }
  });
  std::vector<double> count(bins, 0.0), weight(bins, 0.0);
  double grad_sum = 0.0, surface = 0.0;
  for (size_t v = 0; v < views.size(); ++v) {
    for (size_t b = 0; b < bins; ++b) {
      count[b] += counts[v][b];
      weight[b] += grads[v][b];
      surface += counts[v][b];
      grad_sum += grads[v][b];
    }
  }
  // Mean-normalised gradient weights: |∇I| / mean |∇I| over all surface pixels.
  const double mean_grad = surface > 0.0 ? grad_sum / surface : 0.0;
  for (double& w : weight) w = mean_grad > 0.0 ? w / mean_grad : 0.0;
  const double total = std::max<double>(1.0, static_cast<double>(surface));
  s.histogram.resize(count.size());
  for (size_t b = 0; b < count.size(); ++b) s.histogram[b] = count[b] / total;
  // Surfaces that stand out of the histogram's running median (objects facing the viewer)
  // against those spread thinly over depth (a ground seen at a slant): the share of a step's
  // pixels above the median of the steps around it.
  std::vector<double> keep(count.size(), 1.0);
  if (o.peak_window > 1) {
    const int half = o.peak_window / 2;
    std::vector<double> window;
    for (int b = 0; b < o.histogram_bins; ++b) {
      window.clear();
      for (int k = std::max(0, b - half); k <= std::min(o.histogram_bins - 1, b + half); ++k) {
        window.push_back(count[static_cast<size_t>(k)]);
      }
      std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
      const double base = window[window.size() / 2], c = count[static_cast<size_t>(b)];
      keep[static_cast<size_t>(b)] = c > 0.0 ? std::max(0.0, c - base) / c : 0.0;
    }
  }
  const size_t n = static_cast<size_t>(o.clusters);
  s.surface.assign(n, 0.0);
  s.occupancy.assign(n, 0.0);
  s.texture.assign(n, 0.0);
  s.saliency.assign(n, 0.0);
  for (size_t b = 0; b < count.size(); ++b) {
    const size_t c = std::min(n - 1, b * n / count.size());
    s.surface[c] += count[b] / total;
    s.occupancy[c] += keep[b] * count[b] / total;
    s.texture[c] += keep[b] * weight[b] / total;  // mean-normalised weights
  }
  const double step = (z_near - z_far) / static_cast<double>(n);
  for (size_t c = 0; c < n; ++c) {
    double w = 1.0;
    if (o.nearness_exponent > 0.0) {
      const double d = observer_z - (z_far + (static_cast<double>(c) + 0.5) * step);
      w = std::pow((observer_z - z_near) / d, o.nearness_exponent);
    }
    s.saliency[c] = w * (s.occupancy[c] + o.colour_weight * s.texture[c]);
  }
  return s;
}

}  // namespace lfd
