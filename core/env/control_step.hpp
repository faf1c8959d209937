// One control step: the one rule the environment and the sampling tracker share. The residual
// action over the baseline's next frame gives the PD targets (residual_action.hpp); physics steps;
// the state is read; the hand points and the tracking reward against the reference's next frame
// follow (reward.hpp). episode_over() says when there is nothing left to track.
#pragma once

#include <Eigen/Geometry>
#include <chrono>

#include "core/adapters/physics.hpp"
#include "core/config/config.hpp"
#include "core/data/reference.hpp"
#include "core/env/hand_points.hpp"
#include "core/task/metrics.hpp"
#include "core/task/residual_action.hpp"
#include "core/task/reward.hpp"

namespace dt {

// What a step writes: the world's state, the residual and targets, the hand points. Caller-owned
// (sized once: a step allocates nothing).
struct StepBuffers {
  WorldState& state;
  double* cum;     // dofs: the cumulative residual, updated
  double* target;  // dofs: the PD targets sent
  Eigen::Vector3d* tips;
  Eigen::Quaterniond* tip_rotations;  // may be null
  Eigen::Vector3d& palm;
};

class ControlStep {
 public:
  ControlStep(const ResidualAction& rule, const HandPoints& points, const RewardConfig& reward, unsigned substeps)
      : rule_(rule), points_(points), reward_(reward), substeps_(substeps) {}

  // From frame next - 1 to `next` of `reference`; `baseline_next` is the baseline's frame `next`.
  // Contacts are read only when asked; physics_time (may be null) gains the engine's share.
  RewardTerms operator()(World& world, StepBuffers out, const Reference& reference, std::size_t next,
                         const double* baseline_next, const double* action, bool contacts = false,
                         std::chrono::steady_clock::duration* physics_time = nullptr) const;

 private:
  const ResidualAction& rule_;
  const HandPoints& points_;
  const RewardConfig& reward_;
  unsigned substeps_;
};

// After a step to frame `next` of a reference of `frames` frames: its end, an object that fell or
// diverged (metrics.lost()), or with env.early_termination an object error past
// env.early_termination_distance.
bool episode_over(const EnvConfig& env, std::size_t next, std::size_t frames, const MetricsAccumulator& metrics,
                  const RewardTerms& reward);

// What an episode that ends early at frame `next` is charged on its last step: that step's cost
// (never a gain) for each frame it will not reach. Every reward term is a cost, so without the
// charge an episode that loses its object early costs less than one that tracks to the end, and
// RL learns to drop the object. The sampling tracker needs none: it plays a lost sequence out.
double early_end_charge(double step_reward, std::size_t next, std::size_t frames);

}  // namespace dt
