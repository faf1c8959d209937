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
#include "bullet_world.hpp"

namespace {

using namespace dt::bullet;
using dt::sdk::Error;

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
    DT_KIND_PHYSICS, kName, "1.0.0", "Bullet 3.24 double (btMultiBody hand, PD computed by the plugin)",
    DT_PHYSICS_CAP_CONTACTS | DT_PHYSICS_CAP_SAVE_RESTORE | DT_PHYSICS_CAP_CONVEX_MESH |
        DT_PHYSICS_CAP_CONCURRENT_WORLDS,
    &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)

