#include "mjcf_writer.hpp"

#include <dextrack/physics_sdk.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace dt::mujoco {
namespace {

class Xml {
 public:
  Xml() { out_ << std::setprecision(17); }
  template <class T>
  Xml& operator<<(const T& v) {
    out_ << v;
    return *this;
  }
  Xml& vec(const double* v, int n) {
    for (int i = 0; i < n; ++i) out_ << (i ? " " : "") << v[i];
    return *this;
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

void write_geom(Xml& x, const dt_geom& g, int index, bool self_collision) {
  // MuJoCo pairs geoms whose contype meets the other's conaffinity: the host's category and mask
  // (symmetric, so the same pairs).
  const sdk::CollisionFilter filter = sdk::collision_filter(g, self_collision);
  x << "<geom name=\"g" << index << "\" ";
  switch (g.type) {
    case DT_GEOM_SPHERE: x << "type=\"sphere\" size=\"" << g.size[0] << "\""; break;
    case DT_GEOM_BOX: x << "type=\"box\" size=\""; x.vec(g.size, 3) << "\""; break;
    case DT_GEOM_CAPSULE: x << "type=\"capsule\" size=\"" << g.size[0] << " " << g.size[1] << "\""; break;
    case DT_GEOM_CYLINDER: x << "type=\"cylinder\" size=\"" << g.size[0] << " " << g.size[1] << "\""; break;
    case DT_GEOM_PLANE: x << "type=\"plane\" size=\"0 0 1\""; break;
    case DT_GEOM_CONVEX_MESH: x << "type=\"mesh\" mesh=\"m" << index << "\""; break;
    default: throw sdk::Error(DT_ERROR_UNSUPPORTED, "geom type " + std::to_string(g.type) + " is not supported");
  }
  x << " pos=\"";
  x.vec(g.pos, 3) << "\" quat=\"";
  x.vec(g.quat, 4) << "\" contype=\"" << filter.category << "\" conaffinity=\"" << filter.mask
                   << "\" friction=\"" << g.friction << " 0.005 0.0001\" condim=\"4\"/>\n";
}

void write_joint(Xml& x, const dt_body& b, int index) {
  const dt_joint& j = b.joint;
  switch (j.type) {
    case DT_JOINT_FIXED: return;
    case DT_JOINT_FREE: x << "<freejoint name=\"j" << index << "\"/>\n"; return;
    case DT_JOINT_REVOLUTE:
    case DT_JOINT_PRISMATIC: break;
    default: throw sdk::Error(DT_ERROR_UNSUPPORTED, "joint type " + std::to_string(j.type) + " is not supported");
  }
  if (!(j.range[0] < j.range[1]))
    throw sdk::Error(DT_ERROR_INVALID_ARGUMENT, std::string("joint of body '") + b.name + "' has an empty range");
  x << "<joint name=\"j" << index << "\" type=\"" << (j.type == DT_JOINT_REVOLUTE ? "hinge" : "slide")
    << "\" axis=\"";
  x.vec(j.axis, 3) << "\" limited=\"true\" range=\"" << j.range[0] << " " << j.range[1] << "\" damping=\""
                   << j.damping << "\" armature=\"" << j.armature << "\" frictionloss=\"" << j.frictionloss
                   << "\"/>\n";
}

void write_body(Xml& x, const dt_scene& s, const std::vector<dt_body>& bodies, const std::vector<dt_geom>& geoms,
                int index) {
  const dt_body& b = bodies[static_cast<size_t>(index)];
  x << "<body name=\"" << body_name(b, index) << "\" pos=\"";
  x.vec(b.pos, 3) << "\" quat=\"";
  x.vec(b.quat, 4) << "\">\n";
  write_joint(x, b, index);
  if (b.role != DT_BODY_STATIC) {
    if (!(b.mass > 0.0))
      throw sdk::Error(DT_ERROR_INVALID_ARGUMENT, std::string("moving body '") + b.name + "' has no mass");
    x << "<inertial pos=\"";
    x.vec(b.com, 3) << "\" mass=\"" << b.mass << "\" fullinertia=\"";
    x.vec(b.inertia, 6) << "\"/>\n";
  }
  for (uint32_t g = b.geom_begin; g < b.geom_begin + b.geom_count; ++g)
    write_geom(x, geoms.at(g), static_cast<int>(g), s.hand_self_collision != 0);
  for (size_t c = 0; c < bodies.size(); ++c)
    if (bodies[c].parent == index) write_body(x, s, bodies, geoms, static_cast<int>(c));
  x << "</body>\n";
}

}  // namespace

std::string body_name(const dt_body& body, int index) {
  std::string name = "b" + std::to_string(index) + "_";
  for (const char* p = body.name; p && *p; ++p) name += (std::isalnum(static_cast<unsigned char>(*p)) ? *p : '_');
  return name;
}

std::string actuator_name(int dof) { return "dof" + std::to_string(dof); }

std::vector<dt_body> scene_bodies(const dt_scene& s) {
  std::vector<dt_body> out;
  for (uint32_t i = 0; i < s.body_count; ++i) out.push_back(sdk::element<dt_body>(s.bodies, s.body_stride, i));
  return out;
}

std::vector<dt_geom> scene_geoms(const dt_scene& s) {
  std::vector<dt_geom> out;
  for (uint32_t i = 0; i < s.geom_count; ++i) out.push_back(sdk::element<dt_geom>(s.geoms, s.geom_stride, i));
  return out;
}

std::string write_mjcf(const dt_scene& s) {
  const std::vector<dt_body> bodies = scene_bodies(s);
  const std::vector<dt_geom> geoms = scene_geoms(s);
  for (size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].parent >= static_cast<int>(i))
      throw sdk::Error(DT_ERROR_INVALID_ARGUMENT, std::string("body '") + bodies[i].name + "' comes before its parent");

  Xml x;
  x << "<mujoco model=\"dextrack\">\n"
    << "<compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"1e-7\" boundinertia=\"1e-12\"/>\n"
    // Implicit integration keeps the PD damping stable on light finger links at a 1/120 s step.
    << "<option timestep=\"" << s.timestep_s << "\" gravity=\"";
  x.vec(s.gravity, 3) << "\" integrator=\"implicit\" cone=\"elliptic\"/>\n"
                      // Measured at most 19 contacts and 76 constraint rows (LEAP, replay; Allegro
                      // under an untrained policy: 12 and 48). MuJoCo sizes each world's stack by
                      // ~5 njmax^2: 1000/200 made every world 50 MB and its creation 25-60 ms.
                      << "<size njmax=\"500\" nconmax=\"100\"/>\n";
  x << "<asset>\n";
  for (size_t g = 0; g < geoms.size(); ++g) {
    if (geoms[g].type != DT_GEOM_CONVEX_MESH) continue;
    if (geoms[g].mesh_vertex_count < 4 || geoms[g].mesh_vertices == nullptr)
      throw sdk::Error(DT_ERROR_INVALID_ARGUMENT, "convex mesh geom " + std::to_string(g) + " has fewer than 4 vertices");
    x << "<mesh name=\"m" << g << "\" vertex=\"";
    x.vec(geoms[g].mesh_vertices, static_cast<int>(3 * geoms[g].mesh_vertex_count)) << "\"/>\n";
  }
  x << "</asset>\n<worldbody>\n";
  for (size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].parent < 0) write_body(x, s, bodies, geoms, static_cast<int>(i));
  x << "</worldbody>\n<contact>\n";
  for (uint32_t e = 0; e < s.contact_exclude_count; ++e) {
    const int a = s.contact_excludes[2 * e], b = s.contact_excludes[2 * e + 1];
    if (a < 0 || b < 0 || a >= static_cast<int>(bodies.size()) || b >= static_cast<int>(bodies.size()))
      throw sdk::Error(DT_ERROR_INVALID_ARGUMENT, "contact exclude names a body out of range");
    x << "<exclude body1=\"" << body_name(bodies[static_cast<size_t>(a)], a) << "\" body2=\""
      << body_name(bodies[static_cast<size_t>(b)], b) << "\"/>\n";
  }
  x << "</contact>\n<actuator>\n";
  // PD as a general actuator: force = kp * ctrl - kp * q - kd * qdot, clamped to the effort limit.
  for (uint32_t d = 0; d < s.hand_dof_count; ++d) {
    const int bi = s.hand_dof_bodies[d];
    const dt_joint& j = bodies.at(static_cast<size_t>(bi)).joint;
    x << "<general name=\"" << actuator_name(static_cast<int>(d)) << "\" joint=\"j" << bi << "\" gaintype=\"fixed\" biastype=\"affine\" gainprm=\"" << j.kp
      << "\" biasprm=\"0 " << -j.kp << " " << -j.kd << "\" ctrllimited=\"true\" ctrlrange=\"" << j.range[0] << " "
      << j.range[1] << "\"";
    if (j.effort_limit > 0) x << " forcelimited=\"true\" forcerange=\"" << -j.effort_limit << " " << j.effort_limit << "\"";
    x << "/>\n";
  }
  x << "</actuator>\n</mujoco>\n";
  return x.str();
}

}  // namespace dt::mujoco
