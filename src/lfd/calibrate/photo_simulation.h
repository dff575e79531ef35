#pragma once
// The photographs calibration works from, simulated (docs/calibration.md): a camera looks at
// the diffuser-covered screen while one module projects one pattern. Each camera pixel's ray
// meets the screen plane; the diffuser there shows the light of every module pixel whose ray —
// directly, or reflected by a side mirror (display copies ±1, ±2) — reaches that point through
// the true geometry (warps included); then the camera's vignetting, blur, noise and 8-bit
// quantisation. Beyond the screen the frame is dark.

#include <cstdint>

#include <opencv2/core.hpp>

#include "lfd/capture/camera.h"
#include "lfd/display/display.h"

namespace lfd {

struct PhotoOptions {
  double gain = 200.0;        // photo level of a full-white module pixel at the image centre
  double black_level = 6.0;   // photo level of the dark frame
  double vignetting = 1.0;    // exponent weight of the cos⁴ fall-off (0: none)
  double blur_px = 0.8;       // σ of the camera's Gaussian blur, in camera pixels
  double noise = 2.0;         // σ of the sensor noise, in levels
  uint32_t seed = 1;
  void Check() const;
};

// A camera for photographing the screen of `display`: `width` × `height` at the observer line's
// centre, looking at the screen centre, the screen filling 90% of the frame's width or height,
// with a mild barrel distortion (k1 = −0.05) as a real lens has. World frame = display mm.
Camera DefaultCalibrationCamera(const Display& display, int width = 1920, int height = 1080);

// What `camera` photographs while module `module` of `truth` shows `pattern` (CV_8UC1 of the
// module's resolution). CV_8UC1 of the camera's size.
cv::Mat SimulatePhoto(const Display& truth, const Camera& camera, int module, const cv::Mat& pattern, const PhotoOptions& options);

}  // namespace lfd
