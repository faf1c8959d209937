// The tracking environment's control step (residual action + physics substeps + state read +
// reward + metrics + observation) against a raw MuJoCo loop doing only the physics (the same
// model, the same targets, the same start), in the same run, on 1 and 2 threads.
//
//   bench_env_step [config.yaml] [worlds] [trials]
#include <mujoco/mujoco.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "bench/mujoco_plugin_state.hpp"
#include "core/adapters/physics.hpp"
#include "core/config/config.hpp"
#include "core/env/tracking_env.hpp"
#include "core/references/reference_generator.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/setup/experiment.hpp"

namespace {

using Clock = std::chrono::steady_clock;


}  // namespace

int main(int argc, char** argv) {
  const std::string config_path = argc > 1 ? argv[1] : "configs/quickstart.yaml";
  const unsigned worlds = argc > 2 ? static_cast<unsigned>(std::stoi(argv[2])) : 16;
  const int trials = argc > 3 ? std::stoi(argv[3]) : 3;
  dt::ExperimentConfig config = dt::load_config(config_path);
  config.generate = dt::GenerateConfig{};
  config.generate.train = 0;
  config.generate.s1 = config.generate.s2 = config.generate.s3 = 0;
  config.generate.s0 = 1;
  config.generate.instances_seen = 1;
  config.generate.instances_novel = 1;
  config.generate.frames_min = config.generate.frames_max = 240;
  config.env.worlds = worlds;
  dt::PluginHost host;
  host.load_from(dt::plugin_search_path(config.plugins, config.source));
  const dt::Experiment base = dt::prepare_experiment(config, host);
  const dt::ReferenceSet refs = dt::generate_benchmark(base);
  const dt::Reference& ref = refs.sequences.front();
  const std::size_t D = ref.dofs;
  const long steps = static_cast<long>(ref.frames()) - 1;
  const unsigned substeps = base.scene.substeps;

  // The raw loop's model: the same scene compiled by the plugin, exported, loaded by MuJoCo.
  const dt::Scene scene = dt::build_scene(base.hand, config.scene, refs.object(ref.object_id), dt::Pose{});
  auto model = dt::PhysicsModel::compile(base.physics, scene);
  const std::string mjcf = (std::filesystem::temp_directory_path() / "dextrack_bench_env.xml").string();
  model->export_native(mjcf);
  char error[1000] = "";
  mjModel* m = mj_loadXML(mjcf.c_str(), nullptr, error, sizeof(error));
  if (!m) {
    std::fprintf(stderr, "%s\n", error);
    return 1;
  }
  std::vector<double> start;
  {
    auto w = model->create_world();
    std::vector<double> q(ref.qpos(0), ref.qpos(0) + D);
    double object[7];
    dt::pose_to7(ref.object_pose(0), object);
    w->reset(q, object);
    w->save(start);
  }
  std::vector<int> actuator(D);
  for (std::size_t d = 0; d < D; ++d) actuator[d] = mj_name2id(m, mjOBJ_ACTUATOR, ("dof" + std::to_string(d)).c_str());
  std::vector<mjData*> raw;
  for (unsigned i = 0; i < worlds; ++i) raw.push_back(mj_makeData(m));

  std::printf("%u worlds tracking %s (%ld control steps x %u substeps), replay actions, best of %d trials\n\n", worlds,
              ref.name.c_str(), steps, substeps, trials);
  std::printf("%-8s %22s %22s %8s %s\n", "threads", "env control steps/s", "raw control steps/s", "ratio", "same result");
  for (unsigned threads : {1u, 2u}) {
    dt::Experiment e = base;
    e.config.env.threads = threads;
    dt::TrackingEnv env(e, refs);
    tbb::task_arena arena(static_cast<int>(threads));
    std::vector<double> actions(worlds * D, 0.0);
    double best_env = 0, best_raw = 0;
    bool same = true;
    for (int t = 0; t < trials; ++t) {
      for (unsigned w = 0; w < worlds; ++w) env.reset(w, ref);
      auto t0 = Clock::now();
      for (long k = 0; k < steps; ++k) env.step(actions.data());
      best_env = std::max(best_env, static_cast<double>(steps * worlds) / std::chrono::duration<double>(Clock::now() - t0).count());

      for (mjData* d : raw) {
        mj_resetData(m, d);
        load_plugin_state(m, d, start);
      }
      t0 = Clock::now();
      for (long k = 0; k < steps; ++k) {
        const double* target = ref.qpos(static_cast<std::size_t>(k + 1));
        arena.execute([&] {
          tbb::parallel_for(0u, worlds, [&](unsigned i) {
            for (std::size_t a = 0; a < D; ++a) raw[i]->ctrl[actuator[a]] = target[a];
            for (unsigned s = 0; s < substeps; ++s) mj_step(m, raw[i]);
          });
        });
      }
      best_raw = std::max(best_raw, static_cast<double>(steps * worlds) / std::chrono::duration<double>(Clock::now() - t0).count());
      const int object_q = m->jnt_qposadr[m->body_jntadr[mj_name2id(m, mjOBJ_BODY, ("b" + std::to_string(scene.object_body) + "_object").c_str())]];
      same = same && env.state(0).object_pose[2] == raw[0]->qpos[object_q + 2];
    }
    std::printf("%-8u %22.0f %22.0f %8.3f %s\n", threads, best_env, best_raw, best_env / best_raw, same ? "yes" : "NO");
  }
  for (mjData* d : raw) mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
