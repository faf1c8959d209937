// The Bullet plugin's engine code (bullet_world.hpp).
#include "bullet_world.hpp"

namespace dt::bullet {

using dt::sdk::Error;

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

// A body's collider is one compound of its geoms: it filters as its first geom does (Bullet's
// group and mask).
std::pair<int, int> collision_filter(const dt_physics_model& m, std::size_t body) {
  const dt_body& b = m.bodies[body];
  const sdk::CollisionFilter f = b.geom_count ? sdk::collision_filter(m.geoms[b.geom_begin], m.self_collision)
                                              : sdk::default_collision_filter(DT_COLLISION_HAND, m.self_collision);
  return {static_cast<int>(f.category), static_cast<int>(f.mask)};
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
    const auto [group, mask] = collision_filter(m, i);
    w.world->addCollisionObject(collider.get(), group, mask);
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
      const auto [group, mask] = collision_filter(m, i);
      w.world->addRigidBody(w.object.get(), group, mask);
      w.shapes.push_back(std::move(shape));
    } else if (b.role == DT_BODY_STATIC) {
      std::unique_ptr<btCollisionShape> shape = make_shape(w, i);
      if (!shape) continue;
      auto o = std::make_unique<btCollisionObject>();
      o->setCollisionShape(shape.get());
      o->setWorldTransform(bt(m.rest[i] * m.principal[i]));
      o->setFriction(m.geoms[b.geom_begin].friction);
      set_user_index(*o, i);
      const auto [group, mask] = collision_filter(m, i);
      w.world->addCollisionObject(o.get(), group, mask);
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
}  // namespace dt::bullet
