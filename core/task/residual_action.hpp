// DexTrack's cumulative residual action, the one place it is computed:
//   delta_t = speed_scale * dt * clamp(a_t, -1, 1)
//   cum_t   = (1 - residual_decay) * cum_{t-1} + delta_t
//   target  = clamp(baseline[t+1] + cum_t, lower, upper)
// and then cum_t = target - baseline[t+1] (anti-windup: a residual pushing past a joint limit does
// not keep growing where it has no effect). The baseline is the kinematic reference, or a better
// trajectory when one is given. The expert label that reproduces a demonstration's targets is the
// inverse rule, expert_action(). DexTrack's rule has no decay: a pure integrator, under which a
// policy's constant bias b drifts the targets by speed_scale * dt * b every step without bound.
// A decay bounds that drift at speed_scale * dt * b / residual_decay, and the integrated
// exploration noise at std speed_scale * dt * sigma / sqrt(2 * residual_decay).
#pragma once

#include <cstddef>
#include <vector>

#include "core/config/config.hpp"

namespace dt {


class ResidualAction {
 public:
  ResidualAction(const ResidualActionConfig& config, double control_dt, std::vector<double> lower,
                 std::vector<double> upper);
  std::size_t dofs() const { return lower_.size(); }

  // Updates cum in place and writes the PD targets. Allocates nothing.
  void apply(const double* baseline_next, const double* action, double* cum, double* target) const;
  // The action that, from cum, produces `target` over `baseline_next` (not clamped to [-1, 1]).
  void expert_action(const double* baseline_next, const double* target, const double* cum, double* action) const;

 private:
  std::vector<double> step_;  // speed_scale * dt per DoF
  double keep_;               // 1 - residual_decay: the share of cum_{t-1} carried over
  std::vector<double> lower_, upper_;
};

}  // namespace dt
