#include "lfd/gl/gl_replay.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <fmt/format.h>

#include "lfd/util/error.h"

namespace lfd {
namespace {

// GL enums the replay knows.
constexpr uint32_t kModelview = 0x1700, kProjection = 0x1701;
constexpr uint32_t kLighting = 0x0B50, kLight0 = 0x4000, kNormalize = 0x0BA1, kFlat = 0x1D00;
constexpr uint32_t kAmbient = 0x1200, kDiffuse = 0x1201, kSpecular = 0x1202, kPosition = 0x1203, kEmission = 0x1600,
                   kShininess = 0x1601, kAmbientAndDiffuse = 0x1602;
constexpr uint32_t kCompile = 0x1300;
constexpr uint32_t kTriangles = 4, kTriangleStrip = 5, kTriangleFan = 6, kQuads = 7, kQuadStrip = 8, kPolygon = 9;

struct Light {
  bool on = false;
  Eigen::Vector4d ambient{0, 0, 0, 1}, diffuse{0, 0, 0, 1}, specular{0, 0, 0, 1};
  Eigen::Vector4d position{0, 0, 1, 0};  // eye space, transformed when set
};

struct Material {
  Eigen::Vector4d ambient{0.2, 0.2, 0.2, 1}, diffuse{0.8, 0.8, 0.8, 1}, specular{0, 0, 0, 1}, emission{0, 0, 0, 1};
  double shininess = 0;
};

struct Vertex {
  Eigen::Vector3d eye;
  Eigen::Vector4f colour;
};

class Replayer {
 public:
  Replayer() {
    stacks_[0].push_back(Eigen::Matrix4d::Identity());
    stacks_[1].push_back(Eigen::Matrix4d::Identity());
    stacks_[2].push_back(Eigen::Matrix4d::Identity());
    lights_[0].diffuse = lights_[0].specular = Eigen::Vector4d(1, 1, 1, 1);
  }

  void Run(const std::vector<GlCommand>& commands, EyeFrame* out, int depth) {
    LFD_REQUIRE(depth < 64, "gl replay: display lists nest more than 64 deep");
    for (const GlCommand& c : commands) {
      if (compiling_ && c.op != GlOp::kEndList) {
        lists_[*compiling_].push_back(c);
        if (!execute_too_) continue;
      }
      Execute(c, out, depth);
    }
  }

 private:
  Eigen::Matrix4d& Top() { return stacks_[mode_].back(); }

  void Execute(const GlCommand& c, EyeFrame* out, int depth) {
    const auto& f = c.f;
    switch (c.op) {
      case GlOp::kClear: out->clear_colour = clear_.cast<float>(); break;
      case GlOp::kClearColor:
        clear_ = Eigen::Vector4d(f[0], f[1], f[2], f[3]);
        out->clear_colour = clear_.cast<float>();
        break;
      case GlOp::kMatrixMode: mode_ = c.u[0] == kModelview ? 0 : c.u[0] == kProjection ? 1 : 2; break;
      case GlOp::kLoadIdentity: Top().setIdentity(); break;
      case GlOp::kLoadMatrix: Top() = Eigen::Map<const Eigen::Matrix4d>(f.data()); break;
      case GlOp::kMultMatrix: Top() = Top() * Eigen::Map<const Eigen::Matrix4d>(f.data()); break;
      case GlOp::kPushMatrix: stacks_[mode_].push_back(Top()); break;
      case GlOp::kPopMatrix:
        if (stacks_[mode_].size() > 1) stacks_[mode_].pop_back();
        break;
      case GlOp::kTranslate: {
        Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
        t.topRightCorner<3, 1>() = Eigen::Vector3d(f[0], f[1], f[2]);
        Top() = Top() * t;
        break;
      }
      case GlOp::kScale: Top() = Top() * Eigen::Vector4d(f[0], f[1], f[2], 1).asDiagonal().toDenseMatrix(); break;
      case GlOp::kRotate: {
        const Eigen::Vector3d axis(f[1], f[2], f[3]);
        if (axis.norm() == 0) break;
        Eigen::Matrix4d r = Eigen::Matrix4d::Identity();
        r.topLeftCorner<3, 3>() = Eigen::AngleAxisd(f[0] * M_PI / 180, axis.normalized()).toRotationMatrix();
        Top() = Top() * r;
        break;
      }
      case GlOp::kFrustum:
      case GlOp::kOrtho: {
        const double l = f[0], r = f[1], b = f[2], t = f[3], n = f[4], fa = f[5];
        Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
        if (c.op == GlOp::kFrustum) {
          m << 2 * n / (r - l), 0, (r + l) / (r - l), 0, 0, 2 * n / (t - b), (t + b) / (t - b), 0, 0, 0, -(fa + n) / (fa - n),
              -2 * fa * n / (fa - n), 0, 0, -1, 0;
        } else {
          m << 2 / (r - l), 0, 0, -(r + l) / (r - l), 0, 2 / (t - b), 0, -(t + b) / (t - b), 0, 0, -2 / (fa - n), -(fa + n) / (fa - n), 0,
              0, 0, 1;
        }
        Top() = Top() * m;
        break;
      }
      case GlOp::kViewport:
        out->viewport = {static_cast<int>(c.u[0]), static_cast<int>(c.u[1]), static_cast<int>(c.u[2]), static_cast<int>(c.u[3])};
        viewport_ = out->viewport;
        break;
      case GlOp::kEnable:
      case GlOp::kDisable: {
        ApplyCore(c, out);
        const bool on = c.op == GlOp::kEnable;
        if (c.u[0] == kLighting) lighting_ = on;
        if (c.u[0] == kNormalize) normalize_ = on;
        if (c.u[0] >= kLight0 && c.u[0] < kLight0 + 8) lights_[c.u[0] - kLight0].on = on;
        break;
      }
      case GlOp::kShadeModel: flat_ = c.u[0] == kFlat; break;
      case GlOp::kLight: {
        if (c.u[0] < kLight0 || c.u[0] >= kLight0 + 8) break;
        Light& l = lights_[c.u[0] - kLight0];
        const Eigen::Vector4d v(f[0], f[1], f[2], f[3]);
        if (c.u[1] == kAmbient) l.ambient = v;
        if (c.u[1] == kDiffuse) l.diffuse = v;
        if (c.u[1] == kSpecular) l.specular = v;
        if (c.u[1] == kPosition) l.position = stacks_[0].back() * v;  // eye space, by the modelview in effect
        break;
      }
      case GlOp::kMaterial: {
        const Eigen::Vector4d v(f[0], f[1], f[2], f[3]);
        if (c.u[1] == kAmbient || c.u[1] == kAmbientAndDiffuse) material_.ambient = v;
        if (c.u[1] == kDiffuse || c.u[1] == kAmbientAndDiffuse) material_.diffuse = v;
        if (c.u[1] == kSpecular) material_.specular = v;
        if (c.u[1] == kEmission) material_.emission = v;
        if (c.u[1] == kShininess) material_.shininess = f[0];
        break;
      }
      case GlOp::kColor: colour_ = Eigen::Vector4d(f[0], f[1], f[2], f[3]); break;
      case GlOp::kNormal: normal_ = Eigen::Vector3d(f[0], f[1], f[2]); break;
      case GlOp::kBegin:
        primitive_ = c.u[0];
        vertices_.clear();
        break;
      case GlOp::kVertex: {
        const Eigen::Vector4d p = stacks_[0].back() * Eigen::Vector4d(f[0], f[1], f[2], f[3]);
        const Eigen::Vector3d eye = p.head<3>() / (p.w() != 0 ? p.w() : 1.0);
        vertices_.push_back({eye, Shade(eye)});
        break;
      }
      case GlOp::kEnd: Assemble(out); break;
      case GlOp::kNewList:
        compiling_ = c.u[0];
        execute_too_ = c.u[1] != kCompile;
        lists_[c.u[0]].clear();
        break;
      case GlOp::kEndList:
        compiling_.reset();
        break;
      case GlOp::kCallList: {
        const auto it = lists_.find(c.u[0]);
        if (it != lists_.end()) Run(std::vector<GlCommand>(it->second), out, depth + 1);
        break;
      }
      case GlOp::kDeleteLists:
        for (uint32_t k = 0; k < c.u[1] && k < (1u << 24); ++k) lists_.erase(c.u[0] + k);
        break;
      case GlOp::kCentralDistance:
        central_ = f[0] > 0 ? std::optional<double>(f[0]) : std::nullopt;
        break;
      case GlOp::kUnsupported: Skip(out, c.data); break;
      default:
        if (CoreState::Handles(c.op)) ApplyCore(c, out);
        break;
    }
  }

  // Core-profile commands go to the GPU replay in order; the state they build persists.
  void ApplyCore(const GlCommand& c, EyeFrame* out) {
    core_.Apply(c, fmt::format("gl replay: frame {}", out->index));
    out->core_commands.push_back(c);
  }

  // GL 1.x lighting at one vertex, in eye space (front material; the viewer at infinity).
  Eigen::Vector4f Shade(const Eigen::Vector3d& eye) const {
    if (!lighting_) return colour_.cast<float>();
    const Eigen::Matrix3d normal_matrix = stacks_[0].back().topLeftCorner<3, 3>().inverse().transpose();
    Eigen::Vector3d n = normal_matrix * normal_;
    if (normalize_ && n.norm() > 0) n.normalize();
    const Eigen::Vector4d global_ambient(0.2, 0.2, 0.2, 1);
    Eigen::Vector3d c = material_.emission.head<3>() + global_ambient.head<3>().cwiseProduct(material_.ambient.head<3>());
    for (const Light& l : lights_) {
      if (!l.on) continue;
      const Eigen::Vector3d to_light = l.position.w() == 0 ? Eigen::Vector3d(l.position.head<3>().normalized())
                                                            : Eigen::Vector3d((l.position.head<3>() / l.position.w() - eye).normalized());
      const double diffuse = std::max(0.0, n.dot(to_light));
      c += l.ambient.head<3>().cwiseProduct(material_.ambient.head<3>()) + diffuse * l.diffuse.head<3>().cwiseProduct(material_.diffuse.head<3>());
      if (diffuse > 0 && material_.shininess > 0) {
        const Eigen::Vector3d half = (to_light + Eigen::Vector3d(0, 0, 1)).normalized();
        c += std::pow(std::max(0.0, n.dot(half)), material_.shininess) * l.specular.head<3>().cwiseProduct(material_.specular.head<3>());
      }
    }
    return Eigen::Vector4f(static_cast<float>(std::min(1.0, c.x())), static_cast<float>(std::min(1.0, c.y())),
                           static_cast<float>(std::min(1.0, c.z())), static_cast<float>(material_.diffuse.w()));
  }

  void Emit(EyeFrame* out, const Vertex& a, const Vertex& b, const Vertex& c, const Vertex& provoking) {
    EyeTriangle t;
    t.eye = {a.eye, b.eye, c.eye};
    t.colour = flat_ ? std::array<Eigen::Vector4f, 3>{provoking.colour, provoking.colour, provoking.colour}
                     : std::array<Eigen::Vector4f, 3>{a.colour, b.colour, c.colour};
    out->triangles.push_back(t);
  }

  // Immediate-mode primitives into triangles; flat shading takes GL's provoking vertex.
  void Assemble(EyeFrame* out) {
    const auto& v = vertices_;
    const size_t n = v.size();
    out->projection = stacks_[1].back();
    switch (primitive_) {
      case kTriangles:
        for (size_t i = 0; i + 2 < n; i += 3) Emit(out, v[i], v[i + 1], v[i + 2], v[i + 2]);
        break;
      case kTriangleStrip:
        for (size_t i = 0; i + 2 < n; ++i) {
          if (i % 2 == 0) Emit(out, v[i], v[i + 1], v[i + 2], v[i + 2]);
          else Emit(out, v[i + 1], v[i], v[i + 2], v[i + 2]);
        }
        break;
      case kTriangleFan:
        for (size_t i = 1; i + 1 < n; ++i) Emit(out, v[0], v[i], v[i + 1], v[i + 1]);
        break;
      case kQuads:
        for (size_t i = 0; i + 3 < n; i += 4) {
          Emit(out, v[i], v[i + 1], v[i + 2], v[i + 3]);
          Emit(out, v[i], v[i + 2], v[i + 3], v[i + 3]);
        }
        break;
      case kQuadStrip:
        for (size_t i = 0; i + 3 < n; i += 2) {
          Emit(out, v[i], v[i + 1], v[i + 3], v[i + 3]);
          Emit(out, v[i], v[i + 3], v[i + 2], v[i + 3]);
        }
        break;
      case kPolygon:
        for (size_t i = 1; i + 1 < n; ++i) Emit(out, v[0], v[i], v[i + 1], v[0]);
        break;
      default:
        Skip(out, primitive_ < 4 ? "points and lines" : "an unknown primitive");
        break;
    }
    vertices_.clear();
  }

  void Skip(EyeFrame* out, const std::string& what) {
    if (std::find(out->skipped.begin(), out->skipped.end(), what) == out->skipped.end()) out->skipped.push_back(what);
  }

  std::vector<Eigen::Matrix4d> stacks_[3];
  int mode_ = 0;
  std::array<int, 4> viewport_{0, 0, 0, 0};
  std::array<Light, 8> lights_;
  Material material_;
  bool lighting_ = false, normalize_ = false, flat_ = false;
  Eigen::Vector4d colour_{1, 1, 1, 1}, clear_{0, 0, 0, 0};
  Eigen::Vector3d normal_{0, 0, 1};
  uint32_t primitive_ = kTriangles;
  std::vector<Vertex> vertices_;
  std::map<uint32_t, std::vector<GlCommand>> lists_;
  std::optional<uint32_t> compiling_;
  bool execute_too_ = false;

 public:
  std::optional<double> central_;  // the hint in effect, frame to frame
  CoreState core_{/*keep_bytes=*/true};
  const std::array<int, 4>& viewport() const { return viewport_; }

  void WriteState(GlStreamWriter* w) const {
    for (const auto& [id, commands] : lists_) {
      w->Add(GlOp::kNewList, {id, kCompile});
      for (const GlCommand& c : commands) w->AddCommand(c);
      w->Add(GlOp::kEndList);
    }
    const auto on = [&](uint32_t cap, bool v) { w->Add(v ? GlOp::kEnable : GlOp::kDisable, {cap}); };
    on(kLighting, lighting_);
    on(kNormalize, normalize_);
    w->Add(GlOp::kShadeModel, {flat_ ? kFlat : 0x1D01u});
    // Light positions are kept in eye space: set them under an identity modelview.
    w->Add(GlOp::kMatrixMode, {kModelview});
    w->Add(GlOp::kLoadIdentity);
    for (uint32_t i = 0; i < 8; ++i) {
      const Light& l = lights_[i];
      on(kLight0 + i, l.on);
      w->Add(GlOp::kLight, {kLight0 + i, kAmbient}, {l.ambient[0], l.ambient[1], l.ambient[2], l.ambient[3]});
      w->Add(GlOp::kLight, {kLight0 + i, kDiffuse}, {l.diffuse[0], l.diffuse[1], l.diffuse[2], l.diffuse[3]});
      w->Add(GlOp::kLight, {kLight0 + i, kSpecular}, {l.specular[0], l.specular[1], l.specular[2], l.specular[3]});
      w->Add(GlOp::kLight, {kLight0 + i, kPosition}, {l.position[0], l.position[1], l.position[2], l.position[3]});
    }
    const auto material = [&](uint32_t pname, const Eigen::Vector4d& v) { w->Add(GlOp::kMaterial, {0x0408, pname}, {v[0], v[1], v[2], v[3]}); };
    material(kAmbient, material_.ambient);
    material(kDiffuse, material_.diffuse);
    material(kSpecular, material_.specular);
    material(kEmission, material_.emission);
    w->Add(GlOp::kMaterial, {0x0408, kShininess}, {material_.shininess, 0, 0, 0});
    w->Add(GlOp::kColor, {}, {colour_[0], colour_[1], colour_[2], colour_[3]});
    w->Add(GlOp::kNormal, {}, {normal_[0], normal_[1], normal_[2]});
    w->Add(GlOp::kClearColor, {}, {clear_[0], clear_[1], clear_[2], clear_[3]});
    for (int mode = 2; mode >= 0; --mode) {
      w->Add(GlOp::kMatrixMode, {static_cast<uint32_t>(0x1700 + mode)});
      for (size_t i = 0; i < stacks_[mode].size(); ++i) {
        if (i > 0) w->Add(GlOp::kPushMatrix);
        const Eigen::Matrix4d& m = stacks_[mode][i];
        w->Add(GlOp::kLoadMatrix, {}, {m(0, 0), m(1, 0), m(2, 0), m(3, 0), m(0, 1), m(1, 1), m(2, 1), m(3, 1), m(0, 2), m(1, 2), m(2, 2),
                                       m(3, 2), m(0, 3), m(1, 3), m(2, 3), m(3, 3)});
      }
    }
    w->Add(GlOp::kMatrixMode, {static_cast<uint32_t>(0x1700 + mode_)});
    w->Add(GlOp::kCentralDistance, {}, {central_ ? *central_ : 0.0});
    w->Add(GlOp::kViewport, {static_cast<uint32_t>(viewport_[0]), static_cast<uint32_t>(viewport_[1]), static_cast<uint32_t>(viewport_[2]),
                             static_cast<uint32_t>(viewport_[3])});
    core_.Write(w);
  }
};

}  // namespace

struct GlStateTracker::Impl {
  Replayer replayer;
};
GlStateTracker::GlStateTracker() : impl_(std::make_unique<Impl>()) {}
GlStateTracker::~GlStateTracker() = default;
void GlStateTracker::Advance(const GlFrame& frame) {
  EyeFrame ignored;
  impl_->replayer.Run(frame.commands, &ignored, 0);
}
void GlStateTracker::WriteState(GlStreamWriter* out) const { impl_->replayer.WriteState(out); }

bool EyeFrame::HasShaderDraws() const {
  return std::any_of(core_commands.begin(), core_commands.end(),
                     [](const GlCommand& c) { return c.op == GlOp::kDrawArrays || c.op == GlOp::kDrawElements; });
}

size_t EyeFrame::ShaderTriangleCount() const {
  size_t n = 0;
  for (const GlCommand& c : core_commands) {
    if (c.op != GlOp::kDrawArrays && c.op != GlOp::kDrawElements) continue;
    const uint32_t mode = c.u[0], count = c.op == GlOp::kDrawArrays ? c.u[2] : c.u[1];
    const uint32_t instances = c.op == GlOp::kDrawArrays ? c.u[3] : c.u[4];
    const size_t per = mode == kTriangles ? count / 3 : (mode == kTriangleStrip || mode == kTriangleFan) && count >= 3 ? count - 2 : 0;
    n += per * instances;
  }
  return n;
}

EyeFrame ReplayEyeFrame(const std::vector<GlFrame>& frames, size_t index) {
  LFD_REQUIRE(index < frames.size(), "gl replay: frame {} asked of a stream of {} frames", index, frames.size());
  Replayer replayer;
  EyeFrame out;
  for (size_t i = 0; i <= index; ++i) {
    EyeFrame frame;
    frame.index = frames[i].index;
    frame.viewport = replayer.viewport();
    if (i == index) frame.core_start = std::make_shared<const CoreState>(replayer.core_);
    replayer.Run(frames[i].commands, &frame, 0);
    frame.central_distance = replayer.central_;
    if (i == index) out = std::move(frame);
  }
  return out;
}

}  // namespace lfd
