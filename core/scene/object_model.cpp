#include "core/scene/object_model.hpp"

#include <dextrack/dt_scene.h>

#include <cmath>

#include "core/common/error.hpp"
#include "core/scene/mesh.hpp"

namespace dt {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Volume and inertia per unit density of a primitive about its centre, in its own axes.
void solid(int type, const Eigen::Vector3d& s, double& volume, Eigen::Vector3d& inertia) {
  const double r = s[0], h = s[1];
  switch (type) {
    case DT_GEOM_BOX:
      volume = 8 * s.prod();
      inertia = volume / 3 * Eigen::Vector3d(s[1] * s[1] + s[2] * s[2], s[0] * s[0] + s[2] * s[2], s[0] * s[0] + s[1] * s[1]);
      return;
    case DT_GEOM_SPHERE:
      volume = 4.0 / 3.0 * kPi * r * r * r;
      inertia = Eigen::Vector3d::Constant(0.4 * volume * r * r);
      return;
    case DT_GEOM_CYLINDER: {
      volume = kPi * r * r * 2 * h;
      const double ixx = volume * (3 * r * r + 4 * h * h) / 12;
      inertia = Eigen::Vector3d(ixx, ixx, volume * r * r / 2);
      return;
    }
    case DT_GEOM_CAPSULE: {
      const double vc = kPi * r * r * 2 * h, vs = 4.0 / 3.0 * kPi * r * r * r;
      const double ixx = vc * (4 * h * h / 12 + r * r / 4) + vs * (0.4 * r * r + h * h + 0.75 * h * r);
      volume = vc + vs;
      inertia = Eigen::Vector3d(ixx, ixx, vc * r * r / 2 + vs * 0.4 * r * r);
      return;
    }
    default: throw InputError("object part of unknown type " + std::to_string(type));
  }
}

// Half extent of a part along a unit direction (in the object frame).
double support(const ObjectPart& p, const Eigen::Vector3d& dir) {
  const Eigen::Vector3d d = p.pose.rotation.conjugate() * dir;
  switch (p.type) {
    case DT_GEOM_BOX: return p.size.cwiseProduct(d.cwiseAbs()).sum();
    case DT_GEOM_SPHERE: return p.size[0];
    case DT_GEOM_CAPSULE: return p.size[0] + p.size[1] * std::abs(d.z());
    case DT_GEOM_CYLINDER:
      return p.size[1] * std::abs(d.z()) + p.size[0] * std::sqrt(std::max(0.0, 1 - d.z() * d.z()));
    default: return 0;
  }
}

}  // namespace

void ObjectModel::mass_properties(double& mass, Eigen::Vector3d& com, Eigen::Matrix3d& inertia) const {
  if (!mesh_vertices.empty()) {
    TriangleMesh m;
    for (std::size_t i = 0; i + 2 < mesh_vertices.size(); i += 3)
      m.vertices.emplace_back(mesh_vertices[i], mesh_vertices[i + 1], mesh_vertices[i + 2]);
    for (std::size_t i = 0; i + 2 < mesh_faces.size(); i += 3)
      m.triangles.emplace_back(mesh_faces[i], mesh_faces[i + 1], mesh_faces[i + 2]);
    const MassProperties mp = dt::mass_properties(m);
    mass = density * mp.volume;
    com = mp.centroid;
    inertia = density * mp.inertia_per_density;
    return;
  }
  if (parts.empty()) throw InputError("object '" + id + "' has neither parts nor a mesh");
  mass = 0;
  com.setZero();
  std::vector<double> masses;
  for (const ObjectPart& p : parts) {
    double v;
    Eigen::Vector3d i;
    solid(p.type, p.size, v, i);
    masses.push_back(density * v);
    mass += density * v;
    com += density * v * p.pose.position;
  }
  com /= mass;
  inertia.setZero();
  for (std::size_t k = 0; k < parts.size(); ++k) {
    double v;
    Eigen::Vector3d i;
    solid(parts[k].type, parts[k].size, v, i);
    const Eigen::Matrix3d R = parts[k].pose.rotation.toRotationMatrix();
    const Eigen::Vector3d d = parts[k].pose.position - com;
    inertia += R * (density * i).asDiagonal() * R.transpose() +
               masses[k] * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
}

double ObjectModel::extent(const Eigen::Vector3d& direction) const {
  double furthest = 0;
  bool first = true;
  for (const ObjectPart& p : parts) {
    const double x = p.pose.position.dot(direction) + support(p, direction);
    furthest = first ? x : std::max(furthest, x);
    first = false;
  }
  for (std::size_t i = 0; i + 2 < mesh_vertices.size(); i += 3) {
    const double x = Eigen::Vector3d(mesh_vertices[i], mesh_vertices[i + 1], mesh_vertices[i + 2]).dot(direction);
    furthest = first ? x : std::max(furthest, x);
    first = false;
  }
  return furthest;
}

double ObjectModel::bottom_z() const { return -extent(-Eigen::Vector3d::UnitZ()); }

double ObjectModel::top_z() const { return extent(Eigen::Vector3d::UnitZ()); }

ObjectModel object_from_config(const ObjectConfig& c) {
  ObjectModel o;
  o.id = "config_object";
  o.category = c.shape;
  o.density = c.density;
  o.friction = c.friction;
  if (c.shape == "mesh") {
    const TriangleMesh mesh = load_obj(c.mesh, c.mesh_scale);
    for (const Eigen::Vector3d& v : mesh.vertices) o.mesh_vertices.insert(o.mesh_vertices.end(), {v.x(), v.y(), v.z()});
    for (const Eigen::Vector3i& t : mesh.triangles) o.mesh_faces.insert(o.mesh_faces.end(), {t[0], t[1], t[2]});
    try {
      double m;
      Eigen::Vector3d com;
      Eigen::Matrix3d inertia;
      o.mass_properties(m, com, inertia);
    } catch (const InputError& e) {
      throw InputError(c.mesh + ": " + e.what());
    }
    return o;
  }
  ObjectPart p;
  p.type = c.shape == "box" ? DT_GEOM_BOX : c.shape == "sphere" ? DT_GEOM_SPHERE
           : c.shape == "cylinder" ? DT_GEOM_CYLINDER : DT_GEOM_CAPSULE;
  for (std::size_t i = 0; i < c.size.size() && i < 3; ++i) p.size[static_cast<Eigen::Index>(i)] = c.size[i];
  o.parts.push_back(p);
  return o;
}

RotationSymmetry symmetry_of(const ObjectModel& object) {
  if (object.parts.empty() || !object.mesh_vertices.empty()) return {};
  if (object.parts.size() == 1) {
    const ObjectPart& p = object.parts.front();
    return RotationSymmetry::of_primitive(p.type, p.size, p.pose.rotation);
  }
  // Several parts: round ones (spheres, capsules, cylinders) strung on one line, as a spoon's bowl
  // on its handle, turn freely about it, but their ends differ. Anything else claims none.
  const ObjectPart* axis_part = nullptr;
  for (const ObjectPart& p : object.parts) {
    if (p.type != DT_GEOM_SPHERE && p.type != DT_GEOM_CAPSULE && p.type != DT_GEOM_CYLINDER) return {};
    if (p.type != DT_GEOM_SPHERE && !axis_part) axis_part = &p;
  }
  if (!axis_part) return {};  // spheres only: a line through their centres would do, but none are built
  const Eigen::Vector3d a = (axis_part->pose.rotation * Eigen::Vector3d::UnitZ()).normalized(), c = axis_part->pose.position;
  const double tolerance = 1e-6;
  for (const ObjectPart& p : object.parts) {
    const Eigen::Vector3d off = p.pose.position - c;
    if ((off - off.dot(a) * a).norm() > tolerance) return {};  // off the line
    if (p.type != DT_GEOM_SPHERE && (p.pose.rotation * Eigen::Vector3d::UnitZ()).cross(a).norm() > tolerance) return {};
  }
  RotationSymmetry s;
  s.kind = RotationSymmetry::Kind::axial;
  s.axis = a;
  s.ends_alike = false;
  return s;
}

}  // namespace dt
