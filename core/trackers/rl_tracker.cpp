#include "core/trackers/rl_tracker.hpp"

#include <chrono>

#include "core/env/rollout.hpp"
#include "core/learning/policy_controller.hpp"
#include "core/learning/train.hpp"

namespace dt {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

Demonstration track_rl(const Experiment& e, const ReferenceSet& refs, const Reference& ref, const std::string& run_dir,
                       const std::vector<double>* baseline) {
  const auto started = std::chrono::steady_clock::now();
  Baselines baselines;
  if (baseline) baselines[ref.name] = *baseline;
  TrainRun run;
  run.baselines = baseline ? &baselines : nullptr;
  run.references = {&ref};
  run.validation = {&ref};
  run.run_dir = run_dir + "/" + ref.name;
  run.iterations = e.config.track.rl_iterations;
  run.label = "rl " + ref.name;
  const TrainResult trained = train_policy(e, refs, run);
  LoadedPolicy controller(e, trained.best_checkpoint, "policy");
  Demonstration demo = rollout_demonstration(e, refs, ref, controller, baseline);
  demo.tracker = "rl";
  demo.wall_s = seconds_since(started);
  return demo;
}

}  // namespace dt
