#include "lfd/scene/mesh_builders.h"

#include <cmath>

namespace lfd {
namespace {

void AppendQuad(Mesh& m, const Eigen::Vector3d& centre, const Eigen::Vector3d& hu,
                const Eigen::Vector3d& hv, double su, double sv) {
  const int base = static_cast<int>(m.positions.size());
  const Eigen::Vector3d corners[4] = {centre - hu + hv, centre + hu + hv, centre + hu - hv,
                                      centre - hu - hv};
  const Eigen::Vector2f uvs[4] = {{0, 0}, {static_cast<float>(su), 0},
                                  {static_cast<float>(su), static_cast<float>(sv)},
                                  {0, static_cast<float>(sv)}};
  for (int i = 0; i < 4; ++i) {
    m.positions.push_back(corners[i].cast<float>());
    m.uvs.push_back(uvs[i]);
  }
  // Counter-clockwise seen from the front (+hu × hv).
  m.triangles.emplace_back(base + 0, base + 3, base + 2);
  m.triangles.emplace_back(base + 0, base + 2, base + 1);
}

}  // namespace

Mesh MakeQuad(const std::string& name, const Eigen::Vector3d& centre, const Eigen::Vector3d& half_u,
              const Eigen::Vector3d& half_v, double uv_scale_u, double uv_scale_v) {
  Mesh m;
  m.name = name;
  AppendQuad(m, centre, half_u, half_v, uv_scale_u, uv_scale_v);
  return m;
}

Mesh MakeBox(const std::string& name, const Eigen::Vector3d& c, const Eigen::Vector3d& size,
             double uv) {
  Mesh m;
  m.name = name;
  const Eigen::Vector3d h = 0.5 * size;
  const Eigen::Vector3d x(h.x(), 0, 0), y(0, h.y(), 0), z(0, 0, h.z());
  AppendQuad(m, c + z, x, y, uv, uv);    // front (+z)
  AppendQuad(m, c - z, -x, y, uv, uv);   // back
  AppendQuad(m, c + x, -z, y, uv, uv);   // right
  AppendQuad(m, c - x, z, y, uv, uv);    // left
  AppendQuad(m, c + y, x, -z, uv, uv);   // top
  AppendQuad(m, c - y, x, z, uv, uv);    // bottom
  return m;
}

Mesh MakeSphere(const std::string& name, const Eigen::Vector3d& c, double radius, int segments,
                int rings, double uv) {
  Mesh m;
  m.name = name;
  for (int r = 0; r <= rings; ++r) {
    const double theta = M_PI * r / rings;  // from the north pole
    for (int s = 0; s <= segments; ++s) {
      const double phi = 2.0 * M_PI * s / segments;
      const Eigen::Vector3d n(std::sin(theta) * std::sin(phi), std::cos(theta),
                              std::sin(theta) * std::cos(phi));
      m.positions.push_back((c + radius * n).cast<float>());
      m.uvs.emplace_back(static_cast<float>(uv * s / segments), static_cast<float>(uv * r / rings));
    }
  }
  const int row = segments + 1;
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const int a = r * row + s, b = a + row;
      if (r > 0) m.triangles.emplace_back(a, b, a + 1);
      if (r + 1 < rings) m.triangles.emplace_back(a + 1, b, b + 1);
    }
  }
  return m;
}

Mesh MakeCylinder(const std::string& name, const Eigen::Vector3d& base, double radius,
                  double height, int segments, double uv) {
  Mesh m;
  m.name = name;
  for (int s = 0; s <= segments; ++s) {
    const double phi = 2.0 * M_PI * s / segments;
    const Eigen::Vector3d d(std::sin(phi), 0, std::cos(phi));
    for (int k = 0; k < 2; ++k) {
      m.positions.push_back((base + radius * d + Eigen::Vector3d(0, height * (1 - k), 0)).cast<float>());
      m.uvs.emplace_back(static_cast<float>(uv * s / segments), static_cast<float>(uv * k));
    }
  }
  for (int s = 0; s < segments; ++s) {
    const int a = 2 * s;
    m.triangles.emplace_back(a, a + 1, a + 3);
    m.triangles.emplace_back(a, a + 3, a + 2);
  }
  // Caps: a centre vertex each.
  for (int k = 0; k < 2; ++k) {
    const int centre = static_cast<int>(m.positions.size());
    const double y = k == 0 ? height : 0.0;
    m.positions.push_back((base + Eigen::Vector3d(0, y, 0)).cast<float>());
    m.uvs.emplace_back(0.5f, 0.5f);
    const int first = static_cast<int>(m.positions.size());
    for (int s = 0; s <= segments; ++s) {
      const double phi = 2.0 * M_PI * s / segments;
      m.positions.push_back((base + Eigen::Vector3d(radius * std::sin(phi), y, radius * std::cos(phi))).cast<float>());
      m.uvs.emplace_back(static_cast<float>(0.5 + 0.5 * std::sin(phi)), static_cast<float>(0.5 + 0.5 * std::cos(phi)));
    }
    for (int s = 0; s < segments; ++s) {
      if (k == 0) {
        m.triangles.emplace_back(centre, first + s, first + s + 1);
      } else {
        m.triangles.emplace_back(centre, first + s + 1, first + s);
      }
    }
  }
  return m;
}

}  // namespace lfd
