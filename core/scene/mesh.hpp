// Triangle meshes from OBJ files and their rigid-body mass properties.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <string>
#include <vector>

namespace dt {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  // polygons are fanned into triangles
};

// Reads v and f records (other records are ignored). Throws InputError naming file and line.
TriangleMesh load_obj(const std::string& path, double scale = 1.0);

struct MassProperties {
  double volume = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_per_density = Eigen::Matrix3d::Zero();  // about the centroid
};

// For a closed, outward-oriented mesh (divergence theorem over signed tetrahedra).
MassProperties mass_properties(const TriangleMesh& mesh);

}  // namespace dt
