// Demonstrations: a per-trajectory tracker's deterministic rollout of one reference, the expert
// data the generalist imitates. HDF5 schema dextrack.demonstrations v1, one group per reference
// (docs/reference-format.md). Frame k of the arrays is the state after control step k -> k + 1.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/task/metrics.hpp"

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
  std::string tracker;   // sampling | rl
  double wall_s = 0;     // what finding it took

  std::size_t frames() const { return rewards.size(); }
};

// The better of two demonstrations of one reference: success first, then the episode reward.
bool better_demonstration(const Demonstration& a, const Demonstration& b);

// How rough the residual actions are in time: the RMS of their frame-to-frame change over their
// RMS (sqrt(2) for white noise, 0 for constant actions; 0 when all are zero). Labels a policy can
// learn from a state are smooth in time where the state is.
double action_roughness(const Demonstration& demonstration);

// Atomic.
void write_demonstrations(const std::string& path, const std::string& hand, const std::vector<std::string>& dof_names,
                          const std::vector<Demonstration>& demonstrations);

struct DemonstrationSet {
  std::string hand;
  std::vector<std::string> dof_names;
  std::map<std::string, Demonstration> by_reference;
};

// Throws InputError naming the file, group and what is wrong.
DemonstrationSet read_demonstrations(const std::string& path);

}  // namespace dt
