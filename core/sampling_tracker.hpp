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

#include "core/experiment.hpp"
#include "core/metrics.hpp"
#include "core/reference.hpp"

namespace dt {

struct Demonstration {
  std::string reference;
  std::size_t dofs = 0;
  std::vector<double> qpos;     // frames x dofs, achieved (frames 1 .. T-1)
  std::vector<double> object;   // frames x 7, achieved
  std::vector<double> targets;  // frames x dofs, the PD targets applied
  std::vector<double> actions;  // frames x dofs, residual actions in [-1, 1]
  std::vector<double> rewards;  // frames
  SequenceMetrics metrics;
  double episode_reward = 0;
  bool success = false;  // the first success threshold
};

struct TrackResult {
  Demonstration demonstration;
  double wall_s = 0;
  long physics_steps = 0;
};

// Tracks `reference` (baseline: the reference's own hand trajectory) with the experiment's
// track.* settings. Deterministic for a seed.
TrackResult track_sampling(const Experiment& experiment, const ReferenceSet& references, const Reference& reference);

// Demonstrations in HDF5 (schema dextrack.demonstrations v1, one group per reference), atomic.
void write_demonstrations(const std::string& path, const std::string& hand, const std::vector<std::string>& dof_names,
                          const std::vector<Demonstration>& demonstrations);

}  // namespace dt
