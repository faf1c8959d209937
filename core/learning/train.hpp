// The training loop (`dextrack train`), the RL per-trajectory tracker and the controller that
// runs a trained policy. The host collects rollouts from the batched environment; the learner
// plugin updates from them. One loop serves both modes: a generalist (episodes sample many
// references) and a per-trajectory tracker (one reference).
//
// A run directory holds train.csv (one row per iteration, rewritten atomically), last.ckpt (every
// train.checkpoint_every iterations: learner state + the loop's counters, so --resume continues)
// and best.ckpt (the best validation so far: success rate, then median T_err). Beside train.csv,
// events.out.tfevents.dextrack holds the same curves for TensorBoard (step = transitions), and
// every row of train.csv ends with the run's provenance (seed, dextrack version, commit, plugins).
//
// Across ranks (TrainRun::group, mpirun): env.worlds is the experiment's total, and rank r steps
// worlds [r W, (r + 1) W) of it, W = env.worlds / ranks; the learner learns as one over all of
// them (capability collective), so R ranks give the run one rank gives, within floating-point
// reordering. Episode draws are per world, so they do not depend on how worlds are split. Each
// rank validates its share of the validation sequences; rank 0 alone writes the run directory, and
// the others wait for it at the end.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/adapters/learner.hpp"
#include "core/common/collective.hpp"
#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/learning/policy_controller.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

struct TrainRun {
  std::vector<const Reference*> references;  // episodes sample these uniformly
  std::vector<const Reference*> validation;  // evaluated every train.eval_every iterations
  const DemonstrationSet* demonstrations = nullptr;
  const Baselines* baselines = nullptr;  // residuals on these instead of the references (tracking prior)
  std::string run_dir;
  unsigned iterations = 0;  // 0 = train.iterations
  bool resume = false;
  bool show_progress = true;
  // Half the worlds step while the learner acts for the other half (the default); false: every
  // world acts, then every world steps (bench_train's baseline). The draws differ, not the method.
  bool hide_act = true;
  std::string label = "train";
  const Collective* group = nullptr;  // the ranks that train together (null: alone)
};

struct TrainResult {
  unsigned iterations = 0;
  unsigned resumed_at = 0;  // the iteration last.ckpt held (0: a fresh run)
  long transitions = 0;     // since the first iteration, resumed runs included
  double wall_s = 0;  // of this run
  double env_s = 0, physics_cpu_s = 0, env_cpu_s = 0, learner_s = 0;  // where the time went
  double act_s = 0;  // of learner_s, in the rollouts' act calls (the rest: updates)
  double reset_s = 0;               // of the loop's wall time, in episode resets
  std::size_t worlds_created = 0;  // by those resets (a world moved to an object with no spare)
  double best_success = -1, best_translation_error = 0;               // of the validation
  double best_reward = -std::numeric_limits<double>::infinity();    // that best.ckpt holds
  // The validation's mean reward per step before the first update and at the last validation
  // (NaN where not measured in this run, as after a resume).
  double start_validation_reward = std::numeric_limits<double>::quiet_NaN();
  double validation_reward = std::numeric_limits<double>::quiet_NaN();
  std::size_t supervised_references = 0;
  std::string best_checkpoint, last_checkpoint;
};

TrainResult train_policy(const Experiment& experiment, const ReferenceSet& references, const TrainRun& run);

// train.csv's columns that hold text, not numbers (the provenance: version, commit, plugins).
bool train_csv_text_column(const std::string& name);

// Whether a validation (success %, median T_err m, mean reward per step) beats the best so far in
// `best`, by train.select_by: success (ties by T_err) or reward.
bool better_validation(const std::string& select_by, double success, double translation_error, double reward,
                       const TrainResult& best);

// train.sequences, else train.split (one reference in mode tracker); train.validation_split's
// first validation_count. ConfigError naming the key when they hold nothing.
std::vector<const Reference*> training_references(const TrainConfig& train, const ConfigSource& source,
                                                  const ReferenceSet& references);
std::vector<const Reference*> validation_references(const TrainConfig& train, const ConfigSource& source,
                                                    const ReferenceSet& references);

// A new learner for the experiment's environment (learner.*), learning with `group` when given.
std::unique_ptr<Learner> make_learner(const Experiment& experiment, std::size_t observation_dim, std::size_t dofs,
                                      const Collective* group = nullptr);

// The worlds one rank of `group` steps: env.worlds / ranks (ConfigError naming env.worlds when the
// ranks do not divide it).
std::size_t worlds_per_rank(const EnvConfig& env, const ConfigSource& source, const Collective* group);

}  // namespace dt
