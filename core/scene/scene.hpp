// The engine-neutral scene in C++ form (built by scene_builder), and its C view (dt_scene) that
// crosses the ABI. Scene is plain data: engines compile it, kinematics walks it.
#pragma once

#include <dextrack/dt_scene.h>

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/common/pose.hpp"

namespace dt {

struct Geom {
  int type = DT_GEOM_BOX;
  int collision_group = DT_COLLISION_HAND;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // see DT_GEOM_* for the meaning
  Pose pose;                                         // in the body frame
  std::vector<double> mesh_vertices;                 // CONVEX_MESH: N x 3
  double friction = 1.0;
};

struct Joint {
  int type = DT_JOINT_FIXED;
  int dof_index = -1;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0.0, upper = 0.0;
  double kp = 0.0, kd = 0.0, effort_limit = 0.0, velocity_limit = 0.0;
  double damping = 0.0, armature = 0.0, frictionloss = 0.0;
};

struct Body {
  std::string name;
  int parent = -1;
  int role = DT_BODY_HAND;
  Pose pose;  // in the parent frame at q = 0
  Joint joint;
  double mass = 0.0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about com, body axes
  std::vector<Geom> geoms;
};

// Where a URDF link ended up: links joined by fixed joints share their parent's body.
struct LinkFrame {
  int body = -1;
  Pose in_body;
};

struct Scene {
  double timestep_s = 1.0 / 120.0;
  unsigned substeps = 2;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  bool hand_gravity = false;
  bool hand_self_collision = false;
  std::vector<Body> bodies;           // parents before children
  std::vector<int> hand_dofs;         // body index of each hand DoF's joint
  std::vector<double> hand_initial_qpos;
  int object_body = -1;
  std::vector<std::pair<int, int>> contact_excludes;
  std::map<std::string, LinkFrame> links;  // hand links by URDF name

  int body_index(const std::string& name) const;  // -1 if absent
  const LinkFrame& link(const std::string& name) const;  // throws InputError if absent
  std::size_t dof_count() const { return hand_dofs.size(); }
  std::vector<double> dof_lower() const;  // joint limits of the hand DoF, in DoF order
  std::vector<double> dof_upper() const;
};

// Owns the C arrays a dt_scene points into. Keep it alive while a plugin reads the scene.
class SceneView {
 public:
  explicit SceneView(const Scene& scene);
  SceneView(const SceneView&) = delete;
  SceneView& operator=(const SceneView&) = delete;
  const dt_scene* get() const { return &scene_; }

 private:
  std::vector<dt_body> bodies_;
  std::vector<dt_geom> geoms_;
  std::vector<int32_t> hand_dofs_;
  std::vector<int32_t> excludes_;
  dt_scene scene_{};
};

}  // namespace dt
