#include "lfd/scene/scene.h"

#include <algorithm>
#include <cmath>

#include "lfd/util/error.h"

namespace lfd {

Eigen::Vector3f Texture::Sample(float u, float v) const {
  // Texel centres at (i + 0.5) / width; repeat wrapping.
  const float x = u * static_cast<float>(width) - 0.5f;
  const float y = v * static_cast<float>(height) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  const int x0 = wrap(static_cast<int>(fx), width), x1 = wrap(static_cast<int>(fx) + 1, width);
  const int y0 = wrap(static_cast<int>(fy), height), y1 = wrap(static_cast<int>(fy) + 1, height);
  auto texel = [&](int tx, int ty) {
    const uint8_t* p = &rgb[(static_cast<size_t>(ty) * width + tx) * 3];
    return Eigen::Vector3f(p[0], p[1], p[2]);
  };
  const Eigen::Vector3f c = (1 - ay) * ((1 - ax) * texel(x0, y0) + ax * texel(x1, y0)) +
                            ay * ((1 - ax) * texel(x0, y1) + ax * texel(x1, y1));
  return c * (1.0f / 255.0f);
}

Eigen::Vector3d Motion::OffsetAt(int frame) const {
  if (amplitude.isZero()) return Eigen::Vector3d::Zero();
  return amplitude * std::sin(2.0 * M_PI * frame / period_frames + phase);
}

size_t Scene::TriangleCount() const {
  size_t n = 0;
  for (const Mesh& m : meshes) n += m.triangles.size();
  return n;
}

Eigen::AlignedBox3d Scene::Bounds(int frame) const {
  Eigen::AlignedBox3d box;
  for (const Mesh& m : meshes) {
    const Eigen::Vector3d offset = m.motion.OffsetAt(frame);
    for (const auto& p : m.positions) box.extend(m.world_from_object * p.cast<double>() + offset);
  }
  return box;
}

void Scene::Check(const std::string& source) const {
  LFD_REQUIRE(!meshes.empty(), "{}: the scene has no meshes", source);
  for (const Mesh& m : meshes) {
    LFD_REQUIRE(!m.triangles.empty(), "{}: mesh \"{}\" has no triangles", source, m.name);
    LFD_REQUIRE(m.uvs.empty() || m.uvs.size() == m.positions.size(),
                "{}: mesh \"{}\" has {} texture coordinates for {} positions", source, m.name,
                m.uvs.size(), m.positions.size());
    const int n = static_cast<int>(m.positions.size());
    for (const auto& t : m.triangles) {
      LFD_REQUIRE(t.minCoeff() >= 0 && t.maxCoeff() < n,
                  "{}: mesh \"{}\" has a triangle index out of range (it has {} positions)",
                  source, m.name, n);
    }
    for (const auto& p : m.positions) {
      LFD_REQUIRE(p.allFinite(), "{}: mesh \"{}\" has a non-finite position", source, m.name);
    }
    LFD_REQUIRE(m.texture < static_cast<int>(textures.size()),
                "{}: mesh \"{}\" refers to texture {} of {}", source, m.name, m.texture,
                textures.size());
    LFD_REQUIRE(m.texture < 0 || !m.uvs.empty(),
                "{}: mesh \"{}\" has a texture but no texture coordinates", source, m.name);
  }
  for (const Texture& t : textures) {
    LFD_REQUIRE(t.width > 0 && t.height > 0 &&
                    t.rgb.size() == static_cast<size_t>(t.width) * t.height * 3,
                "{}: texture \"{}\" is empty or mis-sized", source, t.name);
  }
  LFD_REQUIRE(roi.extents.allFinite() && roi.extents.minCoeff() > 0.0 && roi.centre.allFinite(),
              "{}: region of interest must have positive, finite extents", source);
}

}  // namespace lfd
