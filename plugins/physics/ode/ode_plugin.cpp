// ODE 0.16 (double precision) physics plugin: maximal coordinates. Every scene body is an ODE
// body at its centre of mass; hand joints are hinges and sliders with stops; the object is a free
// body; the table static geoms. Each world owns its dWorld, space, contact group and threading
// implementation (ODE aborts when worlds share one across threads).
//
// PD: ODE has no position actuator; each hand joint's motor is made a PD controller (see apply_pd),
// implicit in the damping and clamped to the effort limit: the meaning of kp and kd is MuJoCo's.
// Armature, which ODE lacks, is added to the link's inertia about its joint axis.
// Convex meshes are not supported (ODE wants the hull's planes): the capability bit says so.
#include "ode_world.hpp"

namespace {

using namespace dt::ode;
using dt::sdk::Error;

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

dt_physics_vtable make_vtable() {
  using dt::sdk::guarded;
  auto v = dt::sdk::init_struct<dt_physics_vtable>(DT_PHYSICS_VTABLE_VERSION);
  v.last_error = dt::sdk::last_error;
  v.model_create = guarded<&model_create>;
  v.model_destroy = dt::sdk::guarded_void<&model_destroy>;
  v.world_create = guarded<&world_create>;
  v.world_destroy = dt::sdk::guarded_void<&world_destroy>;
  v.world_reset = guarded<&world_reset>;
  v.set_targets = guarded<&set_targets>;
  v.step = guarded<&step>;
  v.read_state = guarded<&read_state>;
  v.state_size = guarded<&state_size>;
  v.save_state = guarded<&save_state>;
  v.restore_state = guarded<&restore_state>;
  return v;
}

const dt_physics_vtable kVtable = make_vtable();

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

