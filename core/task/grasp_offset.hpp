// A constant offset of the hand's targets, ramped in over the grasp's closing: the residual's
// baseline becomes reference + w(t) * offset, w rising linearly from 0 at the ramp's first frame
// to 1 at its last. Retargeted human references rest the fingertips on the object without
// squeezing it, so replay leaves the object where it lay; the successful demonstrations squeeze
// (their finger targets 0.3-1 rad inside the object) and push the wrist down. Their mean
// (tools/demo_offsets.py), replayed this way open loop, passes where replay passes nothing
// (README, "What the demonstrations add to a retargeted reference: a grasp offset"). The policy's residual then corrects a grasp rather than builds one.
#pragma once

#include <cstddef>
#include <vector>

#include "core/config/config.hpp"

namespace dt {

// Whether env.action.grasp_offset is set (non-empty).
inline bool has_grasp_offset(const ResidualActionConfig& c) { return !c.grasp_offset.empty(); }

// `out` (frames x dofs) = the reference's hand qpos with the ramped offset added. Throws
// ConfigError when the offset's length is not `dofs`.
void grasp_offset_baseline(const ResidualActionConfig& c, const double* hand_qpos, std::size_t frames,
                           std::size_t dofs, std::vector<double>& out);

}  // namespace dt
