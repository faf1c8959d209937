#include "core/scene/scene.hpp"

#include <dextrack/physics_sdk.hpp>

#include "core/common/error.hpp"

namespace dt {
namespace {

void copy3(const Eigen::Vector3d& v, double* out) {
  for (int i = 0; i < 3; ++i) out[i] = v[i];
}

void copy_quat(const Eigen::Quaterniond& q, double* out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

}  // namespace

int Scene::body_index(const std::string& name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].name == name) return static_cast<int>(i);
  return -1;
}

const LinkFrame& Scene::link(const std::string& name) const {
  const auto it = links.find(name);
  if (it == links.end()) throw InputError("the hand has no link named '" + name + "'");
  return it->second;
}

std::vector<double> Scene::dof_lower() const {
  std::vector<double> out;
  for (int b : hand_dofs) out.push_back(bodies[static_cast<std::size_t>(b)].joint.lower);
  return out;
}

std::vector<double> Scene::dof_upper() const {
  std::vector<double> out;
  for (int b : hand_dofs) out.push_back(bodies[static_cast<std::size_t>(b)].joint.upper);
  return out;
}

SceneView::SceneView(const Scene& s) {
  for (const Body& b : s.bodies) {
    dt_body c{};
    c.struct_size = sizeof(dt_body);
    c.struct_version = DT_BODY_VERSION;
    c.name = b.name.c_str();
    c.parent = b.parent;
    c.role = b.role;
    copy3(b.pose.position, c.pos);
    copy_quat(b.pose.rotation, c.quat);
    c.joint.type = b.joint.type;
    c.joint.dof_index = b.joint.dof_index;
    copy3(b.joint.axis, c.joint.axis);
    c.joint.range[0] = b.joint.lower;
    c.joint.range[1] = b.joint.upper;
    c.joint.kp = b.joint.kp;
    c.joint.kd = b.joint.kd;
    c.joint.effort_limit = b.joint.effort_limit;
    c.joint.velocity_limit = b.joint.velocity_limit;
    c.joint.damping = b.joint.damping;
    c.joint.armature = b.joint.armature;
    c.joint.frictionloss = b.joint.frictionloss;
    c.mass = b.mass;
    copy3(b.com, c.com);
    const Eigen::Matrix3d& I = b.inertia;
    const double inertia[6] = {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)};
    for (int k = 0; k < 6; ++k) c.inertia[k] = inertia[k];
    c.geom_begin = static_cast<uint32_t>(geoms_.size());
    c.geom_count = static_cast<uint32_t>(b.geoms.size());
    for (const Geom& g : b.geoms) {
      dt_geom cg{};
      cg.struct_size = sizeof(dt_geom);
      cg.struct_version = DT_GEOM_VERSION;
      cg.type = g.type;
      cg.collision_group = g.collision_group;
      copy3(g.size, cg.size);
      copy3(g.pose.position, cg.pos);
      copy_quat(g.pose.rotation, cg.quat);
      cg.mesh_vertices = g.mesh_vertices.empty() ? nullptr : g.mesh_vertices.data();
      cg.mesh_vertex_count = static_cast<uint32_t>(g.mesh_vertices.size() / 3);
      cg.friction = g.friction;
      const sdk::CollisionFilter filter = sdk::default_collision_filter(g.collision_group, s.hand_self_collision);
      cg.collision_category = filter.category;
      cg.collision_mask = filter.mask;
      geoms_.push_back(cg);
    }
    bodies_.push_back(c);
  }
  for (int d : s.hand_dofs) hand_dofs_.push_back(d);
  for (const auto& [a, b] : s.contact_excludes) {
    excludes_.push_back(a);
    excludes_.push_back(b);
  }
  scene_.struct_size = sizeof(dt_scene);
  scene_.struct_version = DT_SCENE_VERSION;
  scene_.timestep_s = s.timestep_s;
  scene_.substeps = s.substeps;
  copy3(s.gravity, scene_.gravity);
  scene_.hand_gravity = s.hand_gravity ? 1 : 0;
  scene_.hand_self_collision = s.hand_self_collision ? 1 : 0;
  scene_.body_count = static_cast<uint32_t>(bodies_.size());
  scene_.body_stride = sizeof(dt_body);
  scene_.bodies = bodies_.data();
  scene_.geom_count = static_cast<uint32_t>(geoms_.size());
  scene_.geom_stride = sizeof(dt_geom);
  scene_.geoms = geoms_.data();
  scene_.hand_dof_count = static_cast<uint32_t>(hand_dofs_.size());
  scene_.hand_dof_bodies = hand_dofs_.data();
  scene_.hand_initial_qpos = s.hand_initial_qpos.empty() ? nullptr : s.hand_initial_qpos.data();
  scene_.object_body = s.object_body;
  scene_.contact_exclude_count = static_cast<uint32_t>(s.contact_excludes.size());
  scene_.contact_excludes = excludes_.data();
}

}  // namespace dt
