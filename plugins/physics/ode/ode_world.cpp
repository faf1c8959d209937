// The ODE plugin's engine code (ode_world.hpp).
#include "ode_world.hpp"

namespace dt::ode {

using dt::sdk::Error;

// Inertia of a body about its centre of mass, in body axes, with the armature about the joint axis.
Eigen::Matrix3d body_inertia(const dt_body& b) {
  Eigen::Matrix3d I;
  I << b.inertia[0], b.inertia[3], b.inertia[4], b.inertia[3], b.inertia[1], b.inertia[5], b.inertia[4], b.inertia[5],
      b.inertia[2];
  if (b.joint.type == DT_JOINT_REVOLUTE && b.joint.armature > 0) {
    const Vec3 a = v3(b.joint.axis).normalized();
    I += b.joint.armature * a * a.transpose();
  }
  return I;
}

std::unique_ptr<dt_physics_model> compile(const dt_scene& in) {
  const dt_scene s = dt::sdk::read_struct(&in);
  auto m = std::make_unique<dt_physics_model>();
  for (uint32_t i = 0; i < s.body_count; ++i) {
    m->bodies.push_back(dt::sdk::element<dt_body>(s.bodies, s.body_stride, i));
    m->names.emplace_back(m->bodies.back().name ? m->bodies.back().name : "");
  }
  for (uint32_t i = 0; i < s.geom_count; ++i) {
    dt_geom g = dt::sdk::element<dt_geom>(s.geoms, s.geom_stride, i);
    if (g.type == DT_GEOM_CONVEX_MESH)
      throw Error(DT_ERROR_UNSUPPORTED, "convex meshes are not supported by the ODE plugin (capability convex_mesh)");
    g.mesh_vertices = nullptr;
    m->geoms.push_back(g);
  }
  for (auto& b : m->bodies) b.name = nullptr;  // the host's strings do not outlive this call
  for (std::size_t i = 0; i < m->bodies.size(); ++i) {
    const dt_body& b = m->bodies[i];
    if (b.parent >= static_cast<int>(i)) throw Error(DT_ERROR_INVALID_ARGUMENT, "bodies must come after their parents");
    if (b.role != DT_BODY_STATIC && !(b.mass > 0)) throw Error(DT_ERROR_INVALID_ARGUMENT, "moving body '" + m->names[i] + "' has no mass");
    if (b.role == DT_BODY_HAND && b.joint.type == DT_JOINT_FIXED)
      throw Error(DT_ERROR_UNSUPPORTED, "hand body '" + m->names[i] + "' has a fixed joint (merge it into its parent)");
    const Frame local{v3(b.pos), q4(b.quat)};
    m->rest.push_back(b.parent < 0 ? local : m->rest[static_cast<std::size_t>(b.parent)] * local);
  }
  m->gravity = v3(s.gravity);
  m->hand_gravity = s.hand_gravity != 0;
  m->self_collision = s.hand_self_collision != 0;
  m->dt = s.timestep_s;
  m->object_body = s.object_body;
  for (uint32_t d = 0; d < s.hand_dof_count; ++d) {
    m->dof_body.push_back(s.hand_dof_bodies[d]);
    m->initial_qpos.push_back(s.hand_initial_qpos ? s.hand_initial_qpos[d] : 0.0);
  }
  for (uint32_t e = 0; e < s.contact_exclude_count; ++e)
    m->excludes.emplace_back(s.contact_excludes[2 * e], s.contact_excludes[2 * e + 1]);
  m->state_size = static_cast<uint32_t>(1 + 13 * m->bodies.size() + m->dof_body.size());
  return m;
}

// Places every body for hand configuration q (and the object at its pose), at rest.
void place(dt_physics_world& w, const double* q, const double* object_pose) {
  const dt_physics_model& m = *w.model;
  std::vector<Frame> frames(m.bodies.size());
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const dt_body& b = m.bodies[i];
    Frame local{v3(b.pos), q4(b.quat)};
    if (b.joint.dof_index >= 0) {
      const double v = q[b.joint.dof_index];
      if (b.joint.type == DT_JOINT_REVOLUTE) local.q = (local.q * Quat(Eigen::AngleAxisd(v, v3(b.joint.axis).normalized()))).normalized();
      if (b.joint.type == DT_JOINT_PRISMATIC) local.p += local.q * (v * v3(b.joint.axis).normalized());
    }
    if (static_cast<int>(i) == m.object_body && object_pose) local = {v3(object_pose), q4(object_pose + 3)};
    frames[i] = b.parent < 0 ? local : frames[static_cast<std::size_t>(b.parent)] * local;
    dBodyID body = w.bodies[i];
    if (!body) continue;
    const Vec3 com = frames[i].p + frames[i].q * v3(b.com);
    dBodySetPosition(body, com.x(), com.y(), com.z());
    const dQuaternion oq = {frames[i].q.w(), frames[i].q.x(), frames[i].q.y(), frames[i].q.z()};
    dBodySetQuaternion(body, oq);
    dBodySetLinearVel(body, 0, 0, 0);
    dBodySetAngularVel(body, 0, 0, 0);
  }
}

void build(dt_physics_world& w) {
  const dt_physics_model& m = *w.model;
  w.world = dWorldCreate();
  w.space = dHashSpaceCreate(nullptr);
  w.contact_group = dJointGroupCreate(0);
  w.threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(w.world, dThreadingImplementationGetFunctions(w.threading), w.threading);
  dWorldSetGravity(w.world, m.gravity.x(), m.gravity.y(), m.gravity.z());
  dWorldSetERP(w.world, 0.2);
  dWorldSetCFM(w.world, 1e-9);
  w.bodies.assign(m.bodies.size(), nullptr);
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const dt_body& b = m.bodies[i];
    if (b.role != DT_BODY_STATIC) {
      dBodyID body = dBodyCreate(w.world);
      const Eigen::Matrix3d I = body_inertia(b);
      dMass mass;
      dMassSetParameters(&mass, b.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
      dBodySetMass(body, &mass);
      if (b.role == DT_BODY_HAND && !m.hand_gravity) dBodySetGravityMode(body, 0);
      dBodySetData(body, reinterpret_cast<void*>(static_cast<intptr_t>(i)));
      w.bodies[i] = body;
    }
    for (uint32_t g = b.geom_begin; g < b.geom_begin + b.geom_count; ++g) {
      const dt_geom& gd = m.geoms[g];
      dGeomID geom = nullptr;
      switch (gd.type) {
        case DT_GEOM_SPHERE: geom = dCreateSphere(w.space, gd.size[0]); break;
        case DT_GEOM_BOX: geom = dCreateBox(w.space, 2 * gd.size[0], 2 * gd.size[1], 2 * gd.size[2]); break;
        case DT_GEOM_CAPSULE: geom = dCreateCapsule(w.space, gd.size[0], 2 * gd.size[1]); break;
        case DT_GEOM_CYLINDER: geom = dCreateCylinder(w.space, gd.size[0], 2 * gd.size[1]); break;
        case DT_GEOM_PLANE: {
          const Frame f = m.rest[i] * Frame{v3(gd.pos), q4(gd.quat)};
          const Vec3 n = f.q * Vec3::UnitZ();
          geom = dCreatePlane(w.space, n.x(), n.y(), n.z(), n.dot(f.p));
          break;
        }
        default: throw Error(DT_ERROR_UNSUPPORTED, "geom type " + std::to_string(gd.type));
      }
      const sdk::CollisionFilter filter = sdk::collision_filter(gd, m.self_collision);
      dGeomSetCategoryBits(geom, filter.category);
      dGeomSetCollideBits(geom, filter.mask);
      dGeomSetData(geom, const_cast<dt_geom*>(&gd));
      if (gd.type != DT_GEOM_PLANE) {
        const dQuaternion gq = {gd.quat[0], gd.quat[1], gd.quat[2], gd.quat[3]};
        if (w.bodies[i]) {
          dGeomSetBody(geom, w.bodies[i]);
          const Vec3 offset = v3(gd.pos) - v3(b.com);  // ODE bodies sit at their centre of mass
          dGeomSetOffsetPosition(geom, offset.x(), offset.y(), offset.z());
          dGeomSetOffsetQuaternion(geom, gq);
        } else {
          const Frame f = m.rest[i] * Frame{v3(gd.pos), q4(gd.quat)};
          dGeomSetPosition(geom, f.p.x(), f.p.y(), f.p.z());
          const dQuaternion wq = {f.q.w(), f.q.x(), f.q.y(), f.q.z()};
          dGeomSetQuaternion(geom, wq);
        }
      }
      w.geoms.push_back(geom);
    }
  }
  // Joints are created at q = 0, so ODE measures their angles from the scene's rest frames.
  std::vector<double> zero(m.dof_body.size(), 0.0);
  place(w, zero.data(), nullptr);
  for (int bi : m.dof_body) {
    const dt_body& b = m.bodies[static_cast<std::size_t>(bi)];
    const Frame& f = m.rest[static_cast<std::size_t>(bi)];
    const Vec3 axis = f.q * v3(b.joint.axis).normalized();
    dBodyID parent = b.parent >= 0 ? w.bodies[static_cast<std::size_t>(b.parent)] : nullptr;
    dJointID j = nullptr;
    if (b.joint.type == DT_JOINT_REVOLUTE) {
      j = dJointCreateHinge(w.world, nullptr);
      dJointAttach(j, w.bodies[static_cast<std::size_t>(bi)], parent);
      dJointSetHingeAnchor(j, f.p.x(), f.p.y(), f.p.z());
      dJointSetHingeAxis(j, axis.x(), axis.y(), axis.z());
      dJointSetHingeParam(j, dParamLoStop, b.joint.range[0]);
      dJointSetHingeParam(j, dParamHiStop, b.joint.range[1]);
    } else if (b.joint.type == DT_JOINT_PRISMATIC) {
      j = dJointCreateSlider(w.world, nullptr);
      dJointAttach(j, w.bodies[static_cast<std::size_t>(bi)], parent);
      dJointSetSliderAxis(j, axis.x(), axis.y(), axis.z());
      dJointSetSliderParam(j, dParamLoStop, b.joint.range[0]);
      dJointSetSliderParam(j, dParamHiStop, b.joint.range[1]);
    } else {
      throw Error(DT_ERROR_UNSUPPORTED, "hand DoF on a joint that is neither revolute nor prismatic");
    }
    const double kd = b.joint.kd + b.joint.damping;
    if (kd > 0) {
      const double fmax = b.joint.effort_limit > 0 ? b.joint.effort_limit : 1e9;
      const bool hinge = b.joint.type == DT_JOINT_REVOLUTE;
      (hinge ? dJointSetHingeParam : dJointSetSliderParam)(j, dParamFMax, fmax);
      (hinge ? dJointSetHingeParam : dJointSetSliderParam)(j, dParamCFM, 1.0 / kd);
    }
    w.joints.push_back(j);
  }
  w.targets = m.initial_qpos;
}

void destroy(dt_physics_world& w) {
  if (w.contact_group) dJointGroupDestroy(w.contact_group);
  if (w.space) dSpaceDestroy(w.space);  // destroys its geoms
  if (w.world) dWorldDestroy(w.world);  // destroys bodies and joints
  if (w.threading) dThreadingFreeImplementation(w.threading);
}

double joint_position(const dt_physics_world& w, std::size_t d) {
  return w.model->bodies[static_cast<std::size_t>(w.model->dof_body[d])].joint.type == DT_JOINT_REVOLUTE
             ? dJointGetHingeAngle(w.joints[d])
             : dJointGetSliderPosition(w.joints[d]);
}

double joint_velocity(const dt_physics_world& w, std::size_t d) {
  return w.model->bodies[static_cast<std::size_t>(w.model->dof_body[d])].joint.type == DT_JOINT_REVOLUTE
             ? dJointGetHingeAngleRate(w.joints[d])
             : dJointGetSliderPositionRate(w.joints[d]);
}

void near_callback(void* data, dGeomID a, dGeomID b) {
  auto& w = *static_cast<dt_physics_world*>(data);
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (ba && bb && dAreConnectedExcluding(ba, bb, dJointTypeContact)) return;
  const auto* ga = static_cast<const dt_geom*>(dGeomGetData(a));
  const auto* gb = static_cast<const dt_geom*>(dGeomGetData(b));
  const int ia = ba ? static_cast<int>(reinterpret_cast<intptr_t>(dBodyGetData(ba))) : -1;
  const int ib = bb ? static_cast<int>(reinterpret_cast<intptr_t>(dBodyGetData(bb))) : -1;
  for (const auto& [x, y] : w.model->excludes)
    if ((x == ia && y == ib) || (x == ib && y == ia)) return;
  const int n = dCollide(a, b, kMaxContactsPerPair, w.scratch.data(), sizeof(dContactGeom));
  for (int k = 0; k < n && w.contact_count < kMaxContacts; ++k) {
    dContact c{};
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = std::max(ga->friction, gb->friction);
    c.surface.soft_erp = 0.2;
    c.surface.soft_cfm = 1e-6;
    c.geom = w.scratch[static_cast<std::size_t>(k)];
    dJointID j = dJointCreateContact(w.world, w.contact_group, &c);
    dJointAttach(j, ba, bb);
    const int index = w.contact_count++;
    dJointSetFeedback(j, &w.feedback[static_cast<std::size_t>(index)]);
    // Remember hand-object contacts in the neutral form (normal from the hand to the object).
    Contact& out = w.contacts[static_cast<std::size_t>(index)];
    out.joint = index;
    out.hand_body = -1;
    const bool a_hand = ga->collision_group == DT_COLLISION_HAND, b_hand = gb->collision_group == DT_COLLISION_HAND;
    const bool a_obj = ga->collision_group == DT_COLLISION_OBJECT, b_obj = gb->collision_group == DT_COLLISION_OBJECT;
    // ODE's normal points into geom a (from b to a).
    double sign = 0;
    if (a_hand && b_obj) {
      out.hand_body = ia;
      out.other_body = ib;
      sign = -1;
    } else if (b_hand && a_obj) {
      out.hand_body = ib;
      out.other_body = ia;
      sign = 1;
    }
    for (int i = 0; i < 3; ++i) {
      out.position[i] = c.geom.pos[i];
      out.normal[i] = sign * c.geom.normal[i];
    }
    out.depth = c.geom.depth;
  }
}

// PD as a force-limited joint motor whose constraint-force mixing is 1/kd: ODE then solves
// force = kd (v_target - qdot') = kp (q* - q) - kd qdot' implicitly in the velocity, together
// with gravity and the contacts, clamped to the effort limit (the motor's FMax).
void apply_pd(dt_physics_world& w) {
  const dt_physics_model& m = *w.model;
  for (std::size_t d = 0; d < w.joints.size(); ++d) {
    const dt_joint& j = m.bodies[static_cast<std::size_t>(m.dof_body[d])].joint;
    const double error = std::clamp(w.targets[d], j.range[0], j.range[1]) - joint_position(w, d);
    const double kd = j.kd + j.damping;
    const bool hinge = j.type == DT_JOINT_REVOLUTE;
    if (kd > 0) {
      const double v = j.kp * error / kd;
      if (hinge) dJointSetHingeParam(w.joints[d], dParamVel, v);
      else dJointSetSliderParam(w.joints[d], dParamVel, v);
    } else if (j.kp > 0) {  // a pure spring: explicit, clamped
      const double tau = j.effort_limit > 0 ? std::clamp(j.kp * error, -j.effort_limit, j.effort_limit) : j.kp * error;
      if (hinge) dJointAddHingeTorque(w.joints[d], tau);
      else dJointAddSliderForce(w.joints[d], tau);
    }
  }
}

bool finite_state(const dt_physics_world& w) {
  for (dBodyID b : w.bodies) {
    if (!b) continue;
    const dReal* p = dBodyGetPosition(b);
    const dReal* v = dBodyGetLinearVel(b);
    if (!std::isfinite(p[0] + p[1] + p[2] + v[0] + v[1] + v[2]) || std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]) > 1e4)
      return false;
  }
  return true;
}

Frame body_frame(const dt_physics_world& w, std::size_t i) {
  const dt_physics_model& m = *w.model;
  dBodyID b = w.bodies[i];
  if (!b) return m.rest[i];
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  Frame f{Vec3(p[0], p[1], p[2]), Quat(q[0], q[1], q[2], q[3]).normalized()};
  f.p -= f.q * v3(m.bodies[i].com);
  return f;
}

// --- vtable ------------------------------------------------------------------------------------
}  // namespace dt::ode
