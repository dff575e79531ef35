#pragma once
// The back end's first half (docs/gl.md): a recorded frame replayed on the CPU as the fixed-
// function pipeline would run it — matrix stacks, display lists, immediate-mode primitives cut
// into triangles, per-vertex lighting (GL 1.x's equation, in eye space) and flat or smooth
// shading — leaving triangles in the program's eye space with their colours, and the
// projection the program asked for. The second half (module_renderer.h) re-projects them for
// every module of the display.

#include <array>
#include <memory>
#include <optional>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lfd/gl/gl_core_state.h"
#include "lfd/gl/gl_stream.h"

namespace lfd {

struct EyeTriangle {
  std::array<Eigen::Vector3d, 3> eye;    // the program's eye space (camera at 0, looking down −z)
  std::array<Eigen::Vector4f, 3> colour;  // lit, RGBA in [0, 1]
};

struct EyeFrame {
  uint32_t index = 0;
  std::vector<EyeTriangle> triangles;
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  // the projection of the last draw
  Eigen::Vector4f clear_colour = Eigen::Vector4f(0, 0, 0, 0);
  std::optional<double> central_distance;  // the program's hint (lfd_gl_ext.h), when it gave one
  std::vector<std::string> skipped;  // what the replay could not draw (lines, points, unsupported calls), once each
  // Shader programs (the core profile): the state at the frame's start and the frame's
  // core-profile commands in order, replayed on the GPU once per module (shader_draws.h).
  std::shared_ptr<const CoreState> core_start;
  std::vector<GlCommand> core_commands;
  bool HasShaderDraws() const;
  size_t ShaderTriangleCount() const;  // triangles the shader draws ask for (instances included)
  std::array<int, 4> viewport{0, 0, 0, 0};  // the program's last glViewport
};

// The state a stream has built up to some frame — matrix stacks, lights, material, switches,
// display lists, the hint — written as commands that rebuild it, so that one frame can be sent
// on its own (the live stream: a node that joins late needs nothing sent before).
class GlStateTracker {
 public:
  GlStateTracker();
  ~GlStateTracker();
  void Advance(const GlFrame& frame);          // replays the frame (its triangles are dropped)
  void WriteState(GlStreamWriter* out) const;  // commands that rebuild the state after the last Advance

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Replays frames[0 … index] (resources persist from frame to frame) and returns frame `index`.
// InputError when the index is beyond the stream or a display list nests too deep.
EyeFrame ReplayEyeFrame(const std::vector<GlFrame>& frames, size_t index);

}  // namespace lfd
