#include "lfd/capture/rig.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "lfd/util/error.h"
#include "lfd/util/path_names.h"

namespace lfd {
namespace {

constexpr double kDeg = M_PI / 180.0;

void CheckImage(int width, int height, double fov_deg, const char* what) {
  LFD_REQUIRE(width > 0 && height > 0, "{}: resolution must be positive, got {}×{}", what, width,
              height);
  LFD_REQUIRE(fov_deg > 0.0 && fov_deg < 180.0, "{}: fov_deg must be in (0, 180), got {}", what,
              fov_deg);
}

}  // namespace

const char* RigLayoutName(RigLayout layout) {
  switch (layout) {
    case RigLayout::kLinear: return "linear";
    case RigLayout::kArc: return "arc";
    case RigLayout::kCustom: return "custom";
  }
  return "custom";
}

double Rig::MillimetresPerUnit() const {
  if (unit == "m") return 1000.0;
  if (unit == "cm") return 10.0;
  if (unit == "mm") return 1.0;
  ThrowInputError("rig {}: unit must be \"m\", \"cm\" or \"mm\", got \"{}\"", name, unit);
}

void Rig::Check(const std::string& source) const {
  MillimetresPerUnit();
  LFD_REQUIRE(!cameras.empty(), "{}: cameras: expected at least one camera", source);
  for (size_t i = 0; i < cameras.size(); ++i) cameras[i].Check(fmt::format("{}: cameras[{}]", source, i));
  std::vector<std::string> names;
  for (const Camera& c : cameras) names.push_back(c.name);
  RequireUniqueSafePathNames(names, fmt::format("{}: camera names", source));
}

void LinearRigOptions::Check() const {
  LFD_REQUIRE(count >= 2, "linear rig: count must be at least 2, got {}", count);
  LFD_REQUIRE(baseline > 0.0 && std::isfinite(baseline), "linear rig: baseline must be positive, got {}", baseline);
  LFD_REQUIRE(distance > 0.0 && std::isfinite(distance), "linear rig: distance must be positive, got {}", distance);
  CheckImage(width, height, fov_deg, "linear rig");
}

void ArcRigOptions::Check() const {
  LFD_REQUIRE(count >= 2, "arc rig: count must be at least 2, got {}", count);
  LFD_REQUIRE(spacing_deg > 0.0 && spacing_deg * (count - 1) <= 360.0,
              "arc rig: spacing_deg must be positive and the arc at most 360°, got {} × {}",
              spacing_deg, count - 1);
  LFD_REQUIRE(radius > 0.0 && std::isfinite(radius), "arc rig: radius must be positive, got {}", radius);
  CheckImage(width, height, fov_deg, "arc rig");
}

Rigid3d LookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward = (target - centre).normalized();
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d(0, 1, 0));
  if (right.norm() < 1e-9) right = Eigen::Vector3d::UnitX();
  right.normalize();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Matrix3d r;  // rows: camera axes in world coordinates
  r.row(0) = right;
  r.row(1) = down;
  r.row(2) = forward;
  const Eigen::Quaterniond q(r);
  return Rigid3d(q, -(q * centre));
}

Rig MakeLinearRig(const std::string& name, const LinearRigOptions& o) {
  o.Check();
  Rig rig;
  rig.name = name;
  for (int i = 0; i < o.count; ++i) {
    const Eigen::Vector3d c(-0.5 * o.baseline + o.baseline * i / (o.count - 1), 0.0, o.distance);
    Camera cam;
    cam.name = fmt::format("cam{:03d}", i);
    cam.width = o.width;
    cam.height = o.height;
    cam.K = IntrinsicsFromFov(o.width, o.height, o.fov_deg);
    cam.camera_from_world =
        LookAt(c, o.converge ? Eigen::Vector3d::Zero() : Eigen::Vector3d(c.x(), 0.0, 0.0));
    rig.cameras.push_back(cam);
  }
  return rig;
}

Rig MakeArcRig(const std::string& name, const ArcRigOptions& o) {
  o.Check();
  Rig rig;
  rig.name = name;
  for (int i = 0; i < o.count; ++i) {
    const double a = (i - 0.5 * (o.count - 1)) * o.spacing_deg * kDeg;
    const Eigen::Vector3d c(o.radius * std::sin(a), 0.0, o.radius * std::cos(a));
    Camera cam;
    cam.name = fmt::format("cam{:03d}", i);
    cam.width = o.width;
    cam.height = o.height;
    cam.K = IntrinsicsFromFov(o.width, o.height, o.fov_deg);
    cam.camera_from_world = LookAt(c, Eigen::Vector3d::Zero());
    rig.cameras.push_back(cam);
  }
  return rig;
}

RigGeometry MeasureRigGeometry(const Rig& rig) {
  RigGeometry g;
  const double mm = rig.MillimetresPerUnit();
  std::vector<Eigen::Vector3d> c;
  for (const Camera& cam : rig.cameras) c.push_back(cam.Centre() * mm);
  if (c.size() < 2) return g;
  // Outermost pair: the two centres furthest apart.
  size_t a = 0, b = 1;
  for (size_t i = 0; i < c.size(); ++i) {
    for (size_t j = i + 1; j < c.size(); ++j) {
      if ((c[i] - c[j]).norm() > (c[a] - c[b]).norm()) a = i, b = j;
    }
  }
  g.baseline_mm = (c[a] - c[b]).norm();
  const Eigen::Vector3d axis = (c[b] - c[a]).normalized();
  double off_line = 0.0;
  for (const auto& p : c) off_line = std::max(off_line, ((p - c[a]) - (p - c[a]).dot(axis) * axis).norm());
  if (off_line <= 1e-6 * std::max(1.0, g.baseline_mm) || c.size() == 2) {
    g.layout = RigLayout::kLinear;
    return g;
  }
  if (c.size() < 3) return g;
  // Circle through the centres (algebraic least squares in their best-fit plane).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : c) mean += p;
  mean /= static_cast<double>(c.size());
  Eigen::MatrixXd m(static_cast<Eigen::Index>(c.size()), 3);
  for (size_t i = 0; i < c.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = (c[i] - mean).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinV);
  const Eigen::Vector3d e1 = svd.matrixV().col(0), e2 = svd.matrixV().col(1), normal = svd.matrixV().col(2);
  double off_plane = 0.0;
  for (const auto& p : c) off_plane = std::max(off_plane, std::abs((p - mean).dot(normal)));
  Eigen::MatrixXd A(static_cast<Eigen::Index>(c.size()), 3);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(c.size()));
  for (size_t i = 0; i < c.size(); ++i) {
    const double x = (c[i] - mean).dot(e1), y = (c[i] - mean).dot(e2);
    A.row(static_cast<Eigen::Index>(i)) << x, y, 1.0;
    rhs(static_cast<Eigen::Index>(i)) = x * x + y * y;
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(rhs);
  const Eigen::Vector2d centre2(0.5 * s(0), 0.5 * s(1));
  const double radius = std::sqrt(std::max(0.0, s(2) + centre2.squaredNorm()));
  double worst = 0.0;
  std::vector<double> angles;
  for (const auto& p : c) {
    const Eigen::Vector2d q((p - mean).dot(e1) - centre2.x(), (p - mean).dot(e2) - centre2.y());
    worst = std::max(worst, std::abs(q.norm() - radius));
    angles.push_back(std::atan2(q.y(), q.x()));
  }
  if (off_plane > 1e-6 * radius || worst > 1e-6 * radius) return g;
  g.layout = RigLayout::kArc;
  g.arc_radius_mm = radius;
  // Arc extent: 360° minus the largest gap between neighbouring camera angles.
  std::sort(angles.begin(), angles.end());
  double largest_gap = angles.front() + 2 * M_PI - angles.back();
  for (size_t i = 0; i + 1 < angles.size(); ++i) largest_gap = std::max(largest_gap, angles[i + 1] - angles[i]);
  g.arc_deg = (2 * M_PI - largest_gap) / kDeg;
  return g;
}

nlohmann::json RigSummaryJson(const Rig& rig) {
  const RigGeometry g = MeasureRigGeometry(rig);
  const Camera& first = rig.cameras.front();
  nlohmann::json j;
  j["name"] = rig.name;
  j["cameras"] = rig.cameras.size();
  j["resolution"] = {first.width, first.height};
  j["fov_deg"] = first.HorizontalFovDeg();
  j["layout"] = RigLayoutName(g.layout);
  j["unit"] = rig.unit;
  j["baseline_mm"] = g.baseline_mm;
  if (g.layout == RigLayout::kArc) {
    j["arc_deg"] = g.arc_deg;
    j["arc_radius_mm"] = g.arc_radius_mm;
  }
  j["distorted"] = std::any_of(rig.cameras.begin(), rig.cameras.end(),
                               [](const Camera& c) { return c.HasDistortion(); });
  return j;
}

std::string RigSummaryText(const Rig& rig) {
  const RigGeometry g = MeasureRigGeometry(rig);
  const Camera& first = rig.cameras.front();
  std::string s = fmt::format("rig {}\n", rig.name);
  auto line = [&](const char* key, const std::string& value) {
    s += fmt::format("  {:<18}{}\n", key, value);
  };
  line("cameras", fmt::format("{} of {}×{} px, {:.1f}° horizontal FOV", rig.cameras.size(),
                              first.width, first.height, first.HorizontalFovDeg()));
  line("layout", RigLayoutName(g.layout));
  line("baseline", fmt::format("{:.1f} mm", g.baseline_mm));
  if (g.layout == RigLayout::kArc) {
    line("arc", fmt::format("{:.2f}° of radius {:.1f} mm", g.arc_deg, g.arc_radius_mm));
  }
  line("world unit", rig.unit);
  return s;
}

double RigDistance(const Rig& rig, const Eigen::Vector3d& centre) {
  LFD_REQUIRE(!rig.cameras.empty(), "rig {}: no cameras", rig.name);
  const auto flat = [](const Eigen::Vector3d& p) { return Eigen::Vector2d(p.x(), p.z()); };
  const Eigen::Vector2d o = flat(centre);
  if (rig.cameras.size() >= 2 && MeasureRigGeometry(rig).layout == RigLayout::kLinear) {
    const Eigen::Vector2d a = flat(rig.cameras.front().Centre()), b = flat(rig.cameras.back().Centre());
    if ((b - a).norm() > 0) {
      const Eigen::Vector2d axis = (b - a).normalized();
      const Eigen::Vector2d d = o - a;
      return std::abs(d.x() * axis.y() - d.y() * axis.x());
    }
  }
  double sum = 0;
  for (const Camera& c : rig.cameras) sum += (flat(c.Centre()) - o).norm();
  return sum / static_cast<double>(rig.cameras.size());
}

}  // namespace lfd
