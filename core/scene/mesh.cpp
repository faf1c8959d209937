#include "core/scene/mesh.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/error.hpp"

namespace dt {

TriangleMesh load_obj(const std::string& path, double scale) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the mesh file");
  TriangleMesh mesh;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    throw InputError(path + ":" + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      Eigen::Vector3d v;
      if (!(s >> v.x() >> v.y() >> v.z())) fail("expected 'v x y z'");
      if (!v.allFinite()) fail("vertex is not finite");
      mesh.vertices.push_back(scale * v);
    } else if (tag == "f") {
      std::vector<int> ids;
      std::string item;
      while (s >> item) {
        int id = 0;
        try {
          id = std::stoi(item.substr(0, item.find('/')));
        } catch (const std::exception&) {
          fail("bad face index '" + item + "'");
        }
        if (id < 0) id = static_cast<int>(mesh.vertices.size()) + id + 1;  // relative index
        if (id < 1 || id > static_cast<int>(mesh.vertices.size())) fail("face index " + item + " out of range");
        ids.push_back(id - 1);
      }
      if (ids.size() < 3) fail("a face needs at least 3 vertices");
      for (std::size_t k = 1; k + 1 < ids.size(); ++k) mesh.triangles.emplace_back(ids[0], ids[k], ids[k + 1]);
    }
  }
  if (mesh.vertices.size() < 4) throw InputError(path + ": a mesh needs at least 4 vertices");
  return mesh;
}

MassProperties mass_properties(const TriangleMesh& mesh) {
  // Each triangle and the origin span a signed tetrahedron; sum their volume, first and second
  // moments. The covariance of a unit-density tetrahedron (0, a, b, c) is det/120 * (A C A^T)
  // with C the canonical [[2,1,1],[1,2,1],[1,1,2]].
  Eigen::Matrix3d canonical;
  canonical << 2, 1, 1, 1, 2, 1, 1, 1, 2;
  double volume = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    Eigen::Matrix3d A;
    A.col(0) = mesh.vertices[static_cast<std::size_t>(t[0])];
    A.col(1) = mesh.vertices[static_cast<std::size_t>(t[1])];
    A.col(2) = mesh.vertices[static_cast<std::size_t>(t[2])];
    const double det = A.determinant();
    volume += det / 6.0;
    first += det / 24.0 * (A.col(0) + A.col(1) + A.col(2));
    covariance += det / 120.0 * A * canonical * A.transpose();
  }
  if (!(volume > 1e-12)) throw InputError("the mesh is not closed and outward-oriented (its volume is not positive)");
  MassProperties out;
  out.volume = volume;
  out.centroid = first / volume;
  // Shift the covariance to the centroid, then inertia = trace(C) I - C.
  const Eigen::Matrix3d c = covariance - volume * out.centroid * out.centroid.transpose();
  out.inertia_per_density = c.trace() * Eigen::Matrix3d::Identity() - c;
  return out;
}

}  // namespace dt
