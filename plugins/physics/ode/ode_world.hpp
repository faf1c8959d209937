// The ODE plugin's engine code: the model and world, compiled from a dt_scene and stepped with
// ODE's own calls. The C ABI (ode_plugin.cpp) and the stepping benchmark's raw loop share it.
// Private to the plugin.
#pragma once

#include <ode/ode.h>

#include <dextrack/dt_physics.h>
#include <dextrack/physics_sdk.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>


namespace dt::ode {


constexpr const char* kName = "dextrack.physics.ode";
constexpr int kMaxContactsPerPair = 8;
constexpr int kMaxContacts = 512;

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

struct Frame {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();
  Frame operator*(const Frame& o) const { return {p + q * o.p, (q * o.q).normalized()}; }
};

inline Vec3 v3(const double* a) { return Vec3(a[0], a[1], a[2]); }
inline Quat q4(const double* a) { return Quat(a[0], a[1], a[2], a[3]).normalized(); }

inline void ensure_thread() {
  // ODE keeps per-thread collision data; every thread that steps a world needs its own.
  thread_local bool ready = false;
  if (!ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    ready = true;
  }
}


}  // namespace dt::ode


struct dt_physics_model {
  std::vector<dt_body> bodies;
  std::vector<std::string> names;
  std::vector<dt_geom> geoms;
  std::vector<int> dof_body;           // per hand DoF
  std::vector<double> initial_qpos;    // per hand DoF
  std::vector<dt::ode::Frame> rest;             // body frames in the world at q = 0
  dt::ode::Vec3 gravity = dt::ode::Vec3::Zero();
  bool hand_gravity = false, self_collision = false;
  double dt = 0.01;
  int object_body = -1;
  std::vector<std::pair<int, int>> excludes;
  uint32_t state_size = 0;
};

namespace dt::ode {
struct Contact {
  int hand_body, other_body;
  double position[3], normal[3], depth;
  int joint;  // index into feedback
};
}  // namespace dt::ode

struct dt_physics_world {
  const dt_physics_model* model = nullptr;
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contact_group = nullptr;
  dThreadingImplementationID threading = nullptr;
  std::vector<dBodyID> bodies;  // per scene body (null for static)
  std::vector<dJointID> joints;  // per hand DoF
  std::vector<dGeomID> geoms;
  std::vector<double> targets;
  std::array<dJointFeedback, dt::ode::kMaxContacts> feedback{};
  std::array<dt::ode::Contact, dt::ode::kMaxContacts> contacts{};
  std::array<dContactGeom, dt::ode::kMaxContactsPerPair> scratch{};
  int contact_count = 0;
  double time = 0;
};


namespace dt::ode {

std::unique_ptr<dt_physics_model> compile(const dt_scene& in);
void place(dt_physics_world& w, const double* q, const double* object_pose);  // hand at q, the object at its pose
void build(dt_physics_world& w);    // the ODE world, space, bodies, joints and geoms of w.model
void destroy(dt_physics_world& w);  // what build made
double joint_position(const dt_physics_world& w, std::size_t d);
double joint_velocity(const dt_physics_world& w, std::size_t d);
void near_callback(void* data, dGeomID a, dGeomID b);  // dSpaceCollide's: contacts into the world's group
void apply_pd(dt_physics_world& w);
bool finite_state(const dt_physics_world& w);
Frame body_frame(const dt_physics_world& w, std::size_t i);

}  // namespace dt::ode
