// The RL per-trajectory tracker (DexTrack §3.2): PPO on a single reference, then its best
// policy's deterministic rollout as the demonstration.
#pragma once

#include <string>
#include <vector>

#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// The RL per-trajectory tracker: PPO on the one reference for track.rl_iterations iterations
// (run directory <run_dir>/<reference name>), then the best policy's deterministic rollout.
Demonstration track_rl(const Experiment& experiment, const ReferenceSet& references, const Reference& reference,
                       const std::string& run_dir, const std::vector<double>* baseline = nullptr);

}  // namespace dt
