// The sampling-based per-trajectory tracker: receding-horizon MPPI over the residual action
// sequence (after MuJoCo MPC's predictive sampling and SPIDER). At every control step the current
// world state is saved; N candidate futures, each the plan plus Gaussian noise (candidate 0 is the
// plan itself), roll out H control steps in worlds restored from that state; the plan becomes the
// reward-weighted mean (softmax with temperature relative to the candidates' reward spread); its
// first action is applied; the plan shifts. The rollout is a demonstration: states, PD targets,
// residual actions (which are the expert labels: applying them reproduces the targets), rewards,
// metrics and success.
#pragma once

#include <string>
#include <vector>

#include "core/demonstrations.hpp"
#include "core/experiment.hpp"
#include "core/metrics.hpp"
#include "core/reference.hpp"

namespace dt {


struct TrackResult {
  Demonstration demonstration;
  double wall_s = 0;
  long physics_steps = 0;
};

// Tracks `reference` (baseline: the reference's own hand trajectory) with the experiment's
// track.* settings. Deterministic for a seed.
TrackResult track_sampling(const Experiment& experiment, const ReferenceSet& references, const Reference& reference);


}  // namespace dt
