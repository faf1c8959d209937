// The MuJoCo plugin's save_state layout (plugins/physics/mujoco/mujoco_plugin.cpp, state_fields):
// time, qpos, qvel, qacc_warmstart, qfrc_applied, act, ctrl, xfrc_applied. The benchmarks load a
// state saved through the plugin into a raw mjData, so both loops start from the same state.
#pragma once

#include <mujoco/mujoco.h>

#include <cstring>
#include <vector>

inline void load_plugin_state(const mjModel* m, mjData* d, const std::vector<double>& s) {
  const double* p = s.data();
  auto take = [&](double* field, int n) {
    std::memcpy(field, p, sizeof(double) * static_cast<std::size_t>(n));
    p += n;
  };
  take(&d->time, 1);
  take(d->qpos, m->nq);
  take(d->qvel, m->nv);
  take(d->qacc_warmstart, m->nv);
  take(d->qfrc_applied, m->nv);
  take(d->act, m->na);
  take(d->ctrl, m->nu);
  take(d->xfrc_applied, 6 * m->nbody);
  mj_step1(m, d);  // as the plugin's restore does; mj_forward would touch the warm start
}
