#pragma once
// The bandwidth saving of display-aware reduction (thesis 3.6–3.7) as rate–distortion: the
// reduced packed stream against coding every camera view in full — all views tiled into one
// H.264 stream, and one stream per camera — at several CRFs, each point's quality measured end
// to end (coding_quality.h), and the saving at equal quality as a Bjøntegaard delta rate.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "lfd/lightfield/capture_frames.h"
#include "lfd/transmit/frame_packing.h"

namespace lfd {

struct RateDistortionOptions {
  std::vector<int> crfs = {18, 23, 28, 33, 38};  // x264 constant rate factors, one point each
  std::string preset = "veryfast";               // x264 speed preset for every stream
  int quality_frames = 3;  // frames converted to every module for the end-to-end PSNR
  PackMode pack_mode = PackMode::kMask;
  void Check() const;
};

struct RatePoint {
  int crf = 0;
  double bytes_per_frame = 0;  // all the method's streams together
  double bitrate_mbps = 0;     // at 25 fps
  double end_to_end_psnr_db = 0;
};

struct RateCurve {
  std::string method;  // "packed" (display-aware), "tiled" (one stream of all views), "per_camera"
  std::vector<RatePoint> points;  // by CRF
};

struct RateDistortionStudy {
  int frames = 0;
  std::vector<RateCurve> curves;  // packed, tiled, per_camera
  // Bitrate change of the packed stream at equal end-to-end PSNR against each full-view
  // method, in percent (negative: a saving); empty where the curves' PSNR ranges do not overlap.
  std::optional<double> bd_rate_vs_tiled, bd_rate_vs_per_camera;
};

// Codes frames [first, last) of `capture` placed in `display` three ways at every CRF.
RateDistortionStudy StudyRateDistortion(const Display& display, const CaptureFolder& capture,
                                        const Sim3d& display_from_world, int first, int last,
                                        const RateDistortionOptions& options);

// Bjøntegaard delta rate of `test` against `reference`, in percent: log-rate fitted as a
// polynomial (cubic with four or more points) of PSNR for each, the mean difference over the
// PSNR range both cover. Empty without overlap or with fewer than two points.
std::optional<double> BjontegaardDeltaRate(const RateCurve& test, const RateCurve& reference);

// Bitrate (Mbit/s, logarithmic) against end-to-end PSNR, a line per method, as a picture.
cv::Mat PlotRateDistortion(const RateDistortionStudy& study, const std::string& title);

nlohmann::json RateDistortionJson(const RateDistortionStudy& study);

}  // namespace lfd
