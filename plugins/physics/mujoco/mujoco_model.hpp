// The MuJoCo plugin's model and world, shared by the simulation (mujoco_plugin.cpp) and the
// offscreen renderer (mujoco_renderer.cpp). Private to the plugin.
#pragma once

#include <mujoco/mujoco.h>

#include <dextrack/dt_physics.h>

#include <memory>
#include <string>
#include <vector>

namespace dt::mujoco {

struct HandDof {
  int qpos;
  int qvel;
  int actuator;
};

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};

// Runs body(context) with MuJoCo's errors caught: false, with the message in `error`, when MuJoCo
// raised one. MuJoCo errors jump out of body: it must hold nothing with a destructor.
bool guarded(void (*body)(void*), void* context, std::string& error);

dt_status renderer_create(dt_physics_model* model, uint32_t width, uint32_t height, dt_physics_renderer** out);
void renderer_destroy(dt_physics_renderer* renderer);
dt_status renderer_draw(dt_physics_renderer* renderer, const dt_render_view* view, uint8_t* rgb, uint64_t size);

}  // namespace dt::mujoco

struct dt_physics_model {
  std::unique_ptr<mjModel, dt::mujoco::ModelDeleter> m;
  std::string mjcf;
  std::vector<int> body_ids;        // scene body index -> mjModel body id
  std::vector<int> scene_body_of;   // mjModel body id -> scene body index (-1 = world)
  std::vector<int> body_role;       // per scene body
  std::vector<dt::mujoco::HandDof> dofs;  // per hand DoF
  std::vector<double> initial_qpos; // per hand DoF
  std::vector<double> gravity_compensation;  // xfrc_applied rows (nbody x 6)
  int object_qpos = -1;
  int object_qvel = -1;
  int object_body = -1;  // mjModel id
  uint32_t state_size = 0;
};

struct dt_physics_world {
  dt_physics_model* model;
  mjData* d;
  int warnings_seen[mjNWARNING];
};
