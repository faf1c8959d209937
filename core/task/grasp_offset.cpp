#include "core/task/grasp_offset.hpp"

#include <algorithm>
#include <string>

#include "core/common/error.hpp"

namespace dt {

void grasp_offset_baseline(const ResidualActionConfig& c, const double* hand_qpos, std::size_t frames,
                           std::size_t dofs, std::vector<double>& out) {
  if (c.grasp_offset.size() != dofs)
    throw ConfigError("env.action.grasp_offset: expected " + std::to_string(dofs) +
                      " values (one per hand DoF, in its order), got " + std::to_string(c.grasp_offset.size()));
  out.assign(hand_qpos, hand_qpos + frames * dofs);
  const double first = c.grasp_offset_ramp[0], last = c.grasp_offset_ramp[1];
  for (std::size_t t = 0; t < frames; ++t) {
    const double x = static_cast<double>(t);
    const double w = last > first ? std::clamp((x - first) / (last - first), 0.0, 1.0) : (x >= last ? 1.0 : 0.0);
    for (std::size_t d = 0; d < dofs; ++d) out[t * dofs + d] += w * c.grasp_offset[d];
  }
}

}  // namespace dt
