// MuJoCo 2.2 physics plugin: one mjModel per scene, one mjData per world.
#include <mujoco/mujoco.h>

#include <dextrack/dt_physics.h>
#include <dextrack/physics_sdk.hpp>

#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "mjcf_writer.hpp"
#include "mujoco_model.hpp"

namespace {

constexpr const char* kName = "dextrack.physics.mujoco";

// --- MuJoCo's error and warning handlers -------------------------------------------------------
// mju_error must not return. Inside a guarded region it jumps back to that region (plain C frames
// only, nothing with a destructor in between); outside one there is nothing safe to do but abort.
thread_local std::jmp_buf* t_error_jump = nullptr;
thread_local char t_error_message[1024];

void on_mujoco_error(const char* message) {
  std::snprintf(t_error_message, sizeof(t_error_message), "%s", message);
  if (t_error_jump != nullptr) std::longjmp(*t_error_jump, 1);
  std::fprintf(stderr, "%s: MuJoCo error outside a guarded call: %s\n", kName, message);
  std::abort();
}

void on_mujoco_warning(const char* message) { dt::sdk::log(DT_LOG_WARNING, kName, message); }

void install_handlers() {
  mju_user_error = on_mujoco_error;
  mju_user_warning = on_mujoco_warning;
}

// Returns 0, or 1 with t_error_message set if MuJoCo raised an error.
// A step is mj_step2 then mj_step1 (the same work as mj_step, in the other order): the world is
// always left with its position-dependent quantities (body poses, contacts) computed for the
// current qpos, so what read_state reports is consistent. mj_step1 does not read ctrl, so the
// trajectory is the same as mj_step's with the targets set between steps.
int guarded_step(const mjModel* m, mjData* d, unsigned n) {
  std::jmp_buf jump;
  std::jmp_buf* previous = t_error_jump;
  if (setjmp(jump) != 0) {
    t_error_jump = previous;
    return 1;
  }
  t_error_jump = &jump;
  for (unsigned i = 0; i < n; ++i) {
    mj_step2(m, d);
    mj_step1(m, d);
  }
  t_error_jump = previous;
  return 0;
}

mjModel* guarded_load(const char* file, const mjVFS* vfs, char* error, int error_size) {
  std::jmp_buf jump;
  std::jmp_buf* previous = t_error_jump;
  if (setjmp(jump) != 0) {
    t_error_jump = previous;
    std::snprintf(error, static_cast<size_t>(error_size), "%s", t_error_message);
    return nullptr;
  }
  t_error_jump = &jump;
  mjModel* m = mj_loadXML(file, vfs, error, error_size);
  t_error_jump = previous;
  return m;
}

}  // namespace

namespace dt::mujoco {
bool guarded(void (*body)(void*), void* context, std::string& error) {
  std::jmp_buf jump;
  std::jmp_buf* previous = t_error_jump;
  if (setjmp(jump) != 0) {
    t_error_jump = previous;
    error = t_error_message;
    return false;
  }
  t_error_jump = &jump;
  body(context);
  t_error_jump = previous;
  return true;
}
}  // namespace dt::mujoco

namespace {

using dt::sdk::Error;

void require_dofs(const dt_physics_model& model, uint32_t n) {
  if (n != model.dofs.size())
    throw Error(DT_ERROR_INVALID_ARGUMENT,
                "expected " + std::to_string(model.dofs.size()) + " hand DoF values, got " + std::to_string(n));
}

std::unique_ptr<dt_physics_model> compile(const dt_scene& scene_in) {
  const dt_scene scene = dt::sdk::read_struct(&scene_in);
  auto model = std::make_unique<dt_physics_model>();
  model->mjcf = dt::mujoco::write_mjcf(scene);

  auto vfs = std::make_unique<mjVFS>();  // ~2 MB: too large for the stack
  mj_defaultVFS(vfs.get());
  const char* file = "dextrack_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(model->mjcf.size())) != 0)
    throw Error(DT_ERROR_ENGINE, "could not create the in-memory model file");
  std::memcpy(vfs->filedata[vfs->nfile - 1], model->mjcf.data(), model->mjcf.size());
  char error[1024] = "";
  mjModel* m = guarded_load(file, vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw Error(DT_ERROR_ENGINE, std::string("MuJoCo could not compile the scene: ") + error);
  model->m.reset(m);

  const std::vector<dt_body> bodies = dt::mujoco::scene_bodies(scene);
  model->scene_body_of.assign(static_cast<size_t>(m->nbody), -1);
  for (size_t i = 0; i < bodies.size(); ++i) {
    const int id = mj_name2id(m, mjOBJ_BODY, dt::mujoco::body_name(bodies[i], static_cast<int>(i)).c_str());
    if (id < 0) throw Error(DT_ERROR_ENGINE, "compiled model lacks body " + std::to_string(i));
    model->body_ids.push_back(id);
    model->scene_body_of[static_cast<size_t>(id)] = static_cast<int>(i);
    model->body_role.push_back(bodies[i].role);
  }
  for (uint32_t d = 0; d < scene.hand_dof_count; ++d) {
    const int jnt = m->body_jntadr[model->body_ids.at(static_cast<size_t>(scene.hand_dof_bodies[d]))];
    const int act = mj_name2id(m, mjOBJ_ACTUATOR, dt::mujoco::actuator_name(static_cast<int>(d)).c_str());
    if (jnt < 0 || act < 0) throw Error(DT_ERROR_ENGINE, "hand DoF " + std::to_string(d) + " has no joint");
    model->dofs.push_back({m->jnt_qposadr[jnt], m->jnt_dofadr[jnt], act});
    model->initial_qpos.push_back(scene.hand_initial_qpos ? scene.hand_initial_qpos[d] : 0.0);
  }
  if (scene.object_body >= 0) {
    model->object_body = model->body_ids.at(static_cast<size_t>(scene.object_body));
    const int jnt = m->body_jntadr[model->object_body];
    if (jnt < 0 || m->jnt_type[jnt] != mjJNT_FREE) throw Error(DT_ERROR_INVALID_ARGUMENT, "the object needs a free joint");
    model->object_qpos = m->jnt_qposadr[jnt];
    model->object_qvel = m->jnt_dofadr[jnt];
  }
  // Gravity compensation of the hand as a constant force at each hand body's centre of mass
  // (MuJoCo 2.2 has no gravcomp attribute). xfrc_applied persists across steps.
  model->gravity_compensation.assign(static_cast<size_t>(6 * m->nbody), 0.0);
  if (scene.hand_gravity == 0) {
    for (size_t i = 0; i < bodies.size(); ++i) {
      if (bodies[i].role != DT_BODY_HAND) continue;
      const int id = model->body_ids[i];
      for (int k = 0; k < 3; ++k)
        model->gravity_compensation[static_cast<size_t>(6 * id + k)] = -m->body_mass[id] * m->opt.gravity[k];
    }
  }
  model->state_size = static_cast<uint32_t>(1 + m->nq + 3 * m->nv + m->na + m->nu + 6 * m->nbody);
  return model;
}

void check_warnings(dt_physics_world& w) {
  const mjData* d = w.d;
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number == w.warnings_seen[i]) continue;
    w.warnings_seen[i] = d->warning[i].number;
    if (i == mjWARN_BADQACC || i == mjWARN_BADQPOS || i == mjWARN_BADQVEL || i == mjWARN_BADCTRL) {
      throw Error(DT_ERROR_NUMERIC, "simulation diverged (MuJoCo warning " + std::to_string(i) + " at t=" +
                                        std::to_string(d->time) + " s); the world was reset to its initial state");
    }
    std::string what = "MuJoCo warning " + std::to_string(i);
    if (i == mjWARN_CONTACTFULL) what = "contact buffer full (nconmax " + std::to_string(w.model->m->nconmax) + "): contacts dropped";
    if (i == mjWARN_CNSTRFULL) what = "constraint buffer full (njmax " + std::to_string(w.model->m->njmax) + "): constraints dropped";
    dt::sdk::log(DT_LOG_WARNING, kName, what + " at t=" + std::to_string(d->time));
  }
}

void reset(dt_physics_world& w, const double* hand_qpos, const double* object_pose) {
  const dt_physics_model& model = *w.model;
  const mjModel* m = model.m.get();
  mjData* d = w.d;
  mj_resetData(m, d);
  for (size_t i = 0; i < model.dofs.size(); ++i) {
    const double q = hand_qpos ? hand_qpos[i] : model.initial_qpos[i];
    d->qpos[model.dofs[i].qpos] = q;
    d->ctrl[model.dofs[i].actuator] = q;
  }
  if (object_pose != nullptr && model.object_qpos >= 0)
    for (int k = 0; k < 7; ++k) d->qpos[model.object_qpos + k] = object_pose[k];
  std::memcpy(d->xfrc_applied, model.gravity_compensation.data(), sizeof(double) * model.gravity_compensation.size());
  mj_forward(m, d);
  for (int i = 0; i < mjNWARNING; ++i) w.warnings_seen[i] = d->warning[i].number;
}

// --- vtable functions ---------------------------------------------------------------------------
dt_status model_create(const dt_scene* scene, dt_physics_model** out) {
  return dt::sdk::guard([&] {
    dt::sdk::require_ptr(out, "out");
    *out = compile(*dt::sdk::require_ptr(scene, "scene")).release();
  });
}

void model_destroy(dt_physics_model* model) { delete model; }

dt_status world_create(dt_physics_model* model, dt_physics_world** out) {
  return dt::sdk::guard([&] {
    dt::sdk::require_ptr(model, "model");
    dt::sdk::require_ptr(out, "out");
    mjData* d = mj_makeData(model->m.get());
    if (d == nullptr) throw Error(DT_ERROR_OUT_OF_MEMORY, "mj_makeData failed");
    auto w = std::make_unique<dt_physics_world>();
    w->model = model;
    w->d = d;
    reset(*w, nullptr, nullptr);
    *out = w.release();
  });
}

void world_destroy(dt_physics_world* w) {
  if (w == nullptr) return;
  mj_deleteData(w->d);
  delete w;
}

dt_status world_reset(dt_physics_world* w, const double* hand_qpos, uint32_t n, const double* object_pose) {
  return dt::sdk::guard([&] {
    dt::sdk::require_ptr(w, "world");
    if (hand_qpos != nullptr) require_dofs(*w->model, n);
    reset(*w, hand_qpos, object_pose);
  });
}

dt_status set_targets(dt_physics_world* w, const double* targets, uint32_t n) {
  if (w == nullptr || targets == nullptr) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null world or targets");
  if (n != w->model->dofs.size()) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "wrong number of targets");
  const std::vector<dt::mujoco::HandDof>& dofs = w->model->dofs;
  for (size_t i = 0; i < dofs.size(); ++i) w->d->ctrl[dofs[i].actuator] = targets[i];
  return DT_OK;
}

dt_status step(dt_physics_world* w, uint32_t substeps) {
  if (w == nullptr) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null world");
  if (guarded_step(w->model->m.get(), w->d, substeps) != 0) {
    const dt_status status = dt::sdk::fail(DT_ERROR_ENGINE, t_error_message);
    reset(*w, nullptr, nullptr);
    return status;
  }
  bool warned = false;
  for (int i = 0; i < mjNWARNING; ++i) warned |= w->d->warning[i].number != w->warnings_seen[i];
  if (!warned) return DT_OK;  // the hot path: no allocation, no exception machinery
  const dt_status status = dt::sdk::guard([&] { check_warnings(*w); });
  if (status == DT_ERROR_NUMERIC) reset(*w, nullptr, nullptr);  // MuJoCo cleared xfrc_applied
  return status;
}

void read_contacts(const dt_physics_world& w, dt_state_view& v) {
  const dt_physics_model& model = *w.model;
  const mjModel* m = model.m.get();
  const mjData* d = w.d;
  uint32_t count = 0;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    int a = model.scene_body_of[static_cast<size_t>(m->geom_bodyid[con.geom1])];
    int b = model.scene_body_of[static_cast<size_t>(m->geom_bodyid[con.geom2])];
    if (a < 0 || b < 0) continue;
    double sign = 1.0;
    if (model.body_role[static_cast<size_t>(a)] != DT_BODY_HAND) {
      std::swap(a, b);
      sign = -1.0;
    }
    if (model.body_role[static_cast<size_t>(a)] != DT_BODY_HAND ||
        model.body_role[static_cast<size_t>(b)] != DT_BODY_OBJECT)
      continue;
    if (count < v.contact_capacity && v.contacts != nullptr) {
      dt_contact out = dt::sdk::init_struct<dt_contact>(DT_CONTACT_VERSION);
      out.hand_body = a;
      out.other_body = b;
      for (int k = 0; k < 3; ++k) {
        out.position[k] = con.pos[k];
        out.normal[k] = sign * con.frame[k];
      }
      out.distance = con.dist;
      mjtNum force[6];
      mj_contactForce(m, d, c, force);
      out.normal_force = force[0];
      dt::sdk::write_contact(v, count, out);
    }
    ++count;
  }
  v.contact_count = count;
}

dt_status read_state(dt_physics_world* w, dt_state_view* view) {
  if (w == nullptr || view == nullptr) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null world or view");
  const dt_physics_model& model = *w->model;
  const mjData* d = w->d;
  dt_state_view& v = *view;
  if ((v.hand_qpos || v.hand_qvel) && v.hand_dof_count != model.dofs.size())
    return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "state view has the wrong hand DoF count");
  for (size_t i = 0; i < model.dofs.size(); ++i) {
    if (v.hand_qpos) v.hand_qpos[i] = d->qpos[model.dofs[i].qpos];
    if (v.hand_qvel) v.hand_qvel[i] = d->qvel[model.dofs[i].qvel];
  }
  if (model.object_qpos >= 0) {
    if (v.object_pose) std::memcpy(v.object_pose, d->qpos + model.object_qpos, 7 * sizeof(double));
    if (v.object_velocity) {
      // A free joint's angular velocity is in the body frame; the view wants the world frame.
      for (int k = 0; k < 3; ++k) v.object_velocity[k] = d->qvel[model.object_qvel + k];
      mju_rotVecQuat(v.object_velocity + 3, d->qvel + model.object_qvel + 3, d->qpos + model.object_qpos + 3);
    }
  }
  if (v.body_poses) {
    if (v.body_pose_count != model.body_ids.size())
      return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "state view has the wrong body count");
    for (size_t i = 0; i < model.body_ids.size(); ++i) {
      const int id = model.body_ids[i];
      std::memcpy(v.body_poses + 7 * i, d->xpos + 3 * id, 3 * sizeof(double));
      std::memcpy(v.body_poses + 7 * i + 3, d->xquat + 4 * id, 4 * sizeof(double));
    }
  }
  if (v.contacts != nullptr) read_contacts(*w, v);
  v.time_s = d->time;
  return DT_OK;
}

// State layout: time, qpos, qvel, qacc_warmstart, qfrc_applied, act, ctrl, xfrc_applied.
template <class Copy>
void state_fields(const mjModel* m, mjData* d, Copy&& copy) {
  copy(&d->time, 1);
  copy(d->qpos, m->nq);
  copy(d->qvel, m->nv);
  copy(d->qacc_warmstart, m->nv);
  copy(d->qfrc_applied, m->nv);
  copy(d->act, m->na);
  copy(d->ctrl, m->nu);
  copy(d->xfrc_applied, 6 * m->nbody);
}

dt_status state_size(const dt_physics_model* model, uint32_t* out) {
  if (model == nullptr || out == nullptr) return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "null model or out");
  *out = model->state_size;
  return DT_OK;
}

dt_status save_state(dt_physics_world* w, double* buffer, uint32_t size) {
  if (w == nullptr || buffer == nullptr || size != w->model->state_size)
    return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "save_state: null world/buffer or wrong size");
  double* p = buffer;
  state_fields(w->model->m.get(), w->d, [&](double* field, int n) {
    std::memcpy(p, field, sizeof(double) * static_cast<size_t>(n));
    p += n;
  });
  return DT_OK;
}

dt_status restore_state(dt_physics_world* w, const double* buffer, uint32_t size) {
  if (w == nullptr || buffer == nullptr || size != w->model->state_size)
    return dt::sdk::fail(DT_ERROR_INVALID_ARGUMENT, "restore_state: null world/buffer or wrong size");
  const double* p = buffer;
  state_fields(w->model->m.get(), w->d, [&](double* field, int n) {
    std::memcpy(field, p, sizeof(double) * static_cast<size_t>(n));
    p += n;
  });
  // Recompute what a step leaves behind (see guarded_step). Not mj_forward: it would overwrite
  // the restored solver warm start and the next step would no longer be bit-identical.
  mj_step1(w->model->m.get(), w->d);
  return DT_OK;
}

dt_status export_native(const dt_physics_model* model, const char* path) {
  return dt::sdk::guard([&] {
    dt::sdk::require_ptr(model, "model");
    std::ofstream out(dt::sdk::require_ptr(path, "path"));
    out << model->mjcf;
    if (!out) throw Error(DT_ERROR_GENERIC, std::string("could not write ") + path);
  });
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
  v.export_native = guarded<&export_native>;
  v.renderer_create = guarded<&dt::mujoco::renderer_create>;
  v.renderer_destroy = dt::sdk::guarded_void<&dt::mujoco::renderer_destroy>;
  v.renderer_draw = guarded<&dt::mujoco::renderer_draw>;
  return v;
}

const dt_physics_vtable kVtable = make_vtable();

const dt_plugin_descriptor kDescriptor = dt::sdk::descriptor(
    DT_KIND_PHYSICS, kName, "1.0.0", "MuJoCo 2.2 (implicit integrator, elliptic cones)",
    DT_PHYSICS_CAP_CONTACTS | DT_PHYSICS_CAP_SAVE_RESTORE | DT_PHYSICS_CAP_CONVEX_MESH |
        DT_PHYSICS_CAP_CONCURRENT_WORLDS | DT_PHYSICS_CAP_EXPORT_NATIVE | DT_PHYSICS_CAP_BITWISE_RESTORE |
        DT_PHYSICS_CAP_RENDER,
    &kVtable);

const dt_plugin_descriptor* descriptor_with_handlers() {
  install_handlers();
  return &kDescriptor;
}

}  // namespace

extern "C" DT_PLUGIN_EXPORT dt_status dt_plugin_negotiate(const dt_negotiate_request* request,
                                                          dt_negotiate_response* response) {
  static const dt_plugin_descriptor* const descriptors[] = {descriptor_with_handlers()};
  return dt::sdk::negotiate(request, response, descriptors, 1);
}
