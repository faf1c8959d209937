// Rigid transforms and the quaternion conventions of the project: w, x, y, z, unit norm.
#pragma once

#include <Eigen/Geometry>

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
