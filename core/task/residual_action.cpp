#include "core/task/residual_action.hpp"

#include <algorithm>

namespace dt {

ResidualAction::ResidualAction(const ResidualActionConfig& config, double control_dt, std::vector<double> lower,
                               std::vector<double> upper)
    : keep_(1.0 - config.residual_decay), lower_(std::move(lower)), upper_(std::move(upper)) {
  for (std::size_t d = 0; d < lower_.size(); ++d) {
    const double speed = d < 3 ? config.wrist_translation_speed : d < 6 ? config.wrist_rotation_speed : config.finger_speed;
    step_.push_back(speed * control_dt);
  }
}

void ResidualAction::apply(const double* baseline_next, const double* action, double* cum, double* target) const {
  for (std::size_t d = 0; d < step_.size(); ++d) {
    cum[d] = keep_ * cum[d] + step_[d] * std::clamp(action[d], -1.0, 1.0);
    target[d] = std::clamp(baseline_next[d] + cum[d], lower_[d], upper_[d]);
    cum[d] = target[d] - baseline_next[d];
  }
}

void ResidualAction::expert_action(const double* baseline_next, const double* target, const double* cum,
                                   double* action) const {
  for (std::size_t d = 0; d < step_.size(); ++d) action[d] = ((target[d] - baseline_next[d]) - keep_ * cum[d]) / step_[d];
}

}  // namespace dt
