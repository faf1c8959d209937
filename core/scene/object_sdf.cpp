#include "core/scene/object_sdf.hpp"

#include <dextrack/dt_scene.h>

#include "core/common/error.hpp"

namespace dt {

ObjectSdf::ObjectSdf(const ObjectModel& object) {
  static_assert(DT_GEOM_SPHERE == 1 && DT_GEOM_BOX == 2 && DT_GEOM_CAPSULE == 3 && DT_GEOM_CYLINDER == 4,
                "part_distance() numbers the primitives as dt_scene.h does");
  for (const ObjectPart& p : object.parts) {
    if (p.type < DT_GEOM_SPHERE || p.type > DT_GEOM_CYLINDER)
      throw InputError("object '" + object.id + "': part of unknown type " + std::to_string(p.type));
    parts_.push_back({p.type, p.size, p.pose.rotation.conjugate().toRotationMatrix(), p.pose.position});
  }
  // A convex mesh: one plane per face, its normal turned away from the centroid.
  const std::vector<double>& v = object.mesh_vertices;
  const std::size_t n = v.size() / 3;
  if (n == 0) return;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) centroid += Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  centroid /= static_cast<double>(n);
  const auto vertex = [&](int i) {
    const std::size_t k = static_cast<std::size_t>(i);
    return Eigen::Vector3d(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
  };
  for (std::size_t f = 0; f + 2 < object.mesh_faces.size(); f += 3) {
    const Eigen::Vector3d a = vertex(object.mesh_faces[f]), b = vertex(object.mesh_faces[f + 1]),
                          c = vertex(object.mesh_faces[f + 2]);
    Eigen::Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-12) continue;  // a degenerate face bounds nothing
    normal.normalize();
    double offset = normal.dot(a);
    if (normal.dot(centroid) - offset > 0) {
      normal = -normal;
      offset = -offset;
    }
    planes_.emplace_back(normal.x(), normal.y(), normal.z(), offset);
  }
}

}  // namespace dt
