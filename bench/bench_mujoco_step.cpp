// Steps B worlds of the grasp_lift scene (Allegro + box, grasp-and-lift targets) two ways, in the
// same run: through dextrack's host adapter and the plugin's C ABI, and as a raw MuJoCo loop over
// the very same compiled model (the plugin's exported MJCF) started from the very same state.
// Prints physics steps/s for 1 and 2 threads and our/raw ratio.
//
//   bench_mujoco_step [config.yaml] [worlds] [trials]
#include <mujoco/mujoco.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench/mujoco_plugin_state.hpp"
#include "core/adapters/physics.hpp"
#include "core/config/config.hpp"
#include "core/host/plugin_host.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/target_script.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Result {
  double steps_per_s = 0;
  double object_z = 0;  // world 0 at the end, to check both paths simulated the same thing
};


}  // namespace

int main(int argc, char** argv) {
  const std::string config_path = argc > 1 ? argv[1] : "configs/grasp_lift.yaml";
  const int worlds = argc > 2 ? std::stoi(argv[2]) : 8;
  const int trials = argc > 3 ? std::stoi(argv[3]) : 3;

  dt::ExperimentConfig config = dt::load_config(config_path);
  config.simulate.export_native.clear();
  dt::PluginHost host;
  host.load_from(dt::plugin_search_path(config.plugins, config.source));
  const dt::Experiment e = dt::prepare_experiment(config, host);
  const dt::Scene& scene = e.scene;
  const unsigned substeps = scene.substeps;
  const long control_steps = std::lround(config.simulate.duration_s / (scene.timestep_s * substeps));

  auto model = dt::PhysicsModel::compile(e.physics, scene);
  std::vector<std::unique_ptr<dt::World>> ours;
  for (int i = 0; i < worlds; ++i) ours.push_back(model->create_world());

  const std::string mjcf = (std::filesystem::temp_directory_path() / "dextrack_bench_scene.xml").string();
  model->export_native(mjcf);
  char error[1000] = "";
  mjModel* m = mj_loadXML(mjcf.c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) {
    std::fprintf(stderr, "raw MuJoCo could not load %s: %s\n", mjcf.c_str(), error);
    return 1;
  }
  std::vector<mjData*> raw;
  for (int i = 0; i < worlds; ++i) raw.push_back(mj_makeData(m));
  // Names as the plugin writes them (plugins/physics/mujoco/mjcf_writer.cpp).
  const std::string object_body = "b" + std::to_string(scene.object_body) + "_object";
  const int object_qpos = m->jnt_qposadr[m->body_jntadr[mj_name2id(m, mjOBJ_BODY, object_body.c_str())]];
  std::vector<int> actuator(scene.dof_count());
  for (std::size_t d = 0; d < actuator.size(); ++d)
    actuator[d] = mj_name2id(m, mjOBJ_ACTUATOR, ("dof" + std::to_string(d)).c_str());

  // Targets for every control step, computed once, shared by both paths.
  const dt::TargetScript script(config.simulate, scene);
  std::vector<double> targets(static_cast<std::size_t>(control_steps) * scene.dof_count());
  for (long k = 0; k < control_steps; ++k)
    script.targets(static_cast<double>(k) * scene.timestep_s * substeps, targets.data() + k * scene.dof_count());

  std::vector<double> start_state;
  auto run_ours = [&](tbb::task_arena& arena) {
    for (auto& w : ours) w->reset(scene.hand_initial_qpos);
    ours[0]->save(start_state);
    const auto t0 = Clock::now();
    for (long k = 0; k < control_steps; ++k) {
      const double* tk = targets.data() + k * scene.dof_count();
      arena.execute([&] {
        tbb::parallel_for(0, worlds, [&](int i) {
          ours[static_cast<std::size_t>(i)]->set_targets(tk, scene.dof_count());
          ours[static_cast<std::size_t>(i)]->step(substeps);
        });
      });
    }
    Result r;
    r.steps_per_s = static_cast<double>(control_steps * substeps * static_cast<unsigned>(worlds)) /
                    std::chrono::duration<double>(Clock::now() - t0).count();
    dt::WorldState s(model->dof_count(), model->body_count());
    ours[0]->read(s, false);
    r.object_z = s.object_pose[2];
    return r;
  };
  auto run_raw = [&](tbb::task_arena& arena) {
    for (mjData* d : raw) {
      mj_resetData(m, d);
      load_plugin_state(m, d, start_state);
    }
    const auto t0 = Clock::now();
    for (long k = 0; k < control_steps; ++k) {
      const double* tk = targets.data() + k * scene.dof_count();
      arena.execute([&] {
        tbb::parallel_for(0, worlds, [&](int i) {
          mjData* d = raw[static_cast<std::size_t>(i)];
          for (std::size_t a = 0; a < actuator.size(); ++a) d->ctrl[actuator[a]] = tk[a];
          for (unsigned s = 0; s < substeps; ++s) mj_step(m, d);
        });
      });
    }
    Result r;
    r.steps_per_s = static_cast<double>(control_steps * substeps * static_cast<unsigned>(worlds)) /
                    std::chrono::duration<double>(Clock::now() - t0).count();
    r.object_z = raw[0]->qpos[object_qpos + 2];
    return r;
  };

  std::printf("scene: %s + %s, %d worlds, %ld control steps x %u substeps, best of %d trials\n\n",
              e.physics->name.c_str(), e.hand_plugin->name.c_str(), worlds, control_steps, substeps, trials);
  std::printf("%-8s %18s %18s %8s %s\n", "threads", "dextrack steps/s", "raw MuJoCo steps/s", "ratio", "same result");
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    Result best_ours, best_raw;
    for (int t = 0; t < trials; ++t) {
      const Result o = run_ours(arena);  // also sets start_state for the raw run
      const Result r = run_raw(arena);
      if (o.steps_per_s > best_ours.steps_per_s) best_ours = o;
      if (r.steps_per_s > best_raw.steps_per_s) best_raw = r;
    }
    std::printf("%-8d %18.0f %18.0f %8.3f %s\n", threads, best_ours.steps_per_s, best_raw.steps_per_s,
                best_ours.steps_per_s / best_raw.steps_per_s, best_ours.object_z == best_raw.object_z ? "yes" : "NO");
  }
  for (mjData* d : raw) mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
