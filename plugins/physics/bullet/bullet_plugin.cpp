// Bullet 3.24 physics plugin (double precision): the hand as one btMultiBody (Featherstone, reduced
// coordinates) with a fixed base, built from the neutral scene — Debian's Bullet has no URDF
// importer, and needs none: the host parsed the URDF. The object is a btRigidBody, the table a
// static collision object.
//
// PD: Bullet's joint motor gains are constraint ERP-style gains, not stiffness and damping, so
// the plugin computes torque = clamp(kp (q* - q) - kd qdot, +-effort) itself before every internal
// step. That is explicit, so each physics step is split into enough internal steps to keep the
// stiffest joint stable (kd h / M < 1, sqrt(kp / M) h < 0.5, M the joint's own inertia about its
// axis plus armature). Armature, which Bullet lacks, is added to the link's inertia about the
// joint axis. Contact caches (persistent manifolds, the solver's warm start) are cleared when a
// state is saved and when it is restored, so a restored world continues as the saved one does —
// to the last bit or two, not bit for bit (restoring recomputes the links' cached transforms by
// another path): no bitwise_restore capability.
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

namespace {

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

Vec3 v3(const double* a) { return Vec3(a[0], a[1], a[2]); }
Quat q4(const double* a) { return Quat(a[0], a[1], a[2], a[3]).normalized(); }
btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
btQuaternion bt(const Quat& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
btTransform bt(const Frame& f) { return btTransform(bt(f.q), bt(f.p)); }
Frame frame(const btTransform& t) {
  const btQuaternion r = t.getRotation();
  return {Vec3(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z()), Quat(r.w(), r.x(), r.y(), r.z()).normalized()};
}

Eigen::Matrix3d inertia_of(const dt_body& b) {
  Eigen::Matrix3d I;
  I << b.inertia[0], b.inertia[3], b.inertia[4], b.inertia[3], b.inertia[1], b.inertia[5], b.inertia[4], b.inertia[5],
      b.inertia[2];
  if (b.joint.type == DT_JOINT_REVOLUTE && b.joint.armature > 0) {
    const Vec3 a = v3(b.joint.axis).normalized();
    I += b.joint.armature * a * a.transpose();
  }
  return I;
}

}  // namespace

struct dt_physics_model {
  std::vector<dt_body> bodies;
  std::vector<std::string> names;
  std::vector<dt_geom> geoms;
  std::vector<std::vector<double>> meshes;  // per geom: convex hull points
  std::vector<Frame> rest;       // body frames at q = 0, world
  std::vector<Frame> principal;  // per body: its principal (COM) frame in the body frame
  std::vector<Vec3> principal_inertia;
  std::vector<int> link_of;      // scene body -> multibody link (-1: not a hand link)
  std::vector<int> body_of_link;
  std::vector<int> dof_link;     // hand DoF -> link
  std::vector<double> initial_qpos;
  Vec3 gravity = Vec3::Zero();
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

namespace {

using dt::sdk::Error;

int group_bit(int group) { return 1 << group; }
int mask_of(int group, bool self) {
  switch (group) {
    case DT_COLLISION_HAND: return group_bit(DT_COLLISION_OBJECT) | group_bit(DT_COLLISION_TABLE) | (self ? group_bit(DT_COLLISION_HAND) : 0);
    case DT_COLLISION_OBJECT: return group_bit(DT_COLLISION_HAND) | group_bit(DT_COLLISION_TABLE);
    default: return group_bit(DT_COLLISION_HAND) | group_bit(DT_COLLISION_OBJECT);
  }
}

std::unique_ptr<dt_physics_model> compile(const dt_scene& in) {
  const dt_scene s = dt::sdk::read_struct(&in);
  auto m = std::make_unique<dt_physics_model>();
  for (uint32_t i = 0; i < s.body_count; ++i) {
    m->bodies.push_back(dt::sdk::element<dt_body>(s.bodies, s.body_stride, i));
    m->names.emplace_back(m->bodies.back().name ? m->bodies.back().name : "");
    m->bodies.back().name = nullptr;
  }
  for (uint32_t i = 0; i < s.geom_count; ++i) {
    dt_geom g = dt::sdk::element<dt_geom>(s.geoms, s.geom_stride, i);
    std::vector<double> points;
    if (g.type == DT_GEOM_CONVEX_MESH && g.mesh_vertices)
      points.assign(g.mesh_vertices, g.mesh_vertices + 3 * g.mesh_vertex_count);
    g.mesh_vertices = nullptr;
    m->geoms.push_back(g);
    m->meshes.push_back(std::move(points));
  }
  m->gravity = v3(s.gravity);
  m->hand_gravity = s.hand_gravity != 0;
  m->self_collision = s.hand_self_collision != 0;
  m->dt = s.timestep_s;
  m->object_body = s.object_body;
  m->link_of.assign(m->bodies.size(), -1);
  double h_max = m->dt;
  for (std::size_t i = 0; i < m->bodies.size(); ++i) {
    const dt_body& b = m->bodies[i];
    if (b.parent >= static_cast<int>(i)) throw Error(DT_ERROR_INVALID_ARGUMENT, "bodies must come after their parents");
    if (b.role != DT_BODY_STATIC && !(b.mass > 0)) throw Error(DT_ERROR_INVALID_ARGUMENT, "moving body '" + m->names[i] + "' has no mass");
    const Frame local{v3(b.pos), q4(b.quat)};
    m->rest.push_back(b.parent < 0 ? local : m->rest[static_cast<std::size_t>(b.parent)] * local);
    // Bullet wants a diagonal inertia: the link frame is the body's principal frame at its COM.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia_of(b));
    Eigen::Matrix3d V = eig.eigenvectors();
    if (V.determinant() < 0) V.col(2) = -V.col(2);
    m->principal.push_back({v3(b.com), Quat(V).normalized()});
    m->principal_inertia.push_back(eig.eigenvalues().cwiseMax(1e-12));
    if (b.role == DT_BODY_HAND) {
      if (b.joint.type != DT_JOINT_REVOLUTE && b.joint.type != DT_JOINT_PRISMATIC)
        throw Error(DT_ERROR_UNSUPPORTED, "hand body '" + m->names[i] + "' needs a revolute or prismatic joint");
      if (b.parent >= 0 && m->link_of[static_cast<std::size_t>(b.parent)] < 0)
        throw Error(DT_ERROR_UNSUPPORTED, "hand body '" + m->names[i] + "' hangs from a body that is not part of the hand");
      m->link_of[i] = static_cast<int>(m->body_of_link.size());
      m->body_of_link.push_back(static_cast<int>(i));
      // The explicit PD's stability bound on the internal step, from the joint's own inertia.
      const Vec3 axis = v3(b.joint.axis).normalized();
      const Vec3 r = v3(b.com);
      const double M = b.joint.type == DT_JOINT_PRISMATIC
                           ? b.mass + b.joint.armature
                           : axis.dot(inertia_of(b) * axis) + b.mass * (r.squaredNorm() - std::pow(r.dot(axis), 2));
      const double kd = b.joint.kd + b.joint.damping;
      if (kd > 0) h_max = std::min(h_max, M / kd);
      if (b.joint.kp > 0) h_max = std::min(h_max, 0.5 * std::sqrt(M / b.joint.kp));
    }
  }
  m->internal_steps = std::max(1, static_cast<int>(std::ceil(m->dt / h_max - 1e-9)));
  for (uint32_t d = 0; d < s.hand_dof_count; ++d) {
    const int body = s.hand_dof_bodies[d];
    if (m->link_of[static_cast<std::size_t>(body)] < 0) throw Error(DT_ERROR_INVALID_ARGUMENT, "hand DoF on a non-hand body");
    m->dof_link.push_back(m->link_of[static_cast<std::size_t>(body)]);
    m->initial_qpos.push_back(s.hand_initial_qpos ? s.hand_initial_qpos[d] : 0.0);
  }
  m->state_size = static_cast<uint32_t>(1 + 2 * m->body_of_link.size() + kObjectState + m->dof_link.size());
  return m;
}

std::unique_ptr<btCollisionShape> make_shape(dt_physics_world& w, std::size_t body) {
  const dt_physics_model& m = *w.model;
  const dt_body& b = m.bodies[body];
  if (b.geom_count == 0) return nullptr;
  auto compound = std::make_unique<btCompoundShape>();
  const Frame to_principal = m.principal[body].inverse();
  for (uint32_t g = b.geom_begin; g < b.geom_begin + b.geom_count; ++g) {
    const dt_geom& gd = m.geoms[g];
    std::unique_ptr<btCollisionShape> child;
    switch (gd.type) {
      case DT_GEOM_SPHERE: child = std::make_unique<btSphereShape>(gd.size[0]); break;
      case DT_GEOM_BOX: child = std::make_unique<btBoxShape>(btVector3(gd.size[0], gd.size[1], gd.size[2])); break;
      case DT_GEOM_CAPSULE: child = std::make_unique<btCapsuleShapeZ>(gd.size[0], 2 * gd.size[1]); break;
      case DT_GEOM_CYLINDER: child = std::make_unique<btCylinderShapeZ>(btVector3(gd.size[0], gd.size[0], gd.size[1])); break;
      case DT_GEOM_CONVEX_MESH: {
        const std::vector<double>& pts = m.meshes[g];
        auto hull = std::make_unique<btConvexHullShape>();
        for (std::size_t k = 0; k + 2 < pts.size(); k += 3) hull->addPoint(btVector3(pts[k], pts[k + 1], pts[k + 2]), false);
        hull->recalcLocalAabb();
        child = std::move(hull);
        break;
      }
      case DT_GEOM_PLANE: child = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0); break;
      default: throw Error(DT_ERROR_UNSUPPORTED, "geom type " + std::to_string(gd.type));
    }
    child->setMargin(kMargin);
    compound->addChildShape(bt(to_principal * Frame{v3(gd.pos), q4(gd.quat)}), child.get());
    w.shapes.push_back(std::move(child));
  }
  return compound;
}

int collision_group(const dt_physics_model& m, std::size_t body) {
  const dt_body& b = m.bodies[body];
  return b.geom_count ? m.geoms[b.geom_begin].collision_group : DT_COLLISION_HAND;
}

void set_user_index(btCollisionObject& o, std::size_t body) { o.setUserIndex(static_cast<int>(body)); }

void build(dt_physics_world& w) {
  const dt_physics_model& m = *w.model;
  w.configuration = std::make_unique<btDefaultCollisionConfiguration>();
  w.dispatcher = std::make_unique<btCollisionDispatcher>(w.configuration.get());
  w.broadphase = std::make_unique<btDbvtBroadphase>();
  w.solver = std::make_unique<btMultiBodyConstraintSolver>();
  w.world = std::make_unique<btMultiBodyDynamicsWorld>(w.dispatcher.get(), w.broadphase.get(), w.solver.get(), w.configuration.get());
  w.world->setGravity(bt(m.gravity));
  w.world->getSolverInfo().m_numIterations = 50;

  const int links = static_cast<int>(m.body_of_link.size());
  w.hand = std::make_unique<btMultiBody>(links, 0.0, btVector3(0, 0, 0), true, false);
  w.hand->setBaseWorldTransform(btTransform::getIdentity());
  w.hand->setLinearDamping(0);
  w.hand->setAngularDamping(0);
  w.hand->setMaxCoordinateVelocity(1e4);
  w.hand->setMaxAppliedImpulse(1e6);
  w.hand->setHasSelfCollision(m.self_collision);
  w.hand->setUseGyroTerm(true);
  for (int l = 0; l < links; ++l) {
    const std::size_t i = static_cast<std::size_t>(m.body_of_link[static_cast<std::size_t>(l)]);
    const dt_body& b = m.bodies[i];
    const Frame P_this = m.rest[i] * m.principal[i];
    const Frame P_parent = b.parent < 0 ? Frame{} : m.rest[static_cast<std::size_t>(b.parent)] * m.principal[static_cast<std::size_t>(b.parent)];
    const int parent = b.parent < 0 ? -1 : m.link_of[static_cast<std::size_t>(b.parent)];
    const Vec3 pivot = m.rest[i].p;
    const btQuaternion rot = bt((P_this.q.conjugate() * P_parent.q).normalized());
    const btVector3 parent_to_pivot = bt(P_parent.q.conjugate() * (pivot - P_parent.p));
    const btVector3 pivot_to_com = bt(P_this.q.conjugate() * (P_this.p - pivot));
    const btVector3 axis = bt(P_this.q.conjugate() * (m.rest[i].q * v3(b.joint.axis).normalized()));
    const btVector3 inertia = bt(m.principal_inertia[i]);
    if (b.joint.type == DT_JOINT_REVOLUTE)
      w.hand->setupRevolute(l, b.mass, inertia, parent, rot, axis, parent_to_pivot, pivot_to_com, true);
    else
      w.hand->setupPrismatic(l, b.mass, inertia, parent, rot, axis, parent_to_pivot, pivot_to_com, true);
  }
  w.hand->finalizeMultiDof();
  w.world->addMultiBody(w.hand.get());
  for (int l = 0; l < links; ++l) {
    const std::size_t i = static_cast<std::size_t>(m.body_of_link[static_cast<std::size_t>(l)]);
    std::unique_ptr<btCollisionShape> shape = make_shape(w, i);
    if (!shape) continue;
    auto collider = std::make_unique<btMultiBodyLinkCollider>(w.hand.get(), l);
    collider->setCollisionShape(shape.get());
    collider->setFriction(m.geoms[m.bodies[i].geom_begin].friction);
    set_user_index(*collider, i);
    const int group = collision_group(m, i);
    w.world->addCollisionObject(collider.get(), group_bit(group), mask_of(group, m.self_collision));
    w.hand->getLink(l).m_collider = collider.get();
    w.shapes.push_back(std::move(shape));
    w.colliders.push_back(std::move(collider));
  }
  for (int l = 0; l < links; ++l) {
    const dt_joint& j = m.bodies[static_cast<std::size_t>(m.body_of_link[static_cast<std::size_t>(l)])].joint;
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(w.hand.get(), l, j.range[0], j.range[1]);
    w.world->addMultiBodyConstraint(limit.get());
    w.limits.push_back(std::move(limit));
  }
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const dt_body& b = m.bodies[i];
    if (b.role == DT_BODY_OBJECT) {
      std::unique_ptr<btCollisionShape> shape = make_shape(w, i);
      if (!shape) throw Error(DT_ERROR_INVALID_ARGUMENT, "the object has no geometry");
      w.object_motion = std::make_unique<btDefaultMotionState>(bt(m.rest[i] * m.principal[i]));
      btRigidBody::btRigidBodyConstructionInfo info(b.mass, w.object_motion.get(), shape.get(), bt(m.principal_inertia[i]));
      info.m_friction = m.geoms[b.geom_begin].friction;
      w.object = std::make_unique<btRigidBody>(info);
      w.object->setActivationState(DISABLE_DEACTIVATION);
      set_user_index(*w.object, i);
      w.world->addRigidBody(w.object.get(), group_bit(DT_COLLISION_OBJECT), mask_of(DT_COLLISION_OBJECT, false));
      w.shapes.push_back(std::move(shape));
    } else if (b.role == DT_BODY_STATIC) {
      std::unique_ptr<btCollisionShape> shape = make_shape(w, i);
      if (!shape) continue;
      auto o = std::make_unique<btCollisionObject>();
      o->setCollisionShape(shape.get());
      o->setWorldTransform(bt(m.rest[i] * m.principal[i]));
      o->setFriction(m.geoms[b.geom_begin].friction);
      set_user_index(*o, i);
      w.world->addCollisionObject(o.get(), group_bit(DT_COLLISION_TABLE), mask_of(DT_COLLISION_TABLE, false));
      w.statics.push_back(std::move(o));
      w.shapes.push_back(std::move(shape));
    }
  }
  w.targets = m.initial_qpos;
}

void clear_contact_caches(dt_physics_world& w) {
  for (int i = 0; i < w.dispatcher->getNumManifolds(); ++i) w.dispatcher->getManifoldByIndexInternal(i)->clearManifold();
}

void sync_transforms(dt_physics_world& w) {
  w.hand->forwardKinematics(w.scratch_q, w.scratch_v);
  w.hand->updateCollisionObjectWorldTransforms(w.scratch_q, w.scratch_v);
}

void reset(dt_physics_world& w, const double* q, const double* object_pose) {
  const dt_physics_model& m = *w.model;
  for (std::size_t d = 0; d < m.dof_link.size(); ++d) {
    w.hand->setJointPos(m.dof_link[d], q[d]);
    w.hand->setJointVel(m.dof_link[d], 0.0);
  }
  w.hand->clearForcesAndTorques();
  sync_transforms(w);
  if (w.object) {
    const std::size_t o = static_cast<std::size_t>(m.object_body);
    const Frame body = object_pose ? Frame{v3(object_pose), q4(object_pose + 3)} : m.rest[o];
    const btTransform t = bt(body * m.principal[o]);
    w.object->setWorldTransform(t);
    w.object_motion->setWorldTransform(t);
    w.object->setLinearVelocity(btVector3(0, 0, 0));
    w.object->setAngularVelocity(btVector3(0, 0, 0));
    w.object->clearForces();
  }
  w.targets.assign(q, q + m.dof_link.size());
  w.time = 0;
  clear_contact_caches(w);
}

void apply_controls(dt_physics_world& w) {
  const dt_physics_model& m = *w.model;
  for (std::size_t d = 0; d < m.dof_link.size(); ++d) {
    const int l = m.dof_link[d];
    const dt_joint& j = m.bodies[static_cast<std::size_t>(m.body_of_link[static_cast<std::size_t>(l)])].joint;
    const double q = w.hand->getJointPos(l), v = w.hand->getJointVel(l);
    double tau = j.kp * (std::clamp(w.targets[d], j.range[0], j.range[1]) - q) - j.kd * v;
    if (j.effort_limit > 0) tau = std::clamp(tau, -j.effort_limit, j.effort_limit);
    w.hand->addJointTorque(l, tau - j.damping * v);
  }
  if (!m.hand_gravity) {  // gravity compensation: the weight of every hand link, at its COM
    for (int l = 0; l < w.hand->getNumLinks(); ++l) w.hand->addLinkForce(l, -w.hand->getLinkMass(l) * bt(m.gravity));
  }
}

bool finite(const dt_physics_world& w) {
  for (int l = 0; l < w.hand->getNumLinks(); ++l)
    if (!std::isfinite(w.hand->getJointPos(l)) || std::abs(w.hand->getJointVel(l)) > 1e4) return false;
  if (w.object) {
    const btVector3 v = w.object->getLinearVelocity();
    if (!std::isfinite(v.x() + v.y() + v.z()) || v.length() > 1e4) return false;
  }
  return true;
}

Frame body_frame(const dt_physics_world& w, std::size_t i) {
  const dt_physics_model& m = *w.model;
  const int l = m.link_of[i];
  if (l >= 0) return frame(w.hand->getLink(l).m_cachedWorldTransform) * m.principal[i].inverse();
  if (static_cast<int>(i) == m.object_body && w.object) return frame(w.object->getWorldTransform()) * m.principal[i].inverse();
  return m.rest[i];
}

// --- vtable ------------------------------------------------------------------------------------
dt_status model_create(const dt_scene* scene, dt_physics_model** out) {
  return dt::sdk::guard([&] { *dt::sdk::require_ptr(out, "out") = compile(*dt::sdk::require_ptr(scene, "scene")).release(); });
}

void model_destroy(dt_physics_model* m) { delete m; }

dt_status world_create(dt_physics_model* model, dt_physics_world** out) {
  return dt::sdk::guard([&] {
    auto w = std::make_unique<dt_physics_world>();
    w->model = dt::sdk::require_ptr(model, "model");
    build(*w);
    reset(*w, model->initial_qpos.data(), nullptr);
    *dt::sdk::require_ptr(out, "out") = w.release();
  });
}

void world_destroy(dt_physics_world* w) { delete w; }

dt_status world_reset(dt_physics_world* w, const double* q, uint32_t n, const double* object_pose) {
  return dt::sdk::guard([&] {
    dt::sdk::require_ptr(w, "world");
    if (q && n != w->model->dof_link.size()) throw Error(DT_ERROR_INVALID_ARGUMENT, "wrong number of hand DoF values");
    reset(*w, q ? q : w->model->initial_qpos.data(), object_pose);
  });
}

dt_status set_targets(dt_physics_world* w, const double* targets, uint32_t n) {
  if (!w || !targets) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null world or targets");
  if (n != w->targets.size()) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "wrong number of targets");
  std::copy(targets, targets + n, w->targets.begin());
  return DT_OK;
}

dt_status step(dt_physics_world* w, uint32_t substeps) {
  if (!w) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null world");
  const dt_physics_model& m = *w->model;
  const double h = m.dt / m.internal_steps;
  for (uint32_t s = 0; s < substeps; ++s) {
    for (int k = 0; k < m.internal_steps; ++k) {
      apply_controls(*w);
      w->world->stepSimulation(h, 0, h);
    }
    w->time += m.dt;
  }
  if (!finite(*w)) {
    const std::string t = std::to_string(w->time);
    reset(*w, m.initial_qpos.data(), nullptr);
    return dt::sdk::fail(DT_ERROR_NUMERIC, ("simulation diverged at t=" + t + " s; the world was reset").c_str());
  }
  sync_transforms(*w);
  return DT_OK;
}

dt_status read_state(dt_physics_world* w, dt_state_view* view) {
  if (!w || !view) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null world or view");
  dt_state_view& v = *view;
  const dt_physics_model& m = *w->model;
  if ((v.hand_qpos || v.hand_qvel) && v.hand_dof_count != m.dof_link.size())
    return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "state view has the wrong hand DoF count");
  for (std::size_t d = 0; d < m.dof_link.size(); ++d) {
    if (v.hand_qpos) v.hand_qpos[d] = w->hand->getJointPos(m.dof_link[d]);
    if (v.hand_qvel) v.hand_qvel[d] = w->hand->getJointVel(m.dof_link[d]);
  }
  if (w->object) {
    const std::size_t o = static_cast<std::size_t>(m.object_body);
    const Frame f = body_frame(*w, o);
    if (v.object_pose) {
      const double pose[7] = {f.p.x(), f.p.y(), f.p.z(), f.q.w(), f.q.x(), f.q.y(), f.q.z()};
      std::copy(pose, pose + 7, v.object_pose);
    }
    if (v.object_velocity) {
      const btVector3 lin = w->object->getLinearVelocity(), ang = w->object->getAngularVelocity();
      const Vec3 omega(ang.x(), ang.y(), ang.z());
      const Vec3 com_offset = f.q * v3(m.bodies[o].com);
      const Vec3 origin = Vec3(lin.x(), lin.y(), lin.z()) - omega.cross(com_offset);
      const double vel[6] = {origin.x(), origin.y(), origin.z(), omega.x(), omega.y(), omega.z()};
      std::copy(vel, vel + 6, v.object_velocity);
    }
  }
  if (v.body_poses) {
    if (v.body_pose_count != m.bodies.size()) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "state view has the wrong body count");
    for (std::size_t i = 0; i < m.bodies.size(); ++i) {
      const Frame f = body_frame(*w, i);
      const double pose[7] = {f.p.x(), f.p.y(), f.p.z(), f.q.w(), f.q.x(), f.q.y(), f.q.z()};
      std::copy(pose, pose + 7, v.body_poses + 7 * i);
    }
  }
  if (v.contacts) {
    uint32_t count = 0;
    const double h = m.dt / m.internal_steps;
    for (int k = 0; k < w->dispatcher->getNumManifolds(); ++k) {
      const btPersistentManifold* mf = w->dispatcher->getManifoldByIndexInternal(k);
      int a = mf->getBody0()->getUserIndex(), b = mf->getBody1()->getUserIndex();
      if (a < 0 || b < 0) continue;
      double sign = -1;  // Bullet's normal on B points from B to A
      if (m.bodies[static_cast<std::size_t>(a)].role != DT_BODY_HAND) {
        std::swap(a, b);
        sign = 1;
      }
      if (m.bodies[static_cast<std::size_t>(a)].role != DT_BODY_HAND || m.bodies[static_cast<std::size_t>(b)].role != DT_BODY_OBJECT) continue;
      for (int p = 0; p < mf->getNumContacts(); ++p) {
        const btManifoldPoint& pt = mf->getContactPoint(p);
        if (pt.getDistance() > 0) continue;
        if (count < v.contact_capacity) {
          dt_contact out = dt::sdk::init_struct<dt_contact>(DT_CONTACT_VERSION);
          out.hand_body = a;
          out.other_body = b;
          const btVector3 pos = pt.getPositionWorldOnB(), n = pt.m_normalWorldOnB;
          const double position[3] = {pos.x(), pos.y(), pos.z()}, normal[3] = {n.x(), n.y(), n.z()};
          for (int i = 0; i < 3; ++i) {
            out.position[i] = position[i];
            out.normal[i] = sign * normal[i];
          }
          out.distance = pt.getDistance();
          out.normal_force = pt.getAppliedImpulse() / h;
          dt::sdk::write_contact(v, count, out);
        }
        ++count;
      }
    }
    v.contact_count = count;
  }
  v.time_s = w->time;
  return DT_OK;
}

// State: time, joint positions and velocities of every link, the object's COM frame and
// velocities (kObjectState), the PD targets.
dt_status state_size(const dt_physics_model* m, uint32_t* out) {
  if (!m || !out) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null model or out");
  *out = m->state_size;
  return DT_OK;
}

dt_status save_state(dt_physics_world* w, double* buf, uint32_t size) {
  if (!w || !buf || size != w->model->state_size) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "save_state: bad arguments");
  clear_contact_caches(*w);  // see the file comment: both the saved and the restored world go on alike
  double* p = buf;
  *p++ = w->time;
  for (int l = 0; l < w->hand->getNumLinks(); ++l) {
    *p++ = w->hand->getJointPos(l);
    *p++ = w->hand->getJointVel(l);
  }
  if (w->object) {
    const btTransform& t = w->object->getWorldTransform();
    const btVector3 lin = w->object->getLinearVelocity(), ang = w->object->getAngularVelocity();
    for (int k = 0; k < 3; ++k) *p++ = t.getOrigin()[k];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) *p++ = t.getBasis()[r][c];
    for (int k = 0; k < 3; ++k) *p++ = lin[k];
    for (int k = 0; k < 3; ++k) *p++ = ang[k];
  } else {
    p = std::fill_n(p, kObjectState, 0.0);
  }
  std::copy(w->targets.begin(), w->targets.end(), p);
  return DT_OK;
}

dt_status restore_state(dt_physics_world* w, const double* buf, uint32_t size) {
  if (!w || !buf || size != w->model->state_size) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "restore_state: bad arguments");
  const double* p = buf;
  w->time = *p++;
  for (int l = 0; l < w->hand->getNumLinks(); ++l) {
    w->hand->setJointPos(l, p[0]);
    w->hand->setJointVel(l, p[1]);
    p += 2;
  }
  w->hand->clearForcesAndTorques();
  sync_transforms(*w);
  if (w->object) {
    const btMatrix3x3 basis(p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11]);
    const btTransform t(basis, btVector3(p[0], p[1], p[2]));
    w->object->setWorldTransform(t);
    w->object->setInterpolationWorldTransform(t);
    w->object_motion->setWorldTransform(t);
    w->object->setLinearVelocity(btVector3(p[12], p[13], p[14]));
    w->object->setAngularVelocity(btVector3(p[15], p[16], p[17]));
    w->object->clearForces();
  }
  p += kObjectState;
  std::copy(p, p + w->targets.size(), w->targets.begin());
  clear_contact_caches(*w);
  return DT_OK;
}

const dt_physics_vtable kVtable = {sizeof(dt_physics_vtable), DT_PHYSICS_VTABLE_VERSION, dt::sdk::last_error,
                                   model_create, model_destroy, world_create, world_destroy, world_reset, set_targets,
                                   step, read_state, state_size, save_state, restore_state, nullptr};

const dt_plugin_descriptor kDescriptor = dt::sdk::descriptor(
    DT_KIND_PHYSICS, kName, "1.0.0", "Bullet 3.24 double (btMultiBody hand, PD computed by the plugin)",
    DT_PHYSICS_CAP_CONTACTS | DT_PHYSICS_CAP_SAVE_RESTORE | DT_PHYSICS_CAP_CONVEX_MESH |
        DT_PHYSICS_CAP_CONCURRENT_WORLDS,
    &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)
