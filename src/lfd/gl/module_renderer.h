#pragma once
// The back end's second half (docs/gl.md): a replayed frame's triangles re-rendered for each
// module of the display, headless on Mesa (EGL surfaceless; llvmpipe here, a GPU's driver
// where there is one).
//
// The program's eye space is mapped into the display (thesis 2.6's region-of-interest rule):
// the observer stands at the program's eye; the central plane — at the hint's distance, or by
// default the depth of the centre of what the frame draws — goes onto the screen, the
// program's field of view there onto the screen's width and height, and depth scales with the
// observer's distance so that perspective from the observer is the program's own. Each vertex
// is then projected exactly with the module's horizontal-parallax-only projection (thesis eq.
// 2.2: horizontally from the module — or its mirror image, as a virtual module — vertically from
// the observer line), in a vertex shader; edges between vertices are straight in the module's
// image, so a triangle bends only as much as its size allows (docs/gl.md).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lfd/display/display.h"
#include "lfd/gl/gl_replay.h"
#include "lfd/gl/shader_draws.h"

namespace lfd {

// display mm = display_from_eye · (eye, 1).
struct EyeToDisplay {
  Eigen::Matrix<double, 3, 4> display_from_eye = Eigen::Matrix<double, 3, 4>::Identity();
  double central_distance = 0.0;  // eye-space distance mapped onto the screen
  // Shader programs, from clip coordinates (x, y, w): display mm = V·(1 − w/c) + (kx·x, ky·y, 0)/c
  // (the same rule: w is the distance in front of the eye for a perspective projection).
  double clip_kx = 0.0, clip_ky = 0.0;
  Eigen::Vector3d Apply(const Eigen::Vector3d& eye) const { return display_from_eye.leftCols<3>() * eye + display_from_eye.col(3); }
};

// InputError when the frame draws nothing or its projection is not a perspective frustum (or,
// for the fixed-function pipeline, orthographic). `shader_depths`: where the frame's shader
// draws lie (ShaderDraws::Measure), which the default central plane takes into account.
EyeToDisplay MapEyeToDisplay(const EyeFrame& frame, const Display& display, std::optional<double> central_distance = {},
                             const std::optional<ClipDepthRange>& shader_depths = {});

struct ModuleRender {
  cv::Mat colour;  // CV_8UC3 BGR, the module's resolution, top row first
  cv::Mat depth;   // CV_32F display z (mm) of what each pixel shows; +inf where nothing is drawn
};

class ModuleRenderer {
 public:
  // An EGL surfaceless OpenGL 3.3 core context and a framebuffer of the modules' size.
  // InputError saying what is missing when there is no such EGL or GL.
  explicit ModuleRenderer(const Display& display);
  ~ModuleRenderer();
  ModuleRenderer(const ModuleRenderer&) = delete;
  ModuleRenderer& operator=(const ModuleRenderer&) = delete;

  // The whole frame — the CPU replay's triangles and the shader programs' draws — mapped into
  // the display (central plane: `central_distance`, else the frame's hint, else its centre's
  // depth), for every module that follows; returns the mapping.
  EyeToDisplay SetFrame(const EyeFrame& frame, std::optional<double> central_distance = {});
  // What the frame could not draw, once each (the replay's and the shader draws').
  const std::vector<std::string>& skipped() const;
  // The frame's triangles, in display mm, uploaded once for every module that follows.
  void SetTriangles(const std::vector<EyeTriangle>& triangles, const EyeToDisplay& mapping, const Eigen::Vector4f& clear_colour);
  ModuleRender Render(int module);
  std::string renderer() const;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lfd
