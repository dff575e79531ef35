#include "lfd/scene/ray_tracer.h"

#include <embree3/rtcore.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lfd/util/check.h"
#include "lfd/util/error.h"
#include "lfd/util/log.h"

namespace lfd {
namespace {

const char* EmbreeErrorName(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unknown";
}

void OnEmbreeError(void*, RTCError code, const char* message) {
  spdlog::error("Embree: {} ({})", message ? message : "", EmbreeErrorName(code));
}

// One Embree device for the process. (Not "threads=1": with TBB that caps every TBB
// parallel loop in the process at one thread; builds are serialised in an arena instead.)
RTCDevice Device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) {
      ThrowInputError("Embree: cannot create a device ({})", EmbreeErrorName(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceErrorFunction(d, OnEmbreeError, nullptr);
    return d;
  }();
  return device;
}

// 1 when Embree may be handed lane i of a packet (RayTracer::kMaxOriginCoordinate), judged on
// the floats Embree gets; every comparison is false for NaN, so NaN anywhere fails.
inline int Traceable(const RTCRay8& r, int i) {
  constexpr float kMax = static_cast<float>(RayTracer::kMaxOriginCoordinate);
  constexpr float kTolerance = static_cast<float>(RayTracer::kUnitTolerance);
  const float d2 = r.dir_x[i] * r.dir_x[i] + r.dir_y[i] * r.dir_y[i] + r.dir_z[i] * r.dir_z[i];
  return (std::abs(r.org_x[i]) <= kMax) & (std::abs(r.org_y[i]) <= kMax) & (std::abs(r.org_z[i]) <= kMax) &
         (std::abs(d2 - 1.0f) <= kTolerance) & (r.tfar[i] >= 0.0f);
}

// The first of the packet's `count` active lanes that is not traceable, or −1. It runs for
// every packet traced, so it is written to vectorise: `&` rather than `&&`, ints, and a
// function of its own. Inlined into Trace, GCC kept the check scalar and kept the packet's
// floats alive across it (spilled): 37 more instructions a ray; like this, 10 (callgrind on
// bench/scene_render_bench BM_TraceShadedRays: +2.6% of Trace's own, time within noise).
[[gnu::noinline]] int UntraceableLane(const RTCRay8& r, int count) {
  int any = 0;
  for (int i = 0; i < 8; ++i) any |= Traceable(r, i) ^ 1;
  if (any == 0) [[likely]] return -1;
  for (int i = 0; i < count; ++i) {
    if (!Traceable(r, i)) return i;
  }
  return -1;  // unreachable: the inactive lanes repeat lane 0's ray with t_max = +inf
}

[[noreturn]] void ThrowUntraceable(const std::string& scene, const Ray& r, double t_max, int index, int n) {
  ThrowInputError(
      "ray tracer (scene \"{}\"): ray {} of {} has origin ({}, {}, {}), direction ({}, {}, {}), t_max {}; expected "
      "every origin coordinate within ±{:g} (the tracer's frame units), a unit direction and t_max ≥ 0",
      scene, index, n, r.origin.x(), r.origin.y(), r.origin.z(), r.direction.x(), r.direction.y(), r.direction.z(),
      t_max, RayTracer::kMaxOriginCoordinate);
}

struct BakedMesh {
  std::vector<Eigen::Vector3f> positions;  // in the tracer's frame
  const Mesh* mesh = nullptr;
};

}  // namespace

struct RayTracer::Impl {
  RTCScene scene = nullptr;
  std::vector<BakedMesh> meshes;  // index = Embree geometry id
  const Scene* source = nullptr;
  Eigen::Vector3d light_dir;     // in the tracer's frame
  size_t triangles = 0;

  void Shade(const Ray& ray, unsigned geom_id, unsigned prim_id, float u, float v, float tfar,
             Hit& hit) const;
};

RayTracer::RayTracer(const Scene& scene, const Sim3d& frame_from_world, int frame)
    : impl_(std::make_unique<Impl>()), frame_from_world_(frame_from_world) {
  scene.Check("scene " + scene.name);
  impl_->source = &scene;
  impl_->light_dir = (frame_from_world.rotation * scene.lighting.direction_to_light).normalized();
  RTCDevice device = Device();
  impl_->scene = rtcNewScene(device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  for (const Mesh& m : scene.meshes) {
    BakedMesh baked;
    baked.mesh = &m;
    const Eigen::Vector3d offset = m.motion.OffsetAt(frame);
    baked.positions.reserve(m.positions.size());
    for (const auto& p : m.positions) {
      baked.positions.push_back((frame_from_world * (m.world_from_object * p.cast<double>() + offset)).cast<float>());
    }
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), baked.positions.size()));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned), m.triangles.size()));
    if (!vb || !ib) ThrowInputError("Embree: cannot allocate buffers for mesh \"{}\"", m.name);
    for (size_t i = 0; i < baked.positions.size(); ++i) {
      vb[3 * i + 0] = baked.positions[i].x();
      vb[3 * i + 1] = baked.positions[i].y();
      vb[3 * i + 2] = baked.positions[i].z();
    }
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
    }
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(impl_->scene, geom);
    rtcReleaseGeometry(geom);
    LFD_CHECK_EQ(id, impl_->meshes.size());
    impl_->triangles += m.triangles.size();
    impl_->meshes.push_back(std::move(baked));
  }
  // A one-thread arena: the BVH's structure, and so every hit, cannot depend on scheduling.
  tbb::task_arena(1).execute([&] { rtcCommitScene(impl_->scene); });
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) {
    ThrowInputError("Embree: building scene \"{}\" failed ({})", scene.name, EmbreeErrorName(error));
  }
}

RayTracer::~RayTracer() {
  if (impl_ && impl_->scene) rtcReleaseScene(impl_->scene);
}

size_t RayTracer::triangle_count() const { return impl_->triangles; }

void RayTracer::Impl::Shade(const Ray& ray, unsigned geom_id, unsigned prim_id, float u, float v,
                            float tfar, Hit& hit) const {
  const BakedMesh& baked = meshes[geom_id];
  const Mesh& m = *baked.mesh;
  const Eigen::Vector3i& tri = m.triangles[prim_id];
  const Eigen::Vector3d a = baked.positions[tri[0]].cast<double>();
  const Eigen::Vector3d b = baked.positions[tri[1]].cast<double>();
  const Eigen::Vector3d c = baked.positions[tri[2]].cast<double>();
  Eigen::Vector3d n = (b - a).cross(c - a);
  const double nd = n.dot(ray.direction);
  // Refine the distance against the triangle's plane in double precision.
  double t = tfar;
  if (std::abs(nd) > 1e-12 * n.norm()) t = n.dot(a - ray.origin) / nd;
  n.normalize();
  if (nd > 0) n = -n;  // two-sided: face the viewer
  hit.distance = t;
  hit.point = ray.origin + t * ray.direction;
  hit.object_id = m.object_id;
  Eigen::Vector3f colour = m.colour;
  if (m.texture >= 0) {
    const float w = 1.0f - u - v;
    const Eigen::Vector2f uv = w * m.uvs[tri[0]] + u * m.uvs[tri[1]] + v * m.uvs[tri[2]];
    colour = colour.cwiseProduct(source->textures[m.texture].Sample(uv.x(), uv.y()));
  }
  const double lambert = std::max(0.0, n.dot(light_dir));
  const float shade = static_cast<float>(source->lighting.ambient + source->lighting.diffuse * lambert);
  colour *= shade;
  if (m.specular > 0.0f && lambert > 0.0) {  // only where the light reaches the face
    const Eigen::Vector3d half = (light_dir - ray.direction.normalized()).normalized();
    const double highlight = std::pow(std::max(0.0, n.dot(half)), static_cast<double>(m.shininess));
    colour.array() += static_cast<float>(m.specular * highlight);
  }
  hit.colour = colour.cwiseMin(1.0f);
}

void RayTracer::Trace(const Ray* rays, int n, Hit* hits) const { Trace(rays, nullptr, n, hits); }

void RayTracer::Trace(const Ray* rays, const double* t_max, int n, Hit* hits) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const Eigen::Vector3f background = impl_->source->background;
  for (int base = 0; base < n; base += 8) {
    const int count = std::min(8, n - base);
    alignas(32) RTCRayHit8 packet;
    alignas(32) int valid[8];
    for (int i = 0; i < 8; ++i) {
      const bool on = i < count;
      valid[i] = on ? -1 : 0;
      const Ray& r = rays[base + (on ? i : 0)];  // lanes past n repeat ray `base` (inactive)
      packet.ray.org_x[i] = static_cast<float>(r.origin.x());
      packet.ray.org_y[i] = static_cast<float>(r.origin.y());
      packet.ray.org_z[i] = static_cast<float>(r.origin.z());
      packet.ray.dir_x[i] = static_cast<float>(r.direction.x());
      packet.ray.dir_y[i] = static_cast<float>(r.direction.y());
      packet.ray.dir_z[i] = static_cast<float>(r.direction.z());
      packet.ray.tnear[i] = 0.0f;
      packet.ray.tfar[i] = t_max && on ? static_cast<float>(t_max[base + i]) : std::numeric_limits<float>::infinity();
      packet.ray.time[i] = 0.0f;
      packet.ray.mask[i] = 0xffffffffu;
      packet.ray.id[i] = static_cast<unsigned>(i);
      packet.ray.flags[i] = 0;
      packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    if (const int bad = UntraceableLane(packet.ray, count); bad >= 0) [[unlikely]] {
      const int k = base + bad;
      ThrowUntraceable(impl_->source->name, rays[k], t_max ? t_max[k] : std::numeric_limits<double>::infinity(), k, n);
    }
    rtcIntersect8(valid, impl_->scene, &context, &packet);
    for (int i = 0; i < count; ++i) {
      Hit& hit = hits[base + i];
      hit = Hit{};
      if (packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
        hit.colour = background;
        continue;
      }
      impl_->Shade(rays[base + i], packet.hit.geomID[i], packet.hit.primID[i], packet.hit.u[i],
                   packet.hit.v[i], packet.ray.tfar[i], hit);
    }
  }
}

Hit RayTracer::Trace(const Ray& ray) const {
  Hit hit;
  Trace(&ray, 1, &hit);
  return hit;
}

}  // namespace lfd
