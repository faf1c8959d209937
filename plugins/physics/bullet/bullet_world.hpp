// The Bullet plugin's engine code: the model and world, compiled from a dt_scene and stepped with
// Bullet's own calls. The C ABI (bullet_plugin.cpp) and the stepping benchmark's raw loop share
// it. Private to the plugin.
#pragma once

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <dextrack/dt_physics.h>
#include <dextrack/physics_sdk.hpp>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>


namespace dt::bullet {


constexpr const char* kName = "dextrack.physics.bullet";
constexpr double kMargin = 0.001;  // collision margin (Bullet's default 4 cm would swallow a finger)
// The object's saved state: origin, the full rotation matrix (a quaternion round trip would not
// give the same bits back), linear and angular velocity.
constexpr std::size_t kObjectState = 3 + 9 + 3 + 3;

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

struct Frame {
  Vec3 p = Vec3::Zero();
  Quat q = Quat::Identity();
  Frame operator*(const Frame& o) const { return {p + q * o.p, (q * o.q).normalized()}; }
  Frame inverse() const { return {-(q.conjugate() * p), q.conjugate()}; }
};

inline Vec3 v3(const double* a) { return Vec3(a[0], a[1], a[2]); }
inline Quat q4(const double* a) { return Quat(a[0], a[1], a[2], a[3]).normalized(); }
inline btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
inline btQuaternion bt(const Quat& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
inline btTransform bt(const Frame& f) { return btTransform(bt(f.q), bt(f.p)); }
inline Frame frame(const btTransform& t) {
  const btQuaternion r = t.getRotation();
  return {Vec3(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z()), Quat(r.w(), r.x(), r.y(), r.z()).normalized()};
}

inline Eigen::Matrix3d inertia_of(const dt_body& b) {
  Eigen::Matrix3d I;
  I << b.inertia[0], b.inertia[3], b.inertia[4], b.inertia[3], b.inertia[1], b.inertia[5], b.inertia[4], b.inertia[5],
      b.inertia[2];
  if (b.joint.type == DT_JOINT_REVOLUTE && b.joint.armature > 0) {
    const Vec3 a = v3(b.joint.axis).normalized();
    I += b.joint.armature * a * a.transpose();
  }
  return I;
}


}  // namespace dt::bullet


struct dt_physics_model {
  std::vector<dt_body> bodies;
  std::vector<std::string> names;
  std::vector<dt_geom> geoms;
  std::vector<std::vector<double>> meshes;  // per geom: convex hull points
  std::vector<dt::bullet::Frame> rest;       // body frames at q = 0, world
  std::vector<dt::bullet::Frame> principal;  // per body: its principal (COM) frame in the body frame
  std::vector<dt::bullet::Vec3> principal_inertia;
  std::vector<int> link_of;      // scene body -> multibody link (-1: not a hand link)
  std::vector<int> body_of_link;
  std::vector<int> dof_link;     // hand DoF -> link
  std::vector<double> initial_qpos;
  dt::bullet::Vec3 gravity = dt::bullet::Vec3::Zero();
  bool hand_gravity = false, self_collision = false;
  double dt = 0.01;
  int internal_steps = 1;
  int object_body = -1;
  uint32_t state_size = 0;
};

struct dt_physics_world {
  const dt_physics_model* model = nullptr;
  std::unique_ptr<btDefaultCollisionConfiguration> configuration;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> hand;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::unique_ptr<btDefaultMotionState> object_motion;
  std::unique_ptr<btRigidBody> object;
  std::vector<std::unique_ptr<btCollisionObject>> statics;  // the table, the floor: one object per static body
  std::vector<double> targets;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  double time = 0;

  ~dt_physics_world() {
    if (!world) return;
    for (auto& l : limits) world->removeMultiBodyConstraint(l.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    if (object) world->removeRigidBody(object.get());
    for (auto& o : statics) world->removeCollisionObject(o.get());
    if (hand) world->removeMultiBody(hand.get());
  }
};


namespace dt::bullet {

std::unique_ptr<dt_physics_model> compile(const dt_scene& in);
void build(dt_physics_world& w);  // the Bullet world, the hand's multibody, the object and the statics
void clear_contact_caches(dt_physics_world& w);
void sync_transforms(dt_physics_world& w);
void reset(dt_physics_world& w, const double* q, const double* object_pose);
void apply_controls(dt_physics_world& w);  // the PD torques, before every internal step
bool finite(const dt_physics_world& w);
Frame body_frame(const dt_physics_world& w, std::size_t i);

}  // namespace dt::bullet
