#include "lfd/emulate/conversion_quality.h"

#include <algorithm>
#include <cmath>

#include "lfd/emulate/emulator.h"
#include "lfd/emulate/module_images.h"
#include "lfd/emulate/observer_eyes.h"
#include "lfd/lightfield/conversion_table.h"
#include "lfd/lightfield/plain_converter.h"
#include "lfd/scene/placement.h"
#include "lfd/scene/ray_tracer.h"
#include "lfd/scene/render_outputs.h"
#include "lfd/scene/renderers.h"
#include "lfd/util/error.h"
#include "lfd/util/timer.h"

namespace lfd {
namespace {

double RadToDeg(double r) { return r * 180.0 / M_PI; }

ImageMetrics Mean(const std::vector<ImageMetrics>& all) {
  ImageMetrics mean;
  for (const ImageMetrics& m : all) {
    mean.psnr_db += m.psnr_db / static_cast<double>(all.size());
    mean.ssim += m.ssim / static_cast<double>(all.size());
    mean.rmse += m.rmse / static_cast<double>(all.size());
  }
  return mean;
}

// Camera directions seen from the screen centre, in the display's horizontal plane (radians,
// 0 = straight ahead, sorted).
std::vector<double> CameraAngles(const Rig& placed, const Sim3d& display_from_world) {
  std::vector<double> angles;
  for (const Camera& c : placed.cameras) {
    const Eigen::Vector3d p = display_from_world * c.Centre();
    angles.push_back(std::atan2(p.x(), p.z()));
  }
  std::sort(angles.begin(), angles.end());
  return angles;
}

}  // namespace

void ConversionQualityOptions::Check() const {
  LFD_REQUIRE(eyes >= 1 && eyes <= 1000, "eyes: expected 1…1000, got {}", eyes);
  LFD_REQUIRE(pixel_samples >= 1 && pixel_samples <= PixelSampling::kMaxPerAxis,
              "pixel_samples: expected 1…{} rays a pixel side, got {}", PixelSampling::kMaxPerAxis, pixel_samples);
}

Rig SpanningLinearRig(const Display& display, int count, int width, int height) {
  LinearRigOptions o;
  o.count = count;
  o.distance = display.observer().z() / 1000.0;
  o.baseline = 2.0 * o.distance * std::tan(0.5 * display.fov_deg() * M_PI / 180.0);
  o.width = width;
  o.height = height;
  o.fov_deg = display.fov_deg() + 5.0;
  return MakeLinearRig(fmt::format("span{}", count), o);
}

double CamerasNeeded(const Display& display) { return display.fov_deg() / display.angular_resolution_deg(); }

QualityReference MakeQualityReference(const Scene& scene, const Display& display,
                                      const ConversionQualityOptions& options, const ModuleImages* truth) {
  options.Check();
  const RayTracer tracer(scene, DisplayFromWorld(scene, display));
  ModuleImages traced;
  if (truth == nullptr) {
    for (int m = 0; m < display.num_modules(); ++m) traced.images.push_back(RenderModule(tracer, display, m, {}, options.sampling()).colour);
    truth = &traced;
  }
  const Emulator emulator(display);
  QualityReference r;
  r.eyes = ObserverLineEyes(display, options.eyes);
  for (const Eigen::Vector3d& eye : r.eyes) {
    r.emulated_truth.push_back(emulator.Render(*truth, eye).image);
    r.pinhole.push_back(RenderView(tracer, display, eye, emulator.width(), emulator.height(), {}, options.sampling()).colour);
  }
  return r;
}

ViewScores ScoreModuleImages(const Display& display, const ModuleImages& images, const QualityReference& reference,
                             const ConversionQualityOptions& options) {
  const Emulator emulator(display);
  ViewScores s;
  std::vector<ImageMetrics> vs_truth, vs_pinhole;
  for (size_t i = 0; i < reference.eyes.size(); ++i) {
    cv::Mat view = emulator.Render(images, reference.eyes[i]).image;
    EyeQuality e{reference.eyes[i], CompareImages(reference.emulated_truth[i], view, cv::Mat(), options.ssim),
                 CompareImages(reference.pinhole[i], view, cv::Mat(), options.ssim)};
    vs_truth.push_back(e.vs_truth);
    vs_pinhole.push_back(e.vs_pinhole);
    s.eyes.push_back(e);
    s.views.push_back(std::move(view));
  }
  s.mean_vs_truth = Mean(vs_truth);
  s.mean_vs_pinhole = Mean(vs_pinhole);
  return s;
}

RigQuality MeasurePlainConversion(const Scene& scene, const Display& display, const Rig& rig,
                                  const QualityReference& reference, const ConversionQualityOptions& options) {
  options.Check();
  LFD_REQUIRE(rig.cameras.size() >= 2, "rig {}: plain conversion needs at least two cameras, got {}", rig.name,
              rig.cameras.size());
  const Rig placed = PlaceRigOnObserverLine(rig, scene, display);
  const Sim3d display_from_world = DisplayFromWorld(scene, display);
  RigQuality q;
  q.rig = rig.name;
  q.cameras = static_cast<int>(rig.cameras.size());
  const std::vector<double> angles = CameraAngles(placed, display_from_world);
  const double span = angles.back() - angles.front();
  q.spacing_deg = RadToDeg(span / (angles.size() - 1));
  q.spacing_in_phi = q.spacing_deg / display.angular_resolution_deg();
  q.fov_coverage = RadToDeg(span) / display.fov_deg();

  Timer timer;
  const RayTracer world_tracer(scene, Sim3d(), 0);
  std::vector<cv::Mat> frame;
  for (const Camera& c : placed.cameras) frame.push_back(RenderCamera(world_tracer, c, options.sampling()).colour);
  q.capture_s = timer.ElapsedSeconds();

  timer.Restart();
  const EntryComputer computer({&display, &placed, display_from_world});
  ModuleImages converted;
  for (int m = 0; m < display.num_modules(); ++m) {
    converted.images.push_back(ConvertModuleOnTheFly(computer, display, m, frame));
  }
  q.convert_s = timer.ElapsedSeconds();

  q.scores = ScoreModuleImages(display, converted, reference, options);
  return q;
}

}  // namespace lfd
