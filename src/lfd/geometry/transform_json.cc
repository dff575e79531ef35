#include "lfd/geometry/transform_json.h"

#include <cmath>

#include "lfd/util/log.h"

namespace lfd {

nlohmann::json Sim3ToJson(const Sim3d& s) {
  const auto& q = s.rotation;
  const auto& t = s.translation;
  return {{"scale", s.scale}, {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}, {"translation", {t.x(), t.y(), t.z()}}};
}

Sim3d Sim3FromJson(const JsonValue& json) {
  json.ExpectOnlyKeys({"scale", "rotation_wxyz", "translation"});
  const double scale = json.Get("scale").AsPositive();
  const JsonValue rotation = json.Get("rotation_wxyz");
  const auto q = rotation.AsDoubleArray<4>();
  const auto t = json.Get("translation").AsDoubleArray<3>();
  const Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
  const double norm = quaternion.norm();
  if (!(norm > 1e-6) || !std::isfinite(norm)) rotation.Fail("a non-zero rotation quaternion [w, x, y, z]");
  if (std::abs(norm - 1.0) > 1e-6) {
    spdlog::warn("{}: {}: quaternion of length {:.6g} normalised to unit length", json.source(), rotation.path(), norm);
  }
  return Sim3d(scale, quaternion.normalized(), Eigen::Vector3d(t[0], t[1], t[2]));
}

}  // namespace lfd
