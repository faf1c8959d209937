// `dextrack export`: a trained policy leaves dextrack. Beside the policy file the learner writes
// (capability export), a JSON spec of what it takes and gives — every observation slice with its
// offset, size, meaning and units, and the residual action rule with its constants — and a check
// file of recorded observations with the actions dextrack acts with, so another program can
// rebuild the inputs and verify its runtime.
#pragma once

#include <string>

#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

struct ExportedPolicy {
  std::string policy, spec, check;  // the files written
  std::size_t samples = 0;
};

// Writes <out_dir>/policy.pt (format "torchscript"), policy.json and policy_check.h5 (`samples`
// observations recorded by running the policy on the experiment's evaluation sequences, and its
// actions). Throws InputError for a checkpoint that does not fit the experiment, PluginError when
// the learner cannot export that format.
ExportedPolicy export_policy(const Experiment& experiment, const ReferenceSet& references, const std::string& checkpoint,
                             const std::string& format, const std::string& out_dir, std::size_t samples = 100);

// `dextrack export-demos --format robomimic`: demonstrations in robomimic's HDF5 layout,
//   data/                     attrs total (samples), env_args (JSON: dextrack's env and its action rule)
//   data/demo_<i>/            attrs num_samples, reference, tracker, success
//     obs/<slice>, next_obs/<slice>   one dataset per observation slice (policy.json's names)
//     actions, rewards, dones
//   mask/<split>              the demo names of each split of their references
// The observations are those of the environment replaying each demonstration: every step's
// action is the expert label that reproduces the demonstration's PD target from the replay's own
// cumulative residual (as training labels them), so the actions are consistent with the
// observations' cumulative_residual; a replay ends where the environment ends the episode.
struct ExportedDemonstrations {
  std::string path;
  std::size_t demos = 0, samples = 0, observation_keys = 0;
  double worst_target_error = 0;  // replayed PD targets against the demonstrations' (rad or m)
};
ExportedDemonstrations export_demonstrations_robomimic(const Experiment& experiment, const ReferenceSet& references,
                                                       const DemonstrationSet& demonstrations, const std::string& path);

}  // namespace dt
