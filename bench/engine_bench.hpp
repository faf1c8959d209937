// Shared driver of the Bullet and ODE stepping benchmarks: B worlds of the grasp_lift scene
// stepped through dextrack's host adapter and the plugin's C ABI, and — in the same run — the very
// same engine code called directly (the plugin's source compiled into the benchmark, no ABI, no
// adapter, no status checks), from the same state with the same targets, on 1 and 2 threads.
// Raw is "the engine loop": the plugin's own world (built from the same scene) stepped by hand.
#pragma once

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/adapters/physics.hpp"
#include "core/config/config.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/target_script.hpp"

// Raw must provide: static dt_physics_world* create(dt_physics_model*), destroy(world),
// reset(world, qpos), step(world, targets, substeps), object_z(world); and model(const dt_scene*).
template <class Raw>
int run_engine_bench(const char* engine, int argc, char** argv) {
  using Clock = std::chrono::steady_clock;
  const std::string config_path = argc > 1 ? argv[1] : "configs/grasp_lift.yaml";
  const int worlds = argc > 2 ? std::stoi(argv[2]) : 8;
  const int trials = argc > 3 ? std::stoi(argv[3]) : 3;
  dt::ExperimentConfig config = dt::load_config(config_path);
  config.plugins.physics = engine;
  dt::PluginHost host;
  host.load_from(dt::plugin_search_path(config.plugins, config.source));
  const dt::Experiment e = dt::prepare_experiment(config, host);
  const dt::Scene& scene = e.scene;
  const unsigned substeps = scene.substeps;
  const long steps = std::lround(config.simulate.duration_s / (scene.timestep_s * substeps));
  const std::size_t D = scene.dof_count();
  const dt::TargetScript script(config.simulate, scene);
  std::vector<double> targets(static_cast<std::size_t>(steps) * D);
  for (long k = 0; k < steps; ++k) script.targets(static_cast<double>(k) * scene.timestep_s * substeps, targets.data() + k * D);

  auto model = dt::PhysicsModel::compile(e.physics, scene);
  std::vector<std::unique_ptr<dt::World>> ours;
  for (int i = 0; i < worlds; ++i) ours.push_back(model->create_world());
  const dt::SceneView view(scene);
  dt_physics_model* raw_model = Raw::model(view.get());
  std::vector<dt_physics_world*> raw;
  for (int i = 0; i < worlds; ++i) raw.push_back(Raw::create(raw_model));

  std::printf("%s: %d worlds of %s, %ld control steps x %u substeps, best of %d trials\n\n", engine, worlds,
              config_path.c_str(), steps, substeps, trials);
  std::printf("%-8s %18s %18s %8s %s\n", "threads", "dextrack steps/s", "raw engine steps/s", "ratio", "same result");
  dt::WorldState state(scene.dof_count(), scene.bodies.size());
  for (int threads : {1, 2}) {
    tbb::task_arena arena(threads);
    double best_ours = 0, best_raw = 0;
    bool same = true;
    for (int t = 0; t < trials; ++t) {
      for (auto& w : ours) w->reset(scene.hand_initial_qpos);
      auto t0 = Clock::now();
      for (long k = 0; k < steps; ++k)
        arena.execute([&] {
          tbb::parallel_for(0, worlds, [&](int i) {
            ours[static_cast<std::size_t>(i)]->set_targets(targets.data() + k * D, D);
            ours[static_cast<std::size_t>(i)]->step(substeps);
          });
        });
      best_ours = std::max(best_ours, static_cast<double>(steps * substeps * static_cast<unsigned>(worlds)) /
                                          std::chrono::duration<double>(Clock::now() - t0).count());
      for (dt_physics_world* w : raw) Raw::reset(w, scene.hand_initial_qpos.data());
      t0 = Clock::now();
      for (long k = 0; k < steps; ++k)
        arena.execute([&] {
          tbb::parallel_for(0, worlds, [&](int i) { Raw::step(raw[static_cast<std::size_t>(i)], targets.data() + k * D, substeps); });
        });
      best_raw = std::max(best_raw, static_cast<double>(steps * substeps * static_cast<unsigned>(worlds)) /
                                        std::chrono::duration<double>(Clock::now() - t0).count());
      ours[0]->read(state, false);
      same = same && state.object_pose[2] == Raw::object_z(raw[0]);
    }
    std::printf("%-8d %18.0f %18.0f %8.3f %s\n", threads, best_ours, best_raw, best_ours / best_raw, same ? "yes" : "NO");
  }
  for (dt_physics_world* w : raw) Raw::destroy(w);
  delete raw_model;
  return 0;
}
