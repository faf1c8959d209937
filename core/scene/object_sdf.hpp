// Signed distance to an object (metres, negative inside), in the object's frame: exact for the
// primitive parts (the union's distance is the smallest part's), for a convex mesh the largest
// face-plane distance (exact inside, a lower bound outside). Templated on the scalar so that
// Ceres' Jets differentiate it (the retargeting's penetration term); sqrt is kept away from 0.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "core/scene/object_model.hpp"

namespace dt {

class ObjectSdf {
 public:
  explicit ObjectSdf(const ObjectModel& object);

  template <class T>
  T operator()(const Eigen::Matrix<T, 3, 1>& p) const {
    using std::abs;
    using std::sqrt;
    T best = T(1e9);
    for (const Part& part : parts_) {
      const Eigen::Matrix<T, 3, 1> q = part.to_part.cast<T>() * (p - part.origin.cast<T>());
      const T d = part_distance(part.type, part.size, q);
      if (d < best) best = d;
    }
    if (!planes_.empty()) {
      T inside = T(-1e9);
      for (const Eigen::Vector4d& plane : planes_) {
        const T d = plane.head<3>().cast<T>().dot(p) - T(plane[3]);
        if (d > inside) inside = d;
      }
      if (inside < best) best = inside;
    }
    return best;
  }

 private:
  struct Part {
    int type;
    Eigen::Vector3d size;
    Eigen::Matrix3d to_part;  // object -> part rotation
    Eigen::Vector3d origin;   // part origin in the object frame
  };

  template <class T>
  static T length(T squared) {
    using std::sqrt;
    return sqrt(squared + T(1e-20));
  }
  template <class T>
  static T positive(T v) {
    return v > T(0) ? v : T(0);
  }

  template <class T>
  static T part_distance(int type, const Eigen::Vector3d& s, const Eigen::Matrix<T, 3, 1>& q) {
    using std::abs;
    if (type == 1) return length(q.squaredNorm()) - T(s[0]);  // DT_GEOM_SPHERE
    if (type == 2) {                                           // DT_GEOM_BOX: half extents
      const T dx = abs(q.x()) - T(s[0]), dy = abs(q.y()) - T(s[1]), dz = abs(q.z()) - T(s[2]);
      const T outside_sq = positive(dx) * positive(dx) + positive(dy) * positive(dy) + positive(dz) * positive(dz);
      T inside = dx > dy ? dx : dy;
      if (dz > inside) inside = dz;
      return outside_sq > T(0) ? length(outside_sq) : inside;
    }
    if (type == 3) {  // DT_GEOM_CAPSULE: radius, half-length along z
      T z = q.z();
      if (z > T(s[1])) z = T(s[1]);
      if (z < T(-s[1])) z = T(-s[1]);
      const T dz = q.z() - z;
      return length(q.x() * q.x() + q.y() * q.y() + dz * dz) - T(s[0]);
    }
    // DT_GEOM_CYLINDER: radius, half-length along z
    const T dr = length(q.x() * q.x() + q.y() * q.y()) - T(s[0]), dz = abs(q.z()) - T(s[1]);
    const T outside_sq = positive(dr) * positive(dr) + positive(dz) * positive(dz);
    return outside_sq > T(0) ? length(outside_sq) : (dr > dz ? dr : dz);
  }

  std::vector<Part> parts_;
  std::vector<Eigen::Vector4d> planes_;  // outward normal n, offset d: n.p - d <= 0 inside
};

}  // namespace dt
