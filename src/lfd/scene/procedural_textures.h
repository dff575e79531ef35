#pragma once
// Deterministic procedural textures (integer hashing, no random state), with the
// high-frequency detail stereo matching needs.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "lfd/scene/scene.h"

namespace lfd {

// Fractal value noise blending colour a → b, `octaves` octaves from `cells` cells across.
Texture MakeNoiseTexture(const std::string& name, int size, const Eigen::Vector3f& a,
                         const Eigen::Vector3f& b, uint32_t seed, int cells = 8, int octaves = 5);
// A checkerboard of cells × cells squares (colours a and b, each square a little brighter or
// darker than the next) overlaid with fine noise.
Texture MakeCheckerTexture(const std::string& name, int size, int cells, const Eigen::Vector3f& a,
                           const Eigen::Vector3f& b, uint32_t seed, float noise = 0.25f);
// An exactly periodic checkerboard of cells × cells squares, no noise: every square of a colour
// is the same, so that a shift by whole squares matches as well as the true one (the case that
// defeats stereo matching).
Texture MakeRegularCheckerTexture(const std::string& name, int size, int cells, const Eigen::Vector3f& a,
                                  const Eigen::Vector3f& b);
// A running-bond brick wall, `rows` courses of equal bricks (colour a, faint noise) in mortar
// (colour b): periodic along the courses.
Texture MakeBrickTexture(const std::string& name, int size, int rows, const Eigen::Vector3f& a,
                         const Eigen::Vector3f& b, uint32_t seed);
// A smooth, low-frequency pattern (coarse checker, rings) at a low resolution, so that its
// finest detail spans many display pixels when stretched over the screen.
Texture MakeCoarseTexture(const std::string& name, int width, int height, uint32_t seed);

}  // namespace lfd
