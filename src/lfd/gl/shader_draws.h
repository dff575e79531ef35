#pragma once
// A frame's shader-program draws (the core profile) replayed on the GPU once per module
// (docs/gl.md "Shader programs"). Each program's vertex shader is rewritten: its main becomes
// lfd_program_main, and a new main takes the clip-space gl_Position it wrote, maps it into the
// display (thesis 2.6's rule, from clip coordinates alone — see MapEyeToDisplay) and projects
// it with the module's HPO projection, as the fixed-function path does. Its fragment shader is
// wrapped the same way, to discard light that misses the screen through this mirror copy and
// to write the display z. The buffers, textures and uniforms are the program's own, uploaded
// from the CPU state (gl_core_state.h) before each draw; depth test, blending and culling are
// as the program set them.
//
// Runs on the current GL 3.3 core context (ModuleRenderer's).

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lfd/gl/gl_replay.h"

namespace lfd {

// How far in front of the program's eye its shader draws' vertices lie: clip w (eye-space
// distance for every perspective projection, whatever the program multiplied into it).
struct ClipDepthRange {
  double near_w = 0, far_w = 0;
  size_t vertices = 0;          // measured (in front of the eye)
  bool all_w_one = false;       // every vertex had w = 1: an orthographic projection
};

// The uniforms of one module pass (one module, one mirror copy).
struct ModulePass {
  Eigen::Vector3f observer;
  float alpha = 0, beta = 1, fold_sign = 1, fold_offset = 0;
  Eigen::Matrix4f pixel_from_display = Eigen::Matrix4f::Identity();
  Eigen::Matrix3f screen_from_pixel = Eigen::Matrix3f::Identity();  // the inverse of pixel_from_display on z = 0
  Eigen::Vector2f size, half_screen;
  bool odd_fold = false;  // a mirror image: the winding flips
};

// The GLSL both paths project with: lfd_module_position(display point) → gl_Position, with
// lfd_z set (declared by the includer); and the fragments' test lfd_misses_screen().
extern const char* const kModuleProjectionGlsl;
extern const char* const kScreenTestGlsl;
// Sets kModuleProjectionGlsl's uniforms on `program` (current).
void SetModulePassUniforms(unsigned program, const ModulePass& pass);

class ShaderDraws {
 public:
  ShaderDraws();
  ~ShaderDraws();
  ShaderDraws(const ShaderDraws&) = delete;
  ShaderDraws& operator=(const ShaderDraws&) = delete;

  void SetFrame(const EyeFrame& frame);  // keeps what it needs of the frame
  bool empty() const;
  // Runs the program's vertex shaders with transform feedback (no rasterising).
  ClipDepthRange Measure();
  // display mm = observer·(1 − w/c) + (kx·x, ky·y, 0)/c for clip (x, y, w).
  void SetMapping(double central_distance, double kx, double ky);
  // Draws the frame's shader draws into the bound framebuffer for one module pass. What it
  // could not draw (a program whose shaders it cannot rewrite, draws into the program's own
  // framebuffers) is added to `skipped` once each.
  void Draw(const ModulePass& pass, std::vector<std::string>* skipped);

  // The rewritten sources (public for tests): InputError naming what is missing (#version,
  // main) when a source cannot be rewritten.
  static std::string RewriteVertexShader(const std::string& source);
  static std::string RewriteFragmentShader(const std::string& source);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lfd
