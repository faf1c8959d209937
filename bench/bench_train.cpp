// End-to-end training throughput at the default sizes (32 worlds, horizon 32, PPO MLP 256-128-64,
// 213-value observation (no object features),
// 5 mini-epochs of 1024-row minibatches): transitions per second of `dextrack train`, with the
// split of the training thread's wall time between waiting for simulation (physics), observation/
// reward, the learner's act and update; three ways: on-policy without hiding act (every world
// acts, then every world steps), on-policy (the default) and with the update overlapped. The
// baseline, measured in the same run (before and after training, the faster counts), is the
// environment alone collecting the same transitions (replay). Half the worlds step while the
// learner acts for the other half, so the simulation row is only the physics act did not hide.
//
//   bench_train [config.yaml] [iterations]
//
// The learner runs on OpenBLAS: `env -u OPENBLAS_CORETYPE bench_train` measures the kernels it
// picks for this CPU, where an environment pins others (the last line says which ran).
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>

#include "core/common/blas_kernels.hpp"
#include "core/config/config.hpp"
#include "core/env/tracking_env.hpp"
#include "core/learning/train.hpp"
#include "core/references/reference_generator.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

int main(int argc, char** argv) {
  const std::string config_path = argc > 1 ? argv[1] : "configs/flywheel.yaml";
  const unsigned iterations = argc > 2 ? static_cast<unsigned>(std::stoi(argv[2])) : 30;
  dt::ExperimentConfig config = dt::load_config(config_path);
  config.generate = dt::GenerateConfig{};
  config.generate.train = 8;
  config.generate.s0 = config.generate.s1 = config.generate.s2 = config.generate.s3 = 1;
  config.generate.instances_seen = 2;
  config.generate.instances_novel = 1;
  config.train.eval_every = 1000000;  // no validation inside the measurement
  config.train.checkpoint_every = 1000000;
  config.train.iterations = iterations;
  config.env.object_features = false;  // the generated objects have no features file
  dt::PluginHost host;
  host.load_from(dt::plugin_search_path(config.plugins, config.source));
  const dt::Experiment e = dt::prepare_experiment(config, host);
  const dt::ReferenceSet refs = dt::generate_benchmark(e);

  // Baseline: the environment alone, the same number of transitions, replay actions; measured
  // before and after training (this machine's speed drifts), the faster counts.
  const std::vector<const dt::Reference*> train = refs.split("train");
  const long transitions = static_cast<long>(iterations) * static_cast<long>(config.env.worlds * config.train.horizon);
  const auto environment_alone = [&] {
    dt::TrackingEnv env(e, refs);
    const std::size_t B = env.worlds(), D = env.dofs();
    std::vector<double> zeros(B * D, 0.0);
    for (std::size_t w = 0; w < B; ++w) env.reset(w, *train[w % train.size()]);
    const auto t0 = std::chrono::steady_clock::now();
    for (long done = 0; done < transitions; done += static_cast<long>(B)) {
      env.step(zeros.data());
      for (std::size_t w = 0; w < B; ++w)
        if (env.done(w)) env.reset(w, *train[w % train.size()]);
    }
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const double env_before = environment_alone();

  // Training, strictly on-policy (the default) and with the update overlapped with the next rollout.
  const auto train_and_report = [&](const dt::Experiment& with, const char* label, bool hide_act = true) {
    dt::TrainRun run;
    run.hide_act = hide_act;
    run.references = train;
    run.run_dir = (std::filesystem::temp_directory_path() / "dextrack_bench_train").string();
    std::filesystem::remove_all(run.run_dir);
    run.show_progress = false;
    const dt::TrainResult r = dt::train_policy(with, refs, run);
    const double physics_wall = r.env_s * (r.env_cpu_s > 0 ? r.physics_cpu_s / r.env_cpu_s : 0.0);
    const double other = r.wall_s - r.env_s - r.learner_s - r.reset_s;
    std::printf("%s: %u iterations x %u worlds x %u steps = %ld transitions, learner %s {", label, iterations,
                config.env.worlds, config.train.horizon, r.transitions, with.learner->name.c_str());
    for (const auto& [k, v] : with.config.learner.options) std::printf(" %s: %s", k.c_str(), v.c_str());
    std::printf(" }\n");
    std::printf("%-34s %12s %10s\n", "", "seconds", "share");
    std::printf("%-34s %12.2f %9.1f%%\n", "simulation (physics), waited for", physics_wall, 100 * physics_wall / r.wall_s);
    std::printf("%-34s %12.2f %9.1f%%\n", "observation, reward, action rule", r.env_s - physics_wall,
                100 * (r.env_s - physics_wall) / r.wall_s);
    std::printf("%-34s %12.2f %9.1f%%\n", "learner act (sampling the actions)", r.act_s, 100 * r.act_s / r.wall_s);
    std::printf("%-34s %12.2f %9.1f%%\n", "learner update", r.learner_s - r.act_s,
                100 * (r.learner_s - r.act_s) / r.wall_s);
    const std::string resets = "episode resets (" + std::to_string(r.worlds_created) + " worlds created)";
    std::printf("%-34s %12.2f %9.1f%%\n", resets.c_str(), r.reset_s, 100 * r.reset_s / r.wall_s);
    std::printf("%-34s %12.2f %9.1f%%\n", "host (buffers, labels, checkpoint)", other, 100 * other / r.wall_s);
    std::printf("%-34s %12.2f\n\n", "total", r.wall_s);
    return static_cast<double>(r.transitions) / r.wall_s;
  };
  const double act_in_line = train_and_report(e, "on-policy, act not hidden (every world acts, then every world steps)", false);
  const double on_policy = train_and_report(e, "on-policy");
  dt::Experiment overlapped = e;
  overlapped.config.learner.options["overlap"] = "true";
  const double overlap = train_and_report(overlapped, "overlapped");
  const double env_after = environment_alone(), env_only = std::min(env_before, env_after);
  const double env_rate = static_cast<double>(transitions) / env_only;
  std::printf("environment alone %.0f transitions/s (the faster of %.0f before and %.0f after)\n", env_rate,
              static_cast<double>(transitions) / env_before, static_cast<double>(transitions) / env_after);
  std::printf("training on-policy, act not hidden %.0f transitions/s, ratio %.3f\n", act_in_line, act_in_line / env_rate);
  std::printf("training on-policy %.0f transitions/s, ratio %.3f; overlapped %.0f transitions/s, ratio %.3f\n", on_policy,
              on_policy / env_rate, overlap, overlap / env_rate);
  // The learner's speed depends on them (core/common/blas_kernels.hpp).
  const char* pinned = std::getenv("OPENBLAS_CORETYPE");
  std::printf("OpenBLAS kernels: %s (%s)\n", dt::blas_kernels(),
              pinned ? ("OPENBLAS_CORETYPE=" + std::string(pinned)).c_str() : "OpenBLAS's own choice for this CPU");
  return 0;
}
