#include "lfd/retarget/retarget_plots.h"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace lfd {
namespace {

const cv::Scalar kColours[] = {{200, 120, 0}, {0, 140, 255}, {60, 170, 60}, {180, 0, 180}, {0, 0, 200}};
const cv::Scalar kInk(40, 40, 40), kRed(0, 0, 220), kGreen(0, 160, 0), kGrid(225, 225, 225);

void Text(cv::Mat& im, const std::string& s, cv::Point p, double scale = 0.45, cv::Scalar c = kInk) {
  cv::putText(im, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

// A plot area [x0, x1] × [y0, y1] in data units mapped into a pixel rectangle.
struct Axes {
  cv::Rect box;
  double x0, x1, y0, y1;
  cv::Point At(double x, double y) const {
    return {box.x + static_cast<int>((x - x0) / (x1 - x0) * box.width + 0.5),
            box.y + box.height - static_cast<int>((y - y0) / (y1 - y0) * box.height + 0.5)};
  }
  void Frame(cv::Mat& im, const std::string& xlabel, const std::string& ylabel) const {
    cv::rectangle(im, box, kInk, 1);
    Text(im, fmt::format("{:.0f}", x0), {box.x - 10, box.y + box.height + 16});
    Text(im, fmt::format("{:.0f}", x1), {box.x + box.width - 30, box.y + box.height + 16});
    Text(im, xlabel, {box.x + box.width / 2 - 60, box.y + box.height + 32});
    if (!ylabel.empty()) {
      Text(im, fmt::format("{:.0f}", y1), {box.x - 48, box.y + 10});
      Text(im, fmt::format("{:.0f}", y0), {box.x - 48, box.y + box.height});
      Text(im, ylabel, {box.x, box.y - 8});
    }
  }
};

}  // namespace

cv::Mat PlotRetargetCurves(const RetargetRanges& r, const std::vector<NamedRetarget>& curves,
                           const DepthSaliency* saliency) {
  cv::Mat im(560, 760, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axes a{{70, 40, 660, 460}, r.scene_far, r.scene_near, r.display_far - 50, r.display_near + 50};
  if (saliency) {
    const double top = *std::max_element(saliency->saliency.begin(), saliency->saliency.end());
    const size_t n = saliency->saliency.size();
    for (size_t i = 0; i < n; ++i) {
      const double from = r.scene_far + (r.scene_near - r.scene_far) * static_cast<double>(i) / n;
      const double to = r.scene_far + (r.scene_near - r.scene_far) * static_cast<double>(i + 1) / n;
      const int shade = 255 - static_cast<int>(70 * (top > 0 ? saliency->saliency[i] / top : 0));
      cv::rectangle(im, cv::Rect(a.At(from, a.y1), a.At(to, a.y0)), cv::Scalar(shade, 255, 255), cv::FILLED);
    }
  }
  for (double y : {r.display_far, r.display_near}) cv::line(im, a.At(a.x0, y), a.At(a.x1, y), kGreen, 1);
  cv::line(im, a.At(a.x0, 0), a.At(a.x1, 0), kRed, 1);
  for (size_t c = 0; c < curves.size(); ++c) {
    std::vector<cv::Point> pts;
    for (int k = 0; k <= 400; ++k) {
      const double z = r.scene_far + (r.scene_near - r.scene_far) * k / 400.0;
      pts.push_back(a.At(z, curves[c].retarget.DisplayZ(z)));
    }
    cv::polylines(im, pts, false, kColours[c % 5], 2, cv::LINE_AA);
    Text(im, curves[c].name, {a.box.x + 10, a.box.y + 20 + 20 * static_cast<int>(c)}, 0.55, kColours[c % 5]);
  }
  a.Frame(im, "placed scene depth z (mm)", "display depth z' (mm)");
  if (saliency) Text(im, "shading: cluster saliency", {a.box.x + a.box.width - 210, a.box.y + a.box.height - 10});
  return im;
}

cv::Mat PlotDepthHistograms(const RetargetRanges& r, const DepthSaliency& s, const std::vector<NamedRetarget>& after) {
  const int panel = 150, width = 760;
  cv::Mat im((panel + 20) * static_cast<int>(1 + after.size()) + 20, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const size_t bins = s.histogram.size();
  const double step = (r.scene_near - r.scene_far) / static_cast<double>(bins);
  // All panels share one depth axis: the scene's range and the display's, whichever is wider.
  const double x0 = std::min(r.scene_far, r.display_far) - 50, x1 = std::max(r.scene_near, r.display_near) + 50;
  for (size_t p = 0; p <= after.size(); ++p) {
    const int top = 20 + static_cast<int>(p) * (panel + 20);
    std::vector<double> h(bins, 0.0);
    // After a function the same pixels land in display depth bins of the same width.
    for (size_t b = 0; b < bins; ++b) {
      const double z = r.scene_far + (b + 0.5) * step;
      const double zd = p == 0 ? z : after[p - 1].retarget.DisplayZ(z);
      const int k = static_cast<int>((zd - r.scene_far) / step);
      if (k >= 0 && k < static_cast<int>(bins)) h[static_cast<size_t>(k)] += s.histogram[b];
    }
    const double hmax = std::max(1e-12, *std::max_element(h.begin(), h.end()));
    const Axes a{{70, top, width - 100, panel - 30}, x0, x1, 0, hmax};
    for (double y : {r.display_far, r.display_near}) cv::line(im, a.At(y, 0), a.At(y, hmax), kGreen, 1);
    cv::line(im, a.At(0, 0), a.At(0, hmax), kRed, 1);
    for (size_t b = 0; b < bins; ++b) {
      if (h[b] <= 0) continue;
      const double z = r.scene_far + b * step;
      cv::rectangle(im, cv::Rect(a.At(z, h[b]), a.At(z + step, 0)), kColours[p % 5], cv::FILLED);
    }
    cv::rectangle(im, a.box, kInk, 1);
    Text(im, p == 0 ? "scene (placed depth, mm)" : after[p - 1].name + " (display depth, mm)",
         {a.box.x + 8, a.box.y + 16}, 0.5);
    Text(im, fmt::format("{:.0f}", x0), {a.box.x - 10, a.box.y + a.box.height + 16});
    Text(im, fmt::format("{:.0f}", x1), {a.box.x + a.box.width - 30, a.box.y + a.box.height + 16});
  }
  return im;
}

}  // namespace lfd
