// A manipulated object: primitive parts (a composite tool is a handle plus a head) or a convex
// mesh, with its density and category. References name their objects; scenes are built from them.
#pragma once

#include <string>
#include <vector>

#include "core/common/pose.hpp"
#include "core/common/symmetry.hpp"
#include "core/config/config.hpp"

namespace dt {

struct ObjectPart {
  int type = 0;  // DT_GEOM_SPHERE | BOX | CAPSULE | CYLINDER
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Pose pose;  // in the object frame
};

struct ObjectModel {
  std::string id;
  std::string category;
  double density = 500.0;
  double friction = 1.0;
  std::vector<ObjectPart> parts;       // primitives, or
  std::vector<double> mesh_vertices;   // a convex mesh: N x 3 in the object frame
  std::vector<int> mesh_faces;         // F x 3 (for the mass properties)

  // A hand-only capture's object: category "none", no parts, no mesh. Retargeting and rendering
  // take it; the stages that track an object refuse it.
  static constexpr const char* kNone = "none";
  bool none() const { return category == kNone && parts.empty() && mesh_vertices.empty(); }

  // Mass, centre of mass and inertia (about the centre of mass, object axes); overlaps between
  // parts are counted twice, which is negligible for the handle-and-head tools we build.
  void mass_properties(double& mass, Eigen::Vector3d& com, Eigen::Matrix3d& inertia) const;
  // How far the object reaches along a unit direction of its frame (its support function), and
  // its lowest and highest point along z.
  double extent(const Eigen::Vector3d& direction) const;
  double bottom_z() const;
  double top_z() const;
};

ObjectModel object_from_config(const ObjectConfig& config);

// The turns the object's shape cannot show (symmetry.hpp): a single primitive's; round parts on
// one axis turn about it (not end over end); any other shape, or a mesh, has none that we claim.
RotationSymmetry symmetry_of(const ObjectModel& object);

}  // namespace dt
