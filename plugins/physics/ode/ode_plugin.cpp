// ODE 0.16 (double precision) physics plugin: maximal coordinates. Every scene body is an ODE
// body at its centre of mass; hand joints are hinges and sliders with stops; the object is a free
// body; the table static geoms. Each world owns its dWorld, space, contact group and threading
// implementation (ODE aborts when worlds share one across threads).
//
// PD: ODE has no position actuator; each hand joint's motor is made a PD controller (see apply_pd),
// implicit in the damping and clamped to the effort limit: the meaning of kp and kd is MuJoCo's.
// Armature, which ODE lacks, is added to the link's inertia about its joint axis.
// Convex meshes are not supported (ODE wants the hull's planes): the capability bit says so.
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

namespace {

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

Vec3 v3(const double* a) { return Vec3(a[0], a[1], a[2]); }
Quat q4(const double* a) { return Quat(a[0], a[1], a[2], a[3]).normalized(); }

void ensure_thread() {
  // ODE keeps per-thread collision data; every thread that steps a world needs its own.
  thread_local bool ready = false;
  if (!ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    ready = true;
  }
}

}  // namespace

struct dt_physics_model {
  std::vector<dt_body> bodies;
  std::vector<std::string> names;
  std::vector<dt_geom> geoms;
  std::vector<int> dof_body;           // per hand DoF
  std::vector<double> initial_qpos;    // per hand DoF
  std::vector<Frame> rest;             // body frames in the world at q = 0
  Vec3 gravity = Vec3::Zero();
  bool hand_gravity = false, self_collision = false;
  double dt = 0.01;
  int object_body = -1;
  std::vector<std::pair<int, int>> excludes;
  uint32_t state_size = 0;
};

struct Contact {
  int hand_body, other_body;
  double position[3], normal[3], depth;
  int joint;  // index into feedback
};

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
  std::array<dJointFeedback, kMaxContacts> feedback{};
  std::array<Contact, kMaxContacts> contacts{};
  std::array<dContactGeom, kMaxContactsPerPair> scratch{};
  int contact_count = 0;
  double time = 0;
};

namespace {

using dt::sdk::Error;

unsigned long category(int group) { return 1ul << static_cast<unsigned>(group); }

unsigned long collides_with(int group, bool self) {
  switch (group) {
    case DT_COLLISION_HAND: return category(DT_COLLISION_OBJECT) | category(DT_COLLISION_TABLE) | (self ? category(DT_COLLISION_HAND) : 0);
    case DT_COLLISION_OBJECT: return category(DT_COLLISION_HAND) | category(DT_COLLISION_TABLE);
    default: return category(DT_COLLISION_HAND) | category(DT_COLLISION_OBJECT);
  }
}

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
      dGeomSetCategoryBits(geom, category(gd.collision_group));
      dGeomSetCollideBits(geom, collides_with(gd.collision_group, m.self_collision));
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
dt_status model_create(const dt_scene* scene, dt_physics_model** out) {
  return dt::sdk::guard([&] { *dt::sdk::require_ptr(out, "out") = compile(*dt::sdk::require_ptr(scene, "scene")).release(); });
}

void model_destroy(dt_physics_model* m) { delete m; }

dt_status world_create(dt_physics_model* model, dt_physics_world** out) {
  return dt::sdk::guard([&] {
    ensure_thread();
    auto w = std::make_unique<dt_physics_world>();
    w->model = dt::sdk::require_ptr(model, "model");
    try {
      build(*w);
    } catch (...) {
      destroy(*w);
      throw;
    }
    place(*w, model->initial_qpos.data(), nullptr);
    *dt::sdk::require_ptr(out, "out") = w.release();
  });
}

void world_destroy(dt_physics_world* w) {
  if (!w) return;
  ensure_thread();
  destroy(*w);
  delete w;
}

dt_status world_reset(dt_physics_world* w, const double* q, uint32_t n, const double* object_pose) {
  return dt::sdk::guard([&] {
    dt::sdk::require_ptr(w, "world");
    ensure_thread();
    if (q && n != w->model->dof_body.size()) throw Error(DT_ERROR_INVALID_ARGUMENT, "wrong number of hand DoF values");
    const double* qpos = q ? q : w->model->initial_qpos.data();
    place(*w, qpos, object_pose);  // without a pose, the object goes back to the scene's
    w->targets.assign(qpos, qpos + w->model->dof_body.size());
    w->time = 0;
    w->contact_count = 0;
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
  ensure_thread();
  for (uint32_t s = 0; s < substeps; ++s) {
    apply_pd(*w);
    w->contact_count = 0;
    dSpaceCollide(w->space, w, near_callback);
    dWorldStep(w->world, w->model->dt);
    dJointGroupEmpty(w->contact_group);
    w->time += w->model->dt;
  }
  if (!finite_state(*w)) {
    const std::string t = std::to_string(w->time);
    world_reset(w, nullptr, 0, nullptr);
    return dt::sdk::fail(DT_ERROR_NUMERIC, ("simulation diverged at t=" + t + " s; the world was reset").c_str());
  }
  return DT_OK;
}

dt_status read_state(dt_physics_world* w, dt_state_view* view) {
  if (!w || !view) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null world or view");
  dt_state_view& v = *view;
  const dt_physics_model& m = *w->model;
  if ((v.hand_qpos || v.hand_qvel) && v.hand_dof_count != m.dof_body.size())
    return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "state view has the wrong hand DoF count");
  for (std::size_t d = 0; d < m.dof_body.size(); ++d) {
    if (v.hand_qpos) v.hand_qpos[d] = joint_position(*w, d);
    if (v.hand_qvel) v.hand_qvel[d] = joint_velocity(*w, d);
  }
  if (m.object_body >= 0) {
    const std::size_t o = static_cast<std::size_t>(m.object_body);
    const Frame f = body_frame(*w, o);
    if (v.object_pose) {
      const double pose[7] = {f.p.x(), f.p.y(), f.p.z(), f.q.w(), f.q.x(), f.q.y(), f.q.z()};
      std::copy(pose, pose + 7, v.object_pose);
    }
    if (v.object_velocity) {
      const dReal* lin = dBodyGetLinearVel(w->bodies[o]);
      const dReal* ang = dBodyGetAngularVel(w->bodies[o]);
      const Vec3 omega(ang[0], ang[1], ang[2]);
      const Vec3 origin = Vec3(lin[0], lin[1], lin[2]) - omega.cross(f.q * v3(m.bodies[o].com));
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
    // The contacts of the last physics step, with the forces ODE solved for them.
    uint32_t count = 0;
    for (int c = 0; c < w->contact_count; ++c) {
      const Contact& in = w->contacts[static_cast<std::size_t>(c)];
      if (in.hand_body < 0) continue;
      if (count < v.contact_capacity) {
        dt_contact out = dt::sdk::init_struct<dt_contact>(DT_CONTACT_VERSION);
        out.hand_body = in.hand_body;
        out.other_body = in.other_body;
        const dJointFeedback& fb = w->feedback[static_cast<std::size_t>(in.joint)];
        // The contact force along the normal (f1 acts on the joint's first body, f2 on the second).
        const Vec3 n = v3(in.normal);
        const Vec3 f1(fb.f1[0], fb.f1[1], fb.f1[2]), f2(fb.f2[0], fb.f2[1], fb.f2[2]);
        out.normal_force = std::max(std::abs(n.dot(f1)), std::abs(n.dot(f2)));
        for (int k = 0; k < 3; ++k) {
          out.position[k] = in.position[k];
          out.normal[k] = in.normal[k];
        }
        out.distance = -in.depth;
        dt::sdk::write_contact(v, count, out);
      }
      ++count;
    }
    v.contact_count = count;
  }
  v.time_s = w->time;
  return DT_OK;
}

// State: time, then per scene body position, quaternion, linear and angular velocity (13), then
// the PD targets. ODE's dWorldStep keeps no warm start, so this is the complete state.
dt_status state_size(const dt_physics_model* m, uint32_t* out) {
  if (!m || !out) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null model or out");
  *out = m->state_size;
  return DT_OK;
}

dt_status save_state(dt_physics_world* w, double* buf, uint32_t size) {
  if (!w || !buf || size != w->model->state_size) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "save_state: bad arguments");
  double* p = buf;
  *p++ = w->time;
  for (dBodyID b : w->bodies) {
    if (!b) {
      std::fill(p, p + 13, 0.0);
      p += 13;
      continue;
    }
    const dReal* x = dBodyGetPosition(b);
    const dReal* q = dBodyGetQuaternion(b);
    const dReal* l = dBodyGetLinearVel(b);
    const dReal* a = dBodyGetAngularVel(b);
    p = std::copy(x, x + 3, p);
    p = std::copy(q, q + 4, p);
    p = std::copy(l, l + 3, p);
    p = std::copy(a, a + 3, p);
  }
  std::copy(w->targets.begin(), w->targets.end(), p);
  return DT_OK;
}

dt_status restore_state(dt_physics_world* w, const double* buf, uint32_t size) {
  if (!w || !buf || size != w->model->state_size) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "restore_state: bad arguments");
  const double* p = buf;
  w->time = *p++;
  for (dBodyID b : w->bodies) {
    if (b) {
      dBodySetPosition(b, p[0], p[1], p[2]);
      const dQuaternion q = {p[3], p[4], p[5], p[6]};
      dBodySetQuaternion(b, q);
      dBodySetLinearVel(b, p[7], p[8], p[9]);
      dBodySetAngularVel(b, p[10], p[11], p[12]);
    }
    p += 13;
  }
  std::copy(p, p + w->targets.size(), w->targets.begin());
  w->contact_count = 0;
  return DT_OK;
}

const dt_physics_vtable kVtable = {sizeof(dt_physics_vtable), DT_PHYSICS_VTABLE_VERSION, dt::sdk::last_error,
                                   model_create, model_destroy, world_create, world_destroy, world_reset, set_targets,
                                   step, read_state, state_size, save_state, restore_state, nullptr};

const dt_plugin_descriptor kDescriptor = dt::sdk::descriptor(
    DT_KIND_PHYSICS, kName, "1.0.0", "ODE 0.16 double (dWorldStep, stable PD computed by the plugin)",
    DT_PHYSICS_CAP_CONTACTS | DT_PHYSICS_CAP_SAVE_RESTORE | DT_PHYSICS_CAP_CONCURRENT_WORLDS |
        DT_PHYSICS_CAP_BITWISE_RESTORE,
    &kVtable);

const dt_plugin_descriptor* init() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  return &kDescriptor;
}

}  // namespace

extern "C" DT_PLUGIN_EXPORT dt_status dt_plugin_negotiate(const dt_negotiate_request* request,
                                                          dt_negotiate_response* response) {
  static const dt_plugin_descriptor* const descriptors[] = {init()};
  return dt::sdk::negotiate(request, response, descriptors, 1);
}
