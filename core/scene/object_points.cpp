#include "core/scene/object_points.hpp"

#include <dextrack/dt_scene.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/common/error.hpp"

namespace dt {
namespace {

using Rng = std::mt19937_64;

double uniform(Rng& rng, double lo = 0.0, double hi = 1.0) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

Eigen::Vector3d on_sphere(Rng& rng) {
  const double z = uniform(rng, -1, 1), phi = uniform(rng, 0, 2 * M_PI), r = std::sqrt(1 - z * z);
  return {r * std::cos(phi), r * std::sin(phi), z};
}

double area(const ObjectPart& p) {
  const double r = p.size[0], h = p.size[1];
  switch (p.type) {
    case DT_GEOM_SPHERE: return 4 * M_PI * r * r;
    case DT_GEOM_BOX: return 8 * (p.size[0] * p.size[1] + p.size[1] * p.size[2] + p.size[0] * p.size[2]);
    case DT_GEOM_CYLINDER: return 2 * M_PI * r * 2 * h + 2 * M_PI * r * r;
    case DT_GEOM_CAPSULE: return 2 * M_PI * r * 2 * h + 4 * M_PI * r * r;
    default: throw Error("sample_surface: unknown part type " + std::to_string(p.type));
  }
}

// A point on the part's surface in the part frame.
Eigen::Vector3d on_part(const ObjectPart& p, Rng& rng) {
  const double r = p.size[0], h = p.size[1];
  switch (p.type) {
    case DT_GEOM_SPHERE: return r * on_sphere(rng);
    case DT_GEOM_BOX: {
      const Eigen::Vector3d e = p.size;
      const double faces[3] = {e.y() * e.z(), e.x() * e.z(), e.x() * e.y()};  // areas of the x, y, z face pairs
      double pick = uniform(rng, 0, faces[0] + faces[1] + faces[2]);
      int axis = 0;
      while (axis < 2 && pick > faces[axis]) pick -= faces[axis++];
      Eigen::Vector3d q(uniform(rng, -e.x(), e.x()), uniform(rng, -e.y(), e.y()), uniform(rng, -e.z(), e.z()));
      q[axis] = uniform(rng) < 0.5 ? -e[axis] : e[axis];
      return q;
    }
    case DT_GEOM_CYLINDER:
    case DT_GEOM_CAPSULE: {
      const double side = 2 * M_PI * r * 2 * h, ends = p.type == DT_GEOM_CYLINDER ? 2 * M_PI * r * r : 4 * M_PI * r * r;
      if (uniform(rng, 0, side + ends) < side) {
        const double phi = uniform(rng, 0, 2 * M_PI);
        return {r * std::cos(phi), r * std::sin(phi), uniform(rng, -h, h)};
      }
      if (p.type == DT_GEOM_CAPSULE) {
        Eigen::Vector3d q = r * on_sphere(rng);
        q.z() += q.z() >= 0 ? h : -h;
        return q;
      }
      const double rho = r * std::sqrt(uniform(rng)), phi = uniform(rng, 0, 2 * M_PI);
      return {rho * std::cos(phi), rho * std::sin(phi), uniform(rng) < 0.5 ? -h : h};
    }
    default: throw Error("sample_surface: unknown part type " + std::to_string(p.type));
  }
}

}  // namespace

std::vector<double> sample_surface(const ObjectModel& o, std::size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> out;
  out.reserve(3 * n);
  auto put = [&](const Eigen::Vector3d& v) { out.insert(out.end(), {v.x(), v.y(), v.z()}); };
  if (!o.mesh_faces.empty()) {
    const auto vertex = [&](int i) {
      const auto k = static_cast<std::size_t>(i) * 3;
      return Eigen::Vector3d(o.mesh_vertices[k], o.mesh_vertices[k + 1], o.mesh_vertices[k + 2]);
    };
    std::vector<double> cumulative;
    double total = 0;
    for (std::size_t f = 0; f + 2 < o.mesh_faces.size(); f += 3) {
      total += 0.5 * (vertex(o.mesh_faces[f + 1]) - vertex(o.mesh_faces[f])).cross(vertex(o.mesh_faces[f + 2]) - vertex(o.mesh_faces[f])).norm();
      cumulative.push_back(total);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t f = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), uniform(rng, 0, total)) - cumulative.begin());
      const Eigen::Vector3d a = vertex(o.mesh_faces[3 * f]), b = vertex(o.mesh_faces[3 * f + 1]), c = vertex(o.mesh_faces[3 * f + 2]);
      double u = uniform(rng), v = uniform(rng);
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      put(a + u * (b - a) + v * (c - a));
    }
    return out;
  }
  if (o.parts.empty()) throw Error("object '" + o.id + "' has no parts and no mesh to sample");
  std::vector<double> cumulative;
  double total = 0;
  for (const ObjectPart& p : o.parts) cumulative.push_back(total += area(p));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), uniform(rng, 0, total)) - cumulative.begin());
    const ObjectPart& p = o.parts[std::min(k, o.parts.size() - 1)];
    put(p.pose.position + p.pose.rotation * on_part(p, rng));
  }
  return out;
}

}  // namespace dt
