#include "lfd/scene/procedural_textures.h"

#include <algorithm>
#include <cmath>

namespace lfd {
namespace {

uint32_t Hash(uint32_t x, uint32_t y, uint32_t seed) {
  uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}

float Lattice(int x, int y, int period, uint32_t seed) {
  const uint32_t px = static_cast<uint32_t>(((x % period) + period) % period);
  const uint32_t py = static_cast<uint32_t>(((y % period) + period) % period);
  return static_cast<float>(Hash(px, py, seed) & 0xffffff) / static_cast<float>(0xffffff);
}

// Tileable value noise in [0, 1] at (u, v) ∈ [0, 1)², `cells` lattice cells across.
float ValueNoise(float u, float v, int cells, uint32_t seed) {
  const float x = u * cells, y = v * cells;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  float fx = x - x0, fy = y - y0;
  fx = fx * fx * (3 - 2 * fx);
  fy = fy * fy * (3 - 2 * fy);
  const float a = Lattice(x0, y0, cells, seed), b = Lattice(x0 + 1, y0, cells, seed);
  const float c = Lattice(x0, y0 + 1, cells, seed), d = Lattice(x0 + 1, y0 + 1, cells, seed);
  return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
}

float Fractal(float u, float v, int cells, int octaves, uint32_t seed) {
  float sum = 0, weight = 0, amplitude = 1;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * ValueNoise(u, v, cells << o, seed + 977u * o);
    weight += amplitude;
    amplitude *= 0.6f;
  }
  return sum / weight;
}

void Put(Texture& t, int x, int y, const Eigen::Vector3f& c) {
  uint8_t* p = &t.rgb[(static_cast<size_t>(y) * t.width + x) * 3];
  for (int k = 0; k < 3; ++k) {
    p[k] = static_cast<uint8_t>(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f));
  }
}

Texture Blank(const std::string& name, int w, int h) {
  Texture t;
  t.name = name;
  t.width = w;
  t.height = h;
  t.rgb.assign(static_cast<size_t>(w) * h * 3, 0);
  return t;
}

}  // namespace

Texture MakeNoiseTexture(const std::string& name, int size, const Eigen::Vector3f& a,
                         const Eigen::Vector3f& b, uint32_t seed, int cells, int octaves) {
  Texture t = Blank(name, size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float n = Fractal((x + 0.5f) / size, (y + 0.5f) / size, cells, octaves, seed);
      // Stretch contrast around the mean so the detail is strong.
      const float s = std::clamp(0.5f + 1.8f * (n - 0.5f), 0.0f, 1.0f);
      Put(t, x, y, a + s * (b - a));
    }
  }
  return t;
}

Texture MakeCheckerTexture(const std::string& name, int size, int cells, const Eigen::Vector3f& a,
                           const Eigen::Vector3f& b, uint32_t seed, float noise) {
  Texture t = Blank(name, size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const int cx = x * cells / size, cy = y * cells / size;
      const bool odd = (cx + cy) % 2 == 1;
      const float n = Fractal((x + 0.5f) / size, (y + 0.5f) / size, 4 * cells, 3, seed);
      // Each cell's brightness varies, so the pattern does not repeat within the texture (a
      // periodic checker would make shifts between views ambiguous).
      const float cell = static_cast<float>(Hash(static_cast<uint32_t>(cx), static_cast<uint32_t>(cy), seed + 5) & 0xff) / 255.0f;
      const Eigen::Vector3f base = (odd ? b : a) * (0.6f + 0.4f * cell);
      Put(t, x, y, base * (1.0f - noise + 2.0f * noise * n));
    }
  }
  return t;
}

Texture MakeRegularCheckerTexture(const std::string& name, int size, int cells, const Eigen::Vector3f& a,
                                  const Eigen::Vector3f& b) {
  Texture t = Blank(name, size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) Put(t, x, y, ((x * cells / size + y * cells / size) % 2) ? b : a);
  }
  return t;
}

Texture MakeBrickTexture(const std::string& name, int size, int rows, const Eigen::Vector3f& a,
                         const Eigen::Vector3f& b, uint32_t seed) {
  Texture t = Blank(name, size, size);
  const float course = static_cast<float>(size) / rows;  // a course's height; bricks are twice as long
  const float mortar = std::max(1.0f, 0.12f * course);
  for (int y = 0; y < size; ++y) {
    const int row = static_cast<int>(y / course);
    const float in_course = y - row * course;
    for (int x = 0; x < size; ++x) {
      // Alternate courses shift by half a brick (running bond); the texture tiles since rows is even.
      const float along = std::fmod(x + (row % 2) * course + size, 2.0f * course);
      const bool joint = in_course < mortar || along < mortar;
      const float n = Fractal((x + 0.5f) / size, (y + 0.5f) / size, 32, 2, seed);
      Put(t, x, y, joint ? b : a * (0.95f + 0.1f * n));
    }
  }
  return t;
}

Texture MakeCoarseTexture(const std::string& name, int width, int height, uint32_t seed) {
  Texture t = Blank(name, width, height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float u = (x + 0.5f) / width, v = (y + 0.5f) / height;
      const bool odd = (static_cast<int>(u * 8) + static_cast<int>(v * 4.5f)) % 2 == 1;
      const float ring = 0.5f + 0.5f * std::cos(2.0f * static_cast<float>(M_PI) * 3.0f *
                                                std::hypot(u - 0.5f, (v - 0.5f) * height / width));
      const float n = ValueNoise(u, v, 4, seed);
      const Eigen::Vector3f c(odd ? 0.85f : 0.25f, 0.3f + 0.5f * ring, 0.2f + 0.6f * n);
      Put(t, x, y, c);
    }
  }
  return t;
}

}  // namespace lfd
