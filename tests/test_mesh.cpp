#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/common/error.hpp"
#include "core/scene/mesh.hpp"

namespace {

std::string write_cube(const std::string& name, double a) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream f(path);
  for (int i = 0; i < 8; ++i) f << "v " << (i & 1 ? a : -a) << " " << (i & 2 ? a : -a) << " " << (i & 4 ? a : -a) << "\n";
  // Outward-facing quads (1-based indices), as many exporters write them.
  f << "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  return path;
}

}  // namespace

TEST_CASE("an OBJ cube has the volume and inertia of a cube", "[mesh]") {
  const double a = 0.05;
  const dt::TriangleMesh mesh = dt::load_obj(write_cube("dextrack_cube.obj", a));
  CHECK(mesh.vertices.size() == 8);
  CHECK(mesh.triangles.size() == 12);
  const dt::MassProperties mp = dt::mass_properties(mesh);
  const double side = 2 * a;
  CHECK(mp.volume == Approx(side * side * side));
  CHECK(mp.centroid.norm() < 1e-12);
  const double i = mp.volume * side * side / 6.0;  // m (s^2 + s^2) / 12 per unit density
  CHECK(mp.inertia_per_density(0, 0) == Approx(i));
  CHECK(mp.inertia_per_density(2, 2) == Approx(i));
  CHECK(std::abs(mp.inertia_per_density(0, 1)) < 1e-12);
}

TEST_CASE("bad OBJ files are named with the line at fault", "[mesh]") {
  const std::string path = (std::filesystem::temp_directory_path() / "dextrack_bad.obj").string();
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 9\n";
  CHECK_THROWS_WITH(dt::load_obj(path), Catch::Contains("dextrack_bad.obj:5: face index 9 out of range"));
  CHECK_THROWS_AS(dt::load_obj("/nonexistent.obj"), dt::InputError);
  // An inward-facing (or open) mesh has no positive volume.
  const std::string flipped = (std::filesystem::temp_directory_path() / "dextrack_flipped.obj").string();
  std::ofstream(flipped) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 4 2\nf 1 3 4\nf 2 4 3\n";
  CHECK_THROWS_WITH(dt::mass_properties(dt::load_obj(flipped)), Catch::Contains("not closed and outward-oriented"));
}
