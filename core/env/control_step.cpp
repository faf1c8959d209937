#include "core/env/control_step.hpp"

#include <algorithm>

namespace dt {

RewardTerms ControlStep::operator()(World& world, StepBuffers out, const Reference& ref, std::size_t next,
                                    const double* baseline_next, const double* action, bool contacts,
                                    std::chrono::steady_clock::duration* physics_time) const {
  const auto started = std::chrono::steady_clock::now();
  rule_.apply(baseline_next, action, out.cum, out.target);
  world.set_targets(out.target, ref.dofs);
  world.step(substeps_);
  world.read(out.state, contacts);
  if (physics_time) *physics_time += std::chrono::steady_clock::now() - started;
  points_.compute(out.state, out.tips, out.tip_rotations, out.palm);
  const RewardInput in{out.state.hand_qpos.data(), ref.qpos(next), ref.dofs, out.tips, points_.fingertips(), out.palm,
                       pose_from7(out.state.object_pose), ref.object_pose(next), ref.object_symmetry};
  return tracking_reward(reward_, in);
}

bool episode_over(const EnvConfig& env, std::size_t next, std::size_t frames, const MetricsAccumulator& metrics,
                  const RewardTerms& reward) {
  return next + 1 >= frames || metrics.lost() ||
         (env.early_termination && reward.object_error >= env.early_termination_distance);
}

double early_end_charge(double step_reward, std::size_t next, std::size_t frames) {
  const std::size_t unreached = next + 1 < frames ? frames - 1 - next : 0;
  return std::min(step_reward, 0.0) * static_cast<double>(unreached);
}

}  // namespace dt
