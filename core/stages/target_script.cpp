#include "core/stages/target_script.hpp"

#include <algorithm>

namespace dt {
namespace {

// 0 before, 1 after, smooth (zero velocity at both ends) in between.
double smooth(double t, double start, double duration) {
  if (duration <= 0) return t >= start ? 1.0 : 0.0;
  const double s = std::clamp((t - start) / duration, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

}  // namespace

TargetScript::TargetScript(const SimulateConfig& config, const Scene& scene)
    : kind_(config.script),
      grasp_(config.grasp),
      initial_(scene.hand_initial_qpos),
      lower_(scene.dof_lower()),
      upper_(scene.dof_upper()) {
  closed_ = initial_;
  for (std::size_t d = 6; d < initial_.size(); ++d)
    closed_[d] = grasp_.closed_fingers.empty() ? lower_[d] + grasp_.close_fraction * (upper_[d] - lower_[d])
                                               : grasp_.closed_fingers[d - 6];
}

void TargetScript::targets(double t, double* out) const {
  const std::size_t n = initial_.size();
  if (kind_ == "zero") {
    for (std::size_t d = 0; d < n; ++d) out[d] = std::clamp(0.0, lower_[d], upper_[d]);
    return;
  }
  for (std::size_t d = 0; d < n; ++d) out[d] = initial_[d];
  if (kind_ == "hold") return;
  // grasp_lift: approach, close, lift, hold.
  const double approach = smooth(t, 0.0, grasp_.approach_s);
  const double close = smooth(t, grasp_.approach_s, grasp_.close_s);
  const double lift = smooth(t, grasp_.approach_s + grasp_.close_s, grasp_.lift_s);
  for (std::size_t k = 0; k < 3; ++k) out[k] += approach * grasp_.approach_offset[k];
  out[2] += lift * grasp_.lift_height;
  for (std::size_t d = 6; d < n; ++d) out[d] = initial_[d] + close * (closed_[d] - initial_[d]);
  for (std::size_t d = 0; d < n; ++d) out[d] = std::clamp(out[d], lower_[d], upper_[d]);
}

}  // namespace dt
