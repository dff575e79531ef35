#pragma once
// Rigid and similarity transforms named by their frames (after COLMAP geometry/rigid3.h):
// `c_from_a = c_from_b * b_from_a`, `p_in_b = b_from_a * p_in_a`.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lfd {

struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& r, const Eigen::Vector3d& t) : rotation(r.normalized()), translation(t) {}

  Eigen::Matrix<double, 3, 4> ToMatrix() const {
    Eigen::Matrix<double, 3, 4> m;
    m.leftCols<3>() = rotation.toRotationMatrix();
    m.col(3) = translation;
    return m;
  }
  Rigid3d Inverse() const {
    const Eigen::Quaterniond inv = rotation.inverse();
    return Rigid3d(inv, -(inv * translation));
  }
};

inline Eigen::Vector3d operator*(const Rigid3d& b_from_a, const Eigen::Vector3d& p_in_a) {
  return b_from_a.rotation * p_in_a + b_from_a.translation;
}

inline Rigid3d operator*(const Rigid3d& c_from_b, const Rigid3d& b_from_a) {
  return Rigid3d(c_from_b.rotation * b_from_a.rotation, c_from_b * b_from_a.translation);
}

// p_in_b = scale · R · p_in_a + t.
struct Sim3d {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Sim3d() = default;
  Sim3d(double s, const Eigen::Quaterniond& r, const Eigen::Vector3d& t)
      : scale(s), rotation(r.normalized()), translation(t) {}

  Sim3d Inverse() const {
    const Eigen::Quaterniond inv = rotation.inverse();
    return Sim3d(1.0 / scale, inv, -(inv * translation) / scale);
  }
};

inline Eigen::Vector3d operator*(const Sim3d& b_from_a, const Eigen::Vector3d& p_in_a) {
  return b_from_a.scale * (b_from_a.rotation * p_in_a) + b_from_a.translation;
}

inline Sim3d operator*(const Sim3d& c_from_b, const Sim3d& b_from_a) {
  return Sim3d(c_from_b.scale * b_from_a.scale, c_from_b.rotation * b_from_a.rotation,
               c_from_b * b_from_a.translation);
}

// Rotation from yaw (about +y), pitch (about +x) and roll (about +z), degrees, applied as
// R = Ry(yaw) · Rx(pitch) · Rz(roll).
Eigen::Matrix3d RotationFromYawPitchRollDeg(double yaw_deg, double pitch_deg, double roll_deg);

}  // namespace lfd
