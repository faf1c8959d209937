#include "core/scene/scene_builder.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/object_model.hpp"

namespace dt {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The five bodies between the world and the palm that carry the first five wrist joints. Light
// (DexTrack's URDF uses 0.1 kg dummy links; engines need a positive mass on moving bodies).
constexpr double kWristLinkMass = 0.01;
constexpr double kWristLinkInertia = 1e-6;
constexpr double kHandFriction = 1.0;
constexpr double kTableHalfThickness = 0.025;

const char* const kWristNames[6] = {"wrist_tx", "wrist_ty", "wrist_tz", "wrist_rx", "wrist_ry", "wrist_rz"};

Pose to_pose(const urdf::Pose& p) {
  double qx, qy, qz, qw;
  p.rotation.getQuaternion(qx, qy, qz, qw);
  return {Eigen::Vector3d(p.position.x, p.position.y, p.position.z), Eigen::Quaterniond(qw, qx, qy, qz).normalized()};
}

// Adds a mass with its inertia (about its own com, body axes) into a body, by the parallel axis rule.
void add_mass(Body& b, double m, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia) {
  if (m <= 0) return;
  auto about = [](double mass, const Eigen::Vector3d& d) {
    return mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  const double total = b.mass + m;
  const Eigen::Vector3d c = (b.mass * b.com + m * com) / total;
  b.inertia = b.inertia + about(b.mass, b.com - c) + inertia + about(m, com - c);
  b.com = c;
  b.mass = total;
}

void apply(JointGains& g, const GainsOverride& o) {
  if (o.kp) g.kp = *o.kp;
  if (o.kd) g.kd = *o.kd;
  if (o.effort_limit) g.effort_limit = *o.effort_limit;
  if (o.damping) g.damping = *o.damping;
  if (o.armature) g.armature = *o.armature;
}

void set_gains(Joint& j, const JointGains& g) {
  j.kp = g.kp;
  j.kd = g.kd;
  j.effort_limit = g.effort_limit;
  j.velocity_limit = g.velocity_limit;
  j.damping = g.damping;
  j.armature = g.armature;
  j.frictionloss = g.frictionloss;
}

class HandBuilder {
 public:
  HandBuilder(const HandDescription& hand, Scene& scene) : hand_(hand), scene_(scene) {}

  void build() {
    urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(hand_.urdf_xml);
    if (!model) throw InputError(hand_.plugin_name + ": the hand's URDF does not parse");
    urdf::LinkConstSharedPtr root = model->getRoot();
    if (!root || root->name != hand_.palm_link)
      throw InputError(hand_.plugin_name + ": the URDF's root link is '" + (root ? root->name : "") +
                       "', the hand says its palm is '" + hand_.palm_link + "'");
    const int palm = add_wrist();
    add_link(*root, palm, Pose{});
    for (std::size_t i = 0; i < hand_.finger_joints.size(); ++i)
      if (finger_bodies_[i] < 0)
        throw InputError(hand_.plugin_name + ": finger joint '" + hand_.finger_joints[i] +
                         "' is not a movable joint of the URDF");
    for (int b : finger_bodies_) scene_.hand_dofs.push_back(b);
  }

 private:
  // world -> tx -> ty -> tz -> rx -> ry -> palm (rz): DexTrack's floating base.
  int add_wrist() {
    int parent = -1;
    for (int k = 0; k < 6; ++k) {
      Body b;
      b.name = k < 5 ? kWristNames[k] : hand_.palm_link;
      b.parent = parent;
      b.role = DT_BODY_HAND;
      b.joint.type = k < 3 ? DT_JOINT_PRISMATIC : DT_JOINT_REVOLUTE;
      b.joint.dof_index = k;
      b.joint.axis = Eigen::Vector3d::Unit(k % 3);
      const double* range = k < 3 ? hand_.wrist_translation_range : hand_.wrist_rotation_range;
      b.joint.lower = range[0];
      b.joint.upper = range[1];
      set_gains(b.joint, k < 3 ? hand_.wrist_translation : hand_.wrist_rotation);
      if (k < 5) add_mass(b, kWristLinkMass, Eigen::Vector3d::Zero(), kWristLinkInertia * Eigen::Matrix3d::Identity());
      scene_.bodies.push_back(b);
      parent = static_cast<int>(scene_.bodies.size()) - 1;
      scene_.hand_dofs.push_back(parent);
    }
    finger_bodies_.assign(hand_.finger_joints.size(), -1);
    return parent;
  }

  void add_link(const urdf::Link& link, int body, const Pose& in_body) {
    scene_.links[link.name] = {body, in_body};
    Body& b = scene_.bodies[static_cast<std::size_t>(body)];
    if (link.inertial) {
      const urdf::Inertial& in = *link.inertial;
      const Pose frame = in_body * to_pose(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d R = frame.rotation.toRotationMatrix();
      add_mass(b, in.mass, frame.position, R * I * R.transpose());
    }
    for (const auto& c : link.collision_array) add_collision(b, *c, in_body, link.name);

    for (const auto& joint : link.child_joints) {
      const urdf::LinkConstSharedPtr child = find_child(link, joint->child_link_name);
      const Pose origin = in_body * to_pose(joint->parent_to_joint_origin_transform);
      if (joint->type == urdf::Joint::FIXED) {
        add_link(*child, body, origin);
        continue;
      }
      add_link(*child, add_joint_body(*joint, body, origin), Pose{});
    }
  }

  urdf::LinkConstSharedPtr find_child(const urdf::Link& link, const std::string& name) const {
    for (const auto& c : link.child_links)
      if (c->name == name) return c;
    throw InputError(hand_.plugin_name + ": URDF link '" + name + "' not found");
  }

  int add_joint_body(const urdf::Joint& joint, int parent, const Pose& origin) {
    const auto it = std::find(hand_.finger_joints.begin(), hand_.finger_joints.end(), joint.name);
    if (it == hand_.finger_joints.end())
      throw InputError(hand_.plugin_name + ": URDF joint '" + joint.name + "' is movable but not in the hand's DoF order");
    const auto finger = static_cast<std::size_t>(it - hand_.finger_joints.begin());
    Body b;
    b.name = joint.child_link_name;
    b.parent = parent;
    b.role = DT_BODY_HAND;
    b.pose = origin;
    b.joint.dof_index = static_cast<int>(6 + finger);
    b.joint.axis = Eigen::Vector3d(joint.axis.x, joint.axis.y, joint.axis.z).normalized();
    switch (joint.type) {
      case urdf::Joint::REVOLUTE: b.joint.type = DT_JOINT_REVOLUTE; break;
      case urdf::Joint::PRISMATIC: b.joint.type = DT_JOINT_PRISMATIC; break;
      case urdf::Joint::CONTINUOUS: b.joint.type = DT_JOINT_REVOLUTE; break;
      default: throw InputError(hand_.plugin_name + ": URDF joint '" + joint.name + "' has an unsupported type");
    }
    if (joint.type == urdf::Joint::CONTINUOUS || !joint.limits) {
      b.joint.lower = -kPi;
      b.joint.upper = kPi;
    } else {
      b.joint.lower = joint.limits->lower;
      b.joint.upper = joint.limits->upper;
    }
    if (!(b.joint.lower < b.joint.upper))
      throw InputError(hand_.plugin_name + ": URDF joint '" + joint.name + "' has an empty range");
    set_gains(b.joint, hand_.finger_gains.at(finger));
    scene_.bodies.push_back(b);
    finger_bodies_[finger] = static_cast<int>(scene_.bodies.size()) - 1;
    return finger_bodies_[finger];
  }

  void add_collision(Body& b, const urdf::Collision& c, const Pose& in_body, const std::string& link) {
    Geom g;
    g.collision_group = DT_COLLISION_HAND;
    g.friction = kHandFriction;
    g.pose = in_body * to_pose(c.origin);
    if (!c.geometry) return;
    switch (c.geometry->type) {
      case urdf::Geometry::SPHERE:
        g.type = DT_GEOM_SPHERE;
        g.size[0] = static_cast<const urdf::Sphere&>(*c.geometry).radius;
        break;
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(*c.geometry);
        g.type = DT_GEOM_BOX;
        g.size = 0.5 * Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        // URDF has no capsule; ours are cylinders in a collision named "capsule" (caps added here).
        const auto& cyl = static_cast<const urdf::Cylinder&>(*c.geometry);
        g.type = c.name == "capsule" ? DT_GEOM_CAPSULE : DT_GEOM_CYLINDER;
        g.size = Eigen::Vector3d(cyl.radius, 0.5 * cyl.length, 0.0);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& mesh = static_cast<const urdf::Mesh&>(*c.geometry);
        if (mesh.filename.rfind("package://", 0) == 0)
          throw InputError(hand_.plugin_name + ": link '" + link + "': package:// mesh paths are not supported");
        const TriangleMesh m = load_obj(mesh.filename, mesh.scale.x);
        g.type = DT_GEOM_CONVEX_MESH;
        for (const Eigen::Vector3d& v : m.vertices) g.mesh_vertices.insert(g.mesh_vertices.end(), {v.x(), v.y(), v.z()});
        break;
      }
    }
    b.geoms.push_back(std::move(g));
  }

  const HandDescription& hand_;
  Scene& scene_;
  std::vector<int> finger_bodies_;
};

void add_object(Scene& scene, const ObjectModel& o, const Pose& pose) {
  Body b;
  b.name = "object";
  b.role = DT_BODY_OBJECT;
  b.joint.type = DT_JOINT_FREE;
  b.pose = pose;
  o.mass_properties(b.mass, b.com, b.inertia);
  if (!o.mesh_vertices.empty()) {
    Geom g;
    g.type = DT_GEOM_CONVEX_MESH;
    g.collision_group = DT_COLLISION_OBJECT;
    g.friction = o.friction;
    g.mesh_vertices = o.mesh_vertices;
    b.geoms.push_back(std::move(g));
  }
  for (const ObjectPart& p : o.parts) {
    Geom g;
    g.type = p.type;
    g.collision_group = DT_COLLISION_OBJECT;
    g.friction = o.friction;
    g.size = p.size;
    g.pose = p.pose;
    b.geoms.push_back(std::move(g));
  }
  scene.bodies.push_back(std::move(b));
  scene.object_body = static_cast<int>(scene.bodies.size()) - 1;
}

void add_table(Scene& scene, const TableConfig& t) {
  Body b;
  b.name = "table";
  b.role = DT_BODY_STATIC;
  b.pose.position = Eigen::Vector3d(0, 0, t.height - kTableHalfThickness);
  Geom g;
  g.type = DT_GEOM_BOX;
  g.collision_group = DT_COLLISION_TABLE;
  g.size = Eigen::Vector3d(t.half_extent[0], t.half_extent[1], kTableHalfThickness);
  g.friction = t.friction;
  b.geoms.push_back(std::move(g));
  scene.bodies.push_back(std::move(b));
}

constexpr double kFloorHalfExtent = 20.0, kFloorHalfThickness = 0.05;  // m

// The ground under the table: a dropped object lands on it instead of falling forever.
void add_floor(Scene& scene, const TableConfig& t) {
  Body b;
  b.name = "floor";
  b.role = DT_BODY_STATIC;
  // A wide slab rather than an infinite plane: engines treat a finite box alike (Bullet's
  // infinite plane reorders its contact pairs and changes how a held object settles).
  b.pose.position = Eigen::Vector3d(0, 0, t.height - t.floor_depth - kFloorHalfThickness);
  Geom g;
  g.type = DT_GEOM_BOX;
  g.size = Eigen::Vector3d(kFloorHalfExtent, kFloorHalfExtent, kFloorHalfThickness);
  g.collision_group = DT_COLLISION_TABLE;
  g.friction = t.friction;
  b.geoms.push_back(std::move(g));
  scene.bodies.push_back(std::move(b));
}

}  // namespace

HandDescription with_overrides(HandDescription hand, const HandConfig& config) {
  for (JointGains& g : hand.finger_gains) apply(g, config.finger_gains);
  apply(hand.wrist_translation, config.wrist_translation_gains);
  apply(hand.wrist_rotation, config.wrist_rotation_gains);
  return hand;
}

std::vector<std::string> dof_names(const HandDescription& hand) {
  std::vector<std::string> out(kWristNames, kWristNames + 6);
  out.insert(out.end(), hand.finger_joints.begin(), hand.finger_joints.end());
  return out;
}

Scene build_scene(const HandDescription& hand, const SceneConfig& config) {
  const ObjectConfig& o = config.object;
  const Pose pose{Eigen::Vector3d(o.position[0], o.position[1], o.position[2]),
                  Eigen::Quaterniond(o.orientation[0], o.orientation[1], o.orientation[2], o.orientation[3]).normalized()};
  return build_scene(hand, config, object_from_config(o), pose);
}

Scene build_scene(const HandDescription& hand, const SceneConfig& config, const ObjectModel& object,
                  const Pose& object_pose) {
  Scene scene;
  scene.timestep_s = config.timestep_s;
  scene.substeps = config.substeps;
  scene.gravity = Eigen::Vector3d(config.gravity[0], config.gravity[1], config.gravity[2]);
  scene.hand_gravity = config.hand_gravity;
  scene.hand_self_collision = config.hand_self_collision;
  HandBuilder(hand, scene).build();

  for (const auto& [a, b] : hand.contact_excludes) {
    const int ba = scene.link(a).body, bb = scene.link(b).body;
    if (ba != bb) scene.contact_excludes.emplace_back(ba, bb);
  }

  // Initial configuration: the config's wrist and fingers, clamped into the joint ranges.
  const std::size_t fingers = hand.finger_joints.size();
  if (!config.hand.fingers.empty() && config.hand.fingers.size() != fingers)
    throw ConfigError("scene.hand.fingers: expected " + std::to_string(fingers) + " values for " + hand.plugin_name +
                      ", got " + std::to_string(config.hand.fingers.size()));
  scene.hand_initial_qpos.assign(config.hand.wrist.begin(), config.hand.wrist.end());
  for (std::size_t i = 0; i < fingers; ++i)
    scene.hand_initial_qpos.push_back(config.hand.fingers.empty() ? 0.0 : config.hand.fingers[i]);
  for (std::size_t d = 0; d < scene.hand_dofs.size(); ++d) {
    const Joint& j = scene.bodies[static_cast<std::size_t>(scene.hand_dofs[d])].joint;
    scene.hand_initial_qpos[d] = std::clamp(scene.hand_initial_qpos[d], j.lower, j.upper);
  }

  if (!object.none()) add_object(scene, object, object_pose);  // a hand-only capture's scene: no object body
  if (config.table.enabled) add_table(scene, config.table);
  if (config.table.floor_depth > 0) add_floor(scene, config.table);
  return scene;
}

}  // namespace dt
