// Rigid transforms and the quaternion conventions of the project: w, x, y, z, unit norm.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace dt {

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();

  Pose operator*(const Pose& child) const {
    return {position + rotation * child.position, (rotation * child.rotation).normalized()};
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return position + rotation * point; }
  Pose inverse() const {
    const Eigen::Quaterniond inv = rotation.conjugate();
    return {-(inv * position), inv};
  }
};

// From a 7-vector x, y, z, qw, qx, qy, qz.
inline Pose pose_from7(const double* v) {
  return {Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized()};
}

inline void pose_to7(const Pose& p, double* out) {
  out[0] = p.position.x();
  out[1] = p.position.y();
  out[2] = p.position.z();
  out[3] = p.rotation.w();
  out[4] = p.rotation.x();
  out[5] = p.rotation.y();
  out[6] = p.rotation.z();
}

// URDF roll-pitch-yaw (fixed axes): R = Rz(yaw) Ry(pitch) Rx(roll).
inline Eigen::Quaterniond quat_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .normalized();
}

// The wrist's three revolute joints are x, then y, then z, each about the frame the previous one
// left (intrinsic): R = Rx(a) Ry(b) Rz(c).
inline Eigen::Quaterniond quat_from_wrist_euler(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()))
      .normalized();
}

}  // namespace dt

namespace dt {

// The inverse of quat_from_wrist_euler: angles (a, b, c) with R = Rx(a) Ry(b) Rz(c), each moved
// by a multiple of 2 pi to lie nearest `near` (so a trajectory stays continuous).
inline Eigen::Vector3d wrist_euler_from_quat(const Eigen::Quaterniond& q, const Eigen::Vector3d& near) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const double b = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  const double a = std::atan2(-R(1, 2), R(2, 2));
  const double c = std::atan2(-R(0, 1), R(0, 0));
  Eigen::Vector3d e(a, b, c);
  for (int k = 0; k < 3; ++k) e[k] = near[k] + std::remainder(e[k] - near[k], 2.0 * M_PI);
  return e;
}

}  // namespace dt
