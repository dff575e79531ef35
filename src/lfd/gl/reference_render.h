#pragma once
// The back end against the ray tracer (docs/gl.md "Against the ray tracer"): a replayed frame's
// triangles, placed in the display as the back end places them, ray-traced along every module
// pixel's rendering ray — the exact image of those flat triangles, where the back end draws
// each triangle with straight edges between exactly projected vertices.

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lfd/display/display.h"
#include "lfd/gl/gl_replay.h"
#include "lfd/gl/module_renderer.h"
#include "lfd/scene/scene.h"

namespace lfd {

// The triangles as a scene in display mm (display_from_world the identity), one mesh per flat
// colour, shaded with their colours as they are (ambient 1, no diffuse); background the
// program's clear colour.
Scene SceneOfTriangles(const EyeFrame& frame, const EyeToDisplay& mapping);

// What a shader program of ours says it drew (gl_core_model_app's DRAWN.json): a model file,
// the program's projection, and each instance's eye_from_model.
struct DrawnModel {
  std::string model;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();
  std::vector<Eigen::Matrix4d> eye_from_model;
  Eigen::Vector3f tint = Eigen::Vector3f::Ones();
};
DrawnModel ReadDrawnModel(const std::filesystem::path& file);  // InputError naming the file and field

// The display_from_eye the shader mapping (clip coordinates → display mm) amounts to for a
// program with this projection: affine in eye space, as clip coordinates are.
Eigen::Matrix<double, 3, 4> ShaderDisplayFromEye(const EyeToDisplay& mapping, const Eigen::Matrix4d& projection, const Display& display);

// The drawn model, each instance placed in the display as the back end maps the program's
// draws, unlit (its texture times the tint); background the program's clear colour.
Scene SceneOfDrawnModel(const DrawnModel& drawn, const EyeToDisplay& mapping, const Display& display, const Eigen::Vector4f& clear_colour);

struct ModuleComparison {
  int module = 0;
  double psnr_db = 0.0;         // colour, every pixel
  double mean_abs_dz_mm = 0.0;  // over pixels both draw
  double max_abs_dz_mm = 0.0;
  double coverage_mismatch = 0.0;  // share of pixels that one of the two draws and the other does not
  // How far, on average, the back end's colour edges lie from the ray tracer's, in pixels: the
  // pixels whose colour differs (by more than 48 levels in a channel) over the reference's edge
  // pixels (those differing so from a right or lower neighbour).
  double mean_edge_offset_px = 0.0;
};

// gl: the back end's image of module `module`; reference from the ray tracer.
ModuleComparison CompareModule(const ModuleRender& gl, const cv::Mat& reference_colour, const cv::Mat& reference_depth, int module);

}  // namespace lfd
