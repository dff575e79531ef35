#include "lfd/lightfield/conversion_table.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "lfd/display/display_geometry.h"
#include "lfd/util/error.h"
#include "lfd/util/file_io.h"
#include "lfd/util/output_files.h"
#include "lfd/util/parallel.h"

namespace lfd {
namespace {

constexpr char kMagic[8] = {'L', 'F', 'D', 'C', 'T', 'B', 'L', '\n'};
constexpr uint32_t kVersion = 1;

// FNV-1a, 64 bit.
struct Hasher {
  uint64_t h = 1469598103934665603ull;
  void Bytes(const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  template <typename T>
  void Add(const T& v) {
    Bytes(&v, sizeof(T));
  }
  template <typename Derived>
  void Matrix(const Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index c = 0; c < m.cols(); ++c) Add(static_cast<double>(m(r, c)));
  }
};

double HorizontalAngle(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return std::atan2(to.x() - from.x(), to.z() - from.z());
}

}  // namespace

uint64_t ConversionGeometry::DisplayFingerprint() const {
  Hasher h;
  h.Add(display->screen_width_mm());
  h.Add(display->screen_height_mm());
  h.Add(display->mirrors());
  h.Add(display->eta());
  h.Matrix(display->observer());
  for (int m = 0; m < display->num_modules(); ++m) {
    const ModuleProjection& p = display->module(m);
    h.Add(p.width());
    h.Add(p.height());
    h.Matrix(p.pixel_from_display());
    h.Bytes(p.warp().du.data(), sizeof(double) * 10);
    h.Bytes(p.warp().dv.data(), sizeof(double) * 10);
  }
  return h.h;
}

uint64_t ConversionGeometry::RigFingerprint() const {
  Hasher h;
  for (const Camera& c : rig->cameras) {
    h.Add(c.width);
    h.Add(c.height);
    h.Matrix(c.K);
    h.Bytes(c.distortion.data(), sizeof(double) * c.distortion.size());
    h.Matrix(c.camera_from_world.rotation.coeffs());
    h.Matrix(c.camera_from_world.translation);
  }
  h.Add(display_from_world.scale);
  h.Matrix(display_from_world.rotation.coeffs());
  h.Matrix(display_from_world.translation);
  return h.h;
}

EntryComputer::EntryComputer(const ConversionGeometry& geometry)
    : g_(geometry), world_from_display_(geometry.display_from_world.Inverse()) {
  LFD_REQUIRE(g_.display && g_.rig, "conversion: a display and a rig are needed");
  LFD_REQUIRE(!g_.rig->cameras.empty() && g_.rig->cameras.size() < ConversionEntry::kNoCamera,
              "conversion: the rig must have 1 to {} cameras, it has {}", ConversionEntry::kNoCamera - 1,
              g_.rig->cameras.size());
  for (const Camera& c : g_.rig->cameras) {
    LFD_REQUIRE(c.width * ConversionEntry::kSubpixel < 65536 && c.height * ConversionEntry::kSubpixel < 65536,
                "conversion: camera {} is {}×{}; tables hold cameras up to 4095 px", c.name, c.width, c.height);
  }
  // display_from_world maps the rig's world unit to mm.
  for (size_t i = 0; i < g_.rig->cameras.size(); ++i) {
    by_angle_.push_back({static_cast<int>(i), g_.display_from_world * g_.rig->cameras[i].Centre()});
  }
  std::sort(by_angle_.begin(), by_angle_.end(), [](const CameraInDisplay& a, const CameraInDisplay& b) {
    return HorizontalAngle(Eigen::Vector3d::Zero(), a.centre) < HorizontalAngle(Eigen::Vector3d::Zero(), b.centre);
  });
}

bool EntryComputer::Sample(int camera, const Eigen::Vector3d& point_in_world, uint16_t* u, uint16_t* v) const {
  const Camera& c = g_.rig->cameras[static_cast<size_t>(camera)];
  const auto p = c.Project(point_in_world);
  // The whole bilinear footprint inside the image.
  if (!p || p->x() < 0.5 || p->y() < 0.5 || p->x() > c.width - 0.5 || p->y() > c.height - 0.5) return false;
  *u = static_cast<uint16_t>(std::lround(p->x() * ConversionEntry::kSubpixel));
  *v = static_cast<uint16_t>(std::lround(p->y() * ConversionEntry::kSubpixel));
  return true;
}

ConversionEntry EntryComputer::Compute(int module, const Eigen::Vector2d& pixel) const {
  ConversionEntry e;
  const auto hit = TraceModulePixel(*g_.display, module, pixel);
  if (!hit) return e;
  const Ray ray = RenderingRay(*g_.display, *hit);
  const Eigen::Vector3d& s = hit->point;
  const Eigen::Vector3d s_world = world_from_display_ * s;
  // Angle of each camera relative to the ray, seen from the screen point: the cameras
  // nearest to the ray on its left (< 0) and right (≥ 0).
  const double ray_angle = HorizontalAngle(s, ray.origin);
  auto angle_of = [&](size_t k) { return HorizontalAngle(s, by_angle_[k].centre) - ray_angle; };
  // Cameras are sorted by their direction from the screen centre, which for linear and arc
  // rigs is their order seen from any screen point: binary search for the ray, then walk out
  // on each side to the nearest camera that sees the point (plus two more, for rigs whose
  // order differs slightly from other screen points).
  size_t lo = 0, hi = by_angle_.size();
  while (lo < hi) {
    const size_t mid = (lo + hi) / 2;
    if (angle_of(mid) < 0) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  int best[2] = {-1, -1};
  double best_angle[2] = {1e9, 1e9};
  uint16_t best_u[2] = {0, 0}, best_v[2] = {0, 0};
  for (int side = 0; side < 2; ++side) {
    int extra = -1;
    for (long k = side == 0 ? static_cast<long>(lo) - 1 : static_cast<long>(lo);
         k >= 0 && k < static_cast<long>(by_angle_.size()) && extra < 2; k += side == 0 ? -1 : 1) {
      if (extra >= 0) ++extra;
      const double a = angle_of(static_cast<size_t>(k));
      if ((a < 0) != (side == 0) || std::abs(a) >= best_angle[side]) continue;
      if (!Sample(by_angle_[static_cast<size_t>(k)].index, s_world, &best_u[side], &best_v[side])) continue;
      best[side] = by_angle_[static_cast<size_t>(k)].index;
      best_angle[side] = std::abs(a);
      if (extra < 0) extra = 0;
    }
  }
  int n = 0;
  for (int side = 0; side < 2; ++side) {
    if (best[side] < 0) continue;
    e.u[n] = best_u[side];
    e.v[n] = best_v[side];
    e.camera[n] = static_cast<uint8_t>(best[side]);
    ++n;
  }
  if (n == 0) return e;
  if (n == 1) {
    e.camera[1] = e.camera[0];
    e.u[1] = e.u[0];
    e.v[1] = e.v[0];
    e.weight0 = 65535;
    return e;
  }
  // Blend by angular distance: the nearer camera weighs more (thesis 2.7.3).
  const double w0 = best_angle[1] / (best_angle[0] + best_angle[1]);
  e.weight0 = static_cast<uint16_t>(std::lround(std::clamp(w0, 0.0, 1.0) * 65535.0));
  return e;
}

bool EntryFitsCameras(const ConversionEntry& e, const std::vector<std::pair<int, int>>& sizes) {
  if (e.empty()) return true;
  // A sample at (u, v)/16 reads texels floor(u/16 − ½) … +1 (clamped at the far edge):
  // inside when ½ ≤ u/16 ≤ width − ½, as EntryComputer::Sample requires.
  constexpr int half = ConversionEntry::kSubpixel / 2;
  for (int k = 0; k < 2; ++k) {
    if (e.camera[k] >= sizes.size()) return false;
    const auto [w, h] = sizes[e.camera[k]];
    if (e.u[k] < half || e.v[k] < half || e.u[k] > ConversionEntry::kSubpixel * w - half ||
        e.v[k] > ConversionEntry::kSubpixel * h - half) {
      return false;
    }
  }
  return true;
}

ConversionTable ConversionTable::Build(const ConversionGeometry& geometry, int first, int last) {
  LFD_REQUIRE(first >= 0 && last <= geometry.display->num_modules() && first < last,
              "conversion table: modules {}:{} out of range 0:{}", first, last, geometry.display->num_modules());
  const EntryComputer computer(geometry);
  ConversionTable t;
  t.first_ = first;
  t.last_ = last;
  for (const Camera& c : geometry.rig->cameras) t.camera_sizes_.emplace_back(c.width, c.height);
  t.display_fingerprint_ = geometry.DisplayFingerprint();
  t.rig_fingerprint_ = geometry.RigFingerprint();
  for (int m = first; m < last; ++m) {
    const ModuleProjection& p = geometry.display->module(m);
    t.sizes_.emplace_back(p.width(), p.height());
    std::vector<ConversionEntry> entries(static_cast<size_t>(p.width()) * p.height());
    ParallelFor(p.height(), 8, [&](int64_t begin, int64_t end, int) {
      for (int64_t v = begin; v < end; ++v)
        for (int u = 0; u < p.width(); ++u)
          entries[static_cast<size_t>(v) * p.width() + u] = computer.Compute(m, Eigen::Vector2d(u + 0.5, v + 0.5));
    });
    t.entries_.push_back(std::move(entries));
  }
  return t;
}

const std::vector<ConversionEntry>& ConversionTable::entries(int module) const {
  LFD_REQUIRE(module >= first_ && module < last_, "conversion table holds modules {}:{}, not {}", first_, last_, module);
  return entries_[static_cast<size_t>(module - first_)];
}

size_t ConversionTable::bytes() const {
  size_t n = 0;
  for (const auto& e : entries_) n += e.size() * sizeof(ConversionEntry);
  return n;
}

void ConversionTable::Save(const std::filesystem::path& file) const {
  const auto temp = TemporaryPathBeside(file);
  {
    std::ofstream out(temp, std::ios::binary);
    if (!out) ThrowInputError("{}: cannot write", file.string());
    Hasher checksum;
    auto put = [&](const void* data, size_t n) {
      out.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
      checksum.Bytes(data, n);
    };
    put(kMagic, sizeof kMagic);
    const uint32_t header[4] = {kVersion, static_cast<uint32_t>(sizeof(ConversionEntry)), static_cast<uint32_t>(first_),
                                static_cast<uint32_t>(last_)};
    put(header, sizeof header);
    put(&display_fingerprint_, 8);
    put(&rig_fingerprint_, 8);
    for (size_t i = 0; i < entries_.size(); ++i) {
      const uint32_t size[2] = {static_cast<uint32_t>(sizes_[i].first), static_cast<uint32_t>(sizes_[i].second)};
      put(size, sizeof size);
      put(entries_[i].data(), entries_[i].size() * sizeof(ConversionEntry));
    }
    const uint64_t sum = checksum.h;
    out.write(reinterpret_cast<const char*>(&sum), 8);
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temp, ec);
      ThrowInputError("{}: write failed", file.string());
    }
  }
  MoveIntoPlace(temp, file);
}

ConversionTable ConversionTable::Load(const std::filesystem::path& file, const ConversionGeometry& geometry) {
  // A regular file (a FIFO would block the open, a device never end). Its size is bounded while
  // reading: the header and fingerprints come first (a table of another display is named as
  // such), then at most the entries of this display's modules, then the checksum.
  RequireRegularFile(file, {std::numeric_limits<uint64_t>::max(), "a conversion table"});
  std::ifstream in(file, std::ios::binary);
  if (!in) ThrowInputError("{}: no such file or not readable", file.string());
  return Load(in, file, geometry);
}

ConversionTable ConversionTable::Load(std::istream& in, const std::filesystem::path& file,
                                      const ConversionGeometry& geometry) {
  Hasher checksum;
  auto get = [&](void* data, size_t n, const char* what) {
    in.read(static_cast<char*>(data), static_cast<std::streamsize>(n));
    if (static_cast<size_t>(in.gcount()) != n) {
      ThrowInputError("{}: truncated conversion table (while reading {})", file.string(), what);
    }
    checksum.Bytes(data, n);
  };
  char magic[8];
  get(magic, 8, "the header");
  if (std::memcmp(magic, kMagic, 8) != 0) ThrowInputError("{}: not an lfd conversion table", file.string());
  uint32_t header[4];
  get(header, sizeof header, "the header");
  if (header[0] != kVersion) {
    ThrowInputError("{}: conversion table version {}, expected {}", file.string(), header[0], kVersion);
  }
  if (header[1] != sizeof(ConversionEntry)) ThrowInputError("{}: unexpected entry size {}", file.string(), header[1]);
  ConversionTable t;
  t.first_ = static_cast<int>(header[2]);
  t.last_ = static_cast<int>(header[3]);
  for (const Camera& c : geometry.rig->cameras) t.camera_sizes_.emplace_back(c.width, c.height);
  get(&t.display_fingerprint_, 8, "the display fingerprint");
  get(&t.rig_fingerprint_, 8, "the rig fingerprint");
  if (t.display_fingerprint_ != geometry.DisplayFingerprint()) {
    ThrowInputError("{}: the table was made for another display (rebuild it for display {})", file.string(),
                    geometry.display->name());
  }
  if (t.rig_fingerprint_ != geometry.RigFingerprint()) {
    ThrowInputError("{}: the table was made for another rig or scene placement (rebuild it for rig {})",
                    file.string(), geometry.rig->name);
  }
  if (t.first_ < 0 || t.last_ > geometry.display->num_modules() || t.first_ >= t.last_) {
    ThrowInputError("{}: module range {}:{} does not fit display {}", file.string(), t.first_, t.last_,
                    geometry.display->name());
  }
  for (int m = t.first_; m < t.last_; ++m) {
    uint32_t size[2];
    get(size, sizeof size, "a module size");
    const ModuleProjection& p = geometry.display->module(m);
    if (static_cast<int>(size[0]) != p.width() || static_cast<int>(size[1]) != p.height()) {
      ThrowInputError("{}: module {} is {}×{} in the table, {}×{} in the display", file.string(), m, size[0], size[1],
                      p.width(), p.height());
    }
    t.sizes_.emplace_back(p.width(), p.height());
    std::vector<ConversionEntry> entries(static_cast<size_t>(p.width()) * p.height());
    get(entries.data(), entries.size() * sizeof(ConversionEntry), "the entries");
    for (size_t i = 0; i < entries.size(); ++i) {
      if (!EntryFitsCameras(entries[i], t.camera_sizes_)) {
        const ConversionEntry& e = entries[i];
        ThrowInputError("{}: corrupt entry at module {} pixel {}: cameras {} and {} of {}, samples ({}, {}) and ({}, {}) "
                        "in 1/16 px, outside the cameras' images",
                        file.string(), m, i, e.camera[0], e.camera[1], t.camera_sizes_.size(), e.u[0], e.v[0], e.u[1],
                        e.v[1]);
      }
    }
    t.entries_.push_back(std::move(entries));
  }
  uint64_t stored = 0;
  const uint64_t computed = checksum.h;
  in.read(reinterpret_cast<char*>(&stored), 8);
  if (in.gcount() != 8) ThrowInputError("{}: truncated conversion table (no checksum)", file.string());
  if (stored != computed) ThrowInputError("{}: checksum mismatch: the conversion table is corrupt", file.string());
  if (in.peek() != std::char_traits<char>::eof()) ThrowInputError("{}: trailing bytes after the checksum", file.string());
  return t;
}

}  // namespace lfd
