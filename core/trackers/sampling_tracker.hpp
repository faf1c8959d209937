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

#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"
#include "core/task/metrics.hpp"

namespace dt {


struct TrackResult {
  Demonstration demonstration;
  double wall_s = 0;
  long physics_steps = 0;
};

// Tracks `reference` with the experiment's track.* settings: the residual actions are optimised on
// top of `baseline` (frames x dofs PD targets: a tracking prior's rollout, a homotopy parent's
// transferred result; null = the reference's own hand trajectory). The reward is always the
// reference's. With track.restarts > 1, up to that many independent tries (the first draws from
// track.seed as a single try does), stopping at a success; the best is kept (better_demonstration)
// and its wall time is every try's. Deterministic for a seed.
TrackResult track_sampling(const Experiment& experiment, const ReferenceSet& references, const Reference& reference,
                           const double* baseline = nullptr);


}  // namespace dt
