#include "lfd/transmit/rate_distortion.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "lfd/transmit/coding_quality.h"
#include "lfd/transmit/usage_masks.h"
#include "lfd/transmit/video_coding.h"
#include "lfd/util/error.h"
#include "lfd/util/log.h"
#include "lfd/util/progress.h"

namespace lfd {
namespace {

// H.264 needs even sizes: pad at the right and bottom, crop after decoding.
cv::Mat PadEven(const cv::Mat& image) {
  cv::Mat out;
  cv::copyMakeBorder(image, out, 0, image.rows % 2, 0, image.cols % 2, cv::BORDER_REPLICATE);
  return out;
}

// All cameras in one frame, a grid of cells as large as the largest camera.
struct Tiling {
  int columns = 1, cell_w = 0, cell_h = 0, width = 0, height = 0;
  explicit Tiling(const Rig& rig) {
    const int n = static_cast<int>(rig.cameras.size());
    columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
    for (const Camera& c : rig.cameras) {
      cell_w = std::max(cell_w, c.width);
      cell_h = std::max(cell_h, c.height);
    }
    width = columns * cell_w;
    height = ((n + columns - 1) / columns) * cell_h;
    width += width % 2;
    height += height % 2;
  }
  cv::Rect Cell(size_t i, const cv::Mat& camera) const {
    return cv::Rect(static_cast<int>(i % columns) * cell_w, static_cast<int>(i / columns) * cell_h, camera.cols,
                    camera.rows);
  }
  cv::Mat Tile(const std::vector<cv::Mat>& cameras) const {
    cv::Mat out(height, width, CV_8UC3, cv::Scalar(0, 0, 0));
    for (size_t i = 0; i < cameras.size(); ++i) cameras[i].copyTo(out(Cell(i, cameras[i])));
    return out;
  }
  std::vector<cv::Mat> Untile(const cv::Mat& tiled, const std::vector<cv::Mat>& like) const {
    std::vector<cv::Mat> out;
    for (size_t i = 0; i < like.size(); ++i) out.push_back(tiled(Cell(i, like[i])).clone());
    return out;
  }
};

RatePoint Point(int crf, double bytes_per_frame, double psnr) {
  return {crf, bytes_per_frame, bytes_per_frame * 8.0 * 25.0 / 1e6, psnr};
}

// Coefficients of the least-squares polynomial y(x) of the given degree.
Eigen::VectorXd FitPolynomial(const std::vector<double>& x, const std::vector<double>& y, int degree) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(x.size()), degree + 1);
  Eigen::VectorXd b(static_cast<Eigen::Index>(x.size()));
  for (size_t i = 0; i < x.size(); ++i) {
    for (int k = 0; k <= degree; ++k) a(static_cast<Eigen::Index>(i), k) = std::pow(x[i], k);
    b(static_cast<Eigen::Index>(i)) = y[i];
  }
  return a.colPivHouseholderQr().solve(b);
}

// ∫ p(x) dx from lo to hi.
double Integrate(const Eigen::VectorXd& p, double lo, double hi) {
  double sum = 0;
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    sum += p(k) * (std::pow(hi, static_cast<double>(k + 1)) - std::pow(lo, static_cast<double>(k + 1))) / (k + 1);
  }
  return sum;
}

}  // namespace

void RateDistortionOptions::Check() const {
  LFD_REQUIRE(crfs.size() >= 2, "rate–distortion: expected at least 2 CRFs, got {}", crfs.size());
  for (int c : crfs) LFD_REQUIRE(c >= 0 && c <= 51, "rate–distortion: CRF {} outside 0…51", c);
  LFD_REQUIRE(quality_frames >= 1, "rate–distortion: quality frames must be ≥ 1, got {}", quality_frames);
}

RateDistortionStudy StudyRateDistortion(const Display& display, const CaptureFolder& capture,
                                        const Sim3d& display_from_world, int first, int last,
                                        const RateDistortionOptions& options) {
  options.Check();
  LFD_REQUIRE(first >= 0 && last <= capture.frames && first < last, "frames {}:{}: the capture has {} frames", first,
              last, capture.frames);
  const UsageMasks masks = AnalyzeUsage({&display, &capture.rig, display_from_world}).display;
  LFD_REQUIRE(masks.ViewsUsed() > 0, "{}: display {} reads no pixel of these cameras", capture.folder.string(),
              display.name());
  const PackLayout layout = MakePackLayout(masks, options.pack_mode);
  const Tiling tiling(capture.rig);
  const size_t cameras = capture.rig.cameras.size();

  // Every stream's input, in the three forms.
  std::vector<std::vector<cv::Mat>> frames;
  std::vector<cv::Mat> packed, tiled;
  std::vector<std::vector<cv::Mat>> per_camera(cameras);
  CaptureFrameReader reader(capture);
  for (int f = first; f < last; ++f) {
    frames.push_back(reader.Read(f));
    packed.push_back(PackFrame(layout, masks, frames.back()));
    tiled.push_back(tiling.Tile(frames.back()));
    for (size_t c = 0; c < cameras; ++c) per_camera[c].push_back(PadEven(frames.back()[c]));
  }
  const std::vector<int> quality = SpreadFrames(0, last - first, options.quality_frames);
  const EndToEndQuality scorer({&display, &capture.rig, display_from_world});
  // Mean end-to-end PSNR over the quality frames; received(k) gives the cameras received for
  // quality frame k (frame quality[k] of the range).
  auto end_to_end = [&](const std::function<std::vector<cv::Mat>(size_t)>& received) {
    double sum = 0;
    for (size_t k = 0; k < quality.size(); ++k) {
      sum += PsnrFromMse(scorer.Compare(frames[static_cast<size_t>(quality[k])], received(k)).Mse());
    }
    return sum / static_cast<double>(quality.size());
  };

  RateDistortionStudy study;
  study.frames = last - first;
  study.curves = {{"packed", {}}, {"tiled", {}}, {"per_camera", {}}};
  ProgressReporter progress("rd-study", static_cast<int64_t>(options.crfs.size() * 3));
  for (int crf : options.crfs) {
    H264Options h264;
    h264.crf = crf;
    h264.preset = options.preset;
    std::vector<cv::Mat> decoded;
    CodingReport r = EncodeDecodeH264(packed, h264, &decoded);
    study.curves[0].points.push_back(Point(crf, r.coded_bytes_per_frame, end_to_end([&](size_t k) {
                                             return UnpackFrame(layout, decoded[static_cast<size_t>(quality[k])]);
                                           })));
    progress.Advance();
    r = EncodeDecodeH264(tiled, h264, &decoded);
    study.curves[1].points.push_back(Point(crf, r.coded_bytes_per_frame, end_to_end([&](size_t k) {
                                             const auto q = static_cast<size_t>(quality[k]);
                                             return tiling.Untile(decoded[q], frames[q]);
                                           })));
    progress.Advance();
    double bytes = 0;
    std::vector<std::vector<cv::Mat>> received(quality.size(), std::vector<cv::Mat>(cameras));
    for (size_t c = 0; c < cameras; ++c) {
      r = EncodeDecodeH264(per_camera[c], h264, &decoded);
      bytes += r.coded_bytes_per_frame;
      const cv::Mat& like = frames[0][c];
      for (size_t k = 0; k < quality.size(); ++k) {
        received[k][c] = decoded[static_cast<size_t>(quality[k])](cv::Rect(0, 0, like.cols, like.rows)).clone();
      }
    }
    study.curves[2].points.push_back(Point(crf, bytes, end_to_end([&](size_t k) { return received[k]; })));
    progress.Advance();
    spdlog::debug("crf {}: packed {:.1f} KB {:.2f} dB, tiled {:.1f} KB {:.2f} dB, per camera {:.1f} KB {:.2f} dB", crf,
                  study.curves[0].points.back().bytes_per_frame / 1e3, study.curves[0].points.back().end_to_end_psnr_db,
                  study.curves[1].points.back().bytes_per_frame / 1e3, study.curves[1].points.back().end_to_end_psnr_db,
                  study.curves[2].points.back().bytes_per_frame / 1e3, study.curves[2].points.back().end_to_end_psnr_db);
  }
  progress.Done();
  study.bd_rate_vs_tiled = BjontegaardDeltaRate(study.curves[0], study.curves[1]);
  study.bd_rate_vs_per_camera = BjontegaardDeltaRate(study.curves[0], study.curves[2]);
  return study;
}

std::optional<double> BjontegaardDeltaRate(const RateCurve& test, const RateCurve& reference) {
  if (test.points.size() < 2 || reference.points.size() < 2) return std::nullopt;
  auto fit = [](const RateCurve& c, double* lo, double* hi) {
    std::vector<double> psnr, log_rate;
    for (const RatePoint& p : c.points) {
      psnr.push_back(p.end_to_end_psnr_db);
      log_rate.push_back(std::log10(std::max(p.bytes_per_frame, 1e-9)));
    }
    *lo = *std::min_element(psnr.begin(), psnr.end());
    *hi = *std::max_element(psnr.begin(), psnr.end());
    return FitPolynomial(psnr, log_rate, std::min(3, static_cast<int>(psnr.size()) - 1));
  };
  double lo_t, hi_t, lo_r, hi_r;
  const Eigen::VectorXd pt = fit(test, &lo_t, &hi_t), pr = fit(reference, &lo_r, &hi_r);
  const double lo = std::max(lo_t, lo_r), hi = std::min(hi_t, hi_r);
  if (!(hi > lo)) return std::nullopt;
  const double mean_diff = (Integrate(pt, lo, hi) - Integrate(pr, lo, hi)) / (hi - lo);
  return (std::pow(10.0, mean_diff) - 1.0) * 100.0;
}

cv::Mat PlotRateDistortion(const RateDistortionStudy& study, const std::string& title) {
  const int w = 900, h = 600, left = 80, right = 30, top = 50, bottom = 60;
  cv::Mat plot(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double r0 = 1e30, r1 = 0, q0 = 1e30, q1 = 0;
  for (const RateCurve& c : study.curves) {
    for (const RatePoint& p : c.points) {
      r0 = std::min(r0, p.bitrate_mbps);
      r1 = std::max(r1, p.bitrate_mbps);
      q0 = std::min(q0, p.end_to_end_psnr_db);
      q1 = std::max(q1, p.end_to_end_psnr_db);
    }
  }
  const double lr0 = std::floor(std::log10(std::max(r0, 1e-3))), lr1 = std::ceil(std::log10(std::max(r1, 1e-3)));
  q0 = std::floor(q0) - 1;
  q1 = std::ceil(q1) + 1;
  auto to_px = [&](double rate, double psnr) {
    const double x = (std::log10(std::max(rate, 1e-3)) - lr0) / std::max(lr1 - lr0, 1e-9);
    const double y = (psnr - q0) / std::max(q1 - q0, 1e-9);
    return cv::Point(left + static_cast<int>(x * (w - left - right)), h - bottom - static_cast<int>(y * (h - top - bottom)));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (double e = lr0; e <= lr1; e += 1) {
    for (int m = 1; m < 10; ++m) {
      const double rate = m * std::pow(10.0, e);
      if (std::log10(rate) > lr1) break;
      cv::line(plot, to_px(rate, q0), to_px(rate, q1), m == 1 ? grey : cv::Scalar(235, 235, 235), 1);
    }
    cv::putText(plot, fmt::format("{:g}", std::pow(10.0, e)), to_px(std::pow(10.0, e), q0) + cv::Point(-10, 20),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  for (double q = q0; q <= q1; q += 1) {
    cv::line(plot, to_px(std::pow(10.0, lr0), q), to_px(std::pow(10.0, lr1), q), grey, 1);
    cv::putText(plot, fmt::format("{:.0f}", q), to_px(std::pow(10.0, lr0), q) + cv::Point(-35, 5),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  cv::putText(plot, "bitrate at 25 fps (Mbit/s)", cv::Point(w / 2 - 100, h - 15), cv::FONT_HERSHEY_SIMPLEX, 0.55, black,
              1, cv::LINE_AA);
  cv::putText(plot, "end-to-end PSNR (dB)", cv::Point(5, top - 15), cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1,
              cv::LINE_AA);
  cv::putText(plot, title, cv::Point(left + 170, top - 15), cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1, cv::LINE_AA);
  const cv::Scalar colours[] = {cv::Scalar(40, 40, 220), cv::Scalar(200, 120, 20), cv::Scalar(30, 160, 30)};
  const char* labels[] = {"packed (display-aware)", "all views tiled, one stream", "one stream per camera"};
  for (size_t i = 0; i < study.curves.size() && i < 3; ++i) {
    const RateCurve& c = study.curves[i];
    for (size_t k = 0; k < c.points.size(); ++k) {
      const cv::Point p = to_px(c.points[k].bitrate_mbps, c.points[k].end_to_end_psnr_db);
      cv::circle(plot, p, 4, colours[i], cv::FILLED, cv::LINE_AA);
      if (k > 0) {
        cv::line(plot, to_px(c.points[k - 1].bitrate_mbps, c.points[k - 1].end_to_end_psnr_db), p, colours[i], 2,
                 cv::LINE_AA);
      }
    }
    const cv::Point legend(w - right - 260, h - bottom - 20 - 22 * static_cast<int>(2 - i));
    cv::line(plot, legend, legend + cv::Point(25, 0), colours[i], 2, cv::LINE_AA);
    cv::putText(plot, labels[i], legend + cv::Point(32, 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  }
  return plot;
}

nlohmann::json RateDistortionJson(const RateDistortionStudy& study) {
  nlohmann::json curves = nlohmann::json::array();
  for (const RateCurve& c : study.curves) {
    nlohmann::json points = nlohmann::json::array();
    for (const RatePoint& p : c.points) {
      points.push_back({{"crf", p.crf},
                        {"bytes_per_frame", p.bytes_per_frame},
                        {"bitrate_mbps_25fps", p.bitrate_mbps},
                        {"end_to_end_psnr_db", p.end_to_end_psnr_db}});
    }
    curves.push_back({{"method", c.method}, {"points", points}});
  }
  auto optional = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  return {{"frames", study.frames},
          {"curves", curves},
          {"bd_rate_percent_vs_tiled", optional(study.bd_rate_vs_tiled)},
          {"bd_rate_percent_vs_per_camera", optional(study.bd_rate_vs_per_camera)}};
}

}  // namespace lfd
