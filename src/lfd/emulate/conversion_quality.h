#pragma once
// How good plain light field conversion looks (thesis 2.7.3, Figure 2.10, eq. 2.13): a rig
// standing on the display's observer line captures a scene by ray tracing, the capture is
// converted into module images, and what eyes on the observer line would see of them
// (emulated) is compared with the ground truth: the emulated view of the ray-traced module
// images (the conversion's own error) and the ray-traced pinhole view (all error, including
// the display's own depth blur). The thesis' claim is that quality depends on camera spacing,
// and that about N_cc = FOV / Φ cameras (the display's field of view over its angular
// resolution) are needed.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lfd/capture/rig.h"
#include "lfd/display/display.h"
#include "lfd/emulate/metrics.h"
#include "lfd/emulate/module_images.h"
#include "lfd/scene/renderers.h"
#include "lfd/scene/scene.h"

namespace lfd {

struct ConversionQualityOptions {
  // Eyes along the observer line (ObserverLineEyes: the zone that sees the whole screen).
  int eyes = 5;
  // SSIM costs about 0.5 s per 1066×600 pair on two cores; false leaves it at 0.
  bool ssim = true;
  // Rays per pixel side of every ray-traced picture: cameras, module images and pinhole
  // views (renderers.h PixelSampling; the ground truth's 3 by default).
  int pixel_samples = PixelSampling::kGroundTruthPerAxis;
  PixelSampling sampling() const { return PixelSampling{pixel_samples}; }
  void Check() const;
};

// The ground truth for one scene on one display, computed once for every rig.
struct QualityReference {
  std::vector<Eigen::Vector3d> eyes;   // display mm
  std::vector<cv::Mat> emulated_truth;  // the emulator over the ray-traced module images
  std::vector<cv::Mat> pinhole;         // ray-traced pinhole views through the screen
};
// `truth`: the ray-traced module images when already at hand (else they are traced here).
QualityReference MakeQualityReference(const Scene& scene, const Display& display,
                                      const ConversionQualityOptions& options, const ModuleImages* truth = nullptr);

struct EyeQuality {
  Eigen::Vector3d eye;
  ImageMetrics vs_truth;    // against the emulated ray-traced module images
  ImageMetrics vs_pinhole;  // against the pinhole view
};

// Module images from some converter, seen by the reference's eyes and scored.
struct ViewScores {
  std::vector<EyeQuality> eyes;
  ImageMetrics mean_vs_truth, mean_vs_pinhole;  // PSNR averaged in dB
  std::vector<cv::Mat> views;                   // the emulated views
};
ViewScores ScoreModuleImages(const Display& display, const ModuleImages& images, const QualityReference& reference,
                             const ConversionQualityOptions& options);

struct RigQuality {
  std::string rig;
  int cameras = 0;
  // Mean angle between neighbouring cameras seen from the screen centre, in degrees and in
  // multiples of the display's angular resolution Φ.
  double spacing_deg = 0.0, spacing_in_phi = 0.0;
  // Share of the display's field of view (seen from the screen centre) the cameras span.
  double fov_coverage = 0.0;
  ViewScores scores;  // of the converted module images
  double capture_s = 0.0, convert_s = 0.0;
};

// Captures `scene` with `rig` stood on `display`'s observer line (PlaceRigOnObserverLine),
// converts every module by plain conversion and scores the emulated views.
RigQuality MeasurePlainConversion(const Scene& scene, const Display& display, const Rig& rig,
                                  const QualityReference& reference, const ConversionQualityOptions& options);

// N cameras spread over the display's field of view from its observer line (linear18's layout
// for lfd72), width × height pixels, a horizontal field of view 5° wider than the display's.
Rig SpanningLinearRig(const Display& display, int count, int width, int height);

// N_cc of thesis eq. 2.13: field of view over angular resolution.
double CamerasNeeded(const Display& display);

}  // namespace lfd
