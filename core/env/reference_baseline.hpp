// The residual's default baseline for a reference (frames x dofs): where the environment aims the
// hand when no controller's rollout or demonstration is given. The reference's hand qpos, with
//   - env.action.grasp_offset ramped in (core/task/grasp_offset.hpp), and
//   - env.action.squeeze: each finger that touches the object in the reference driven that far
//     inside it (Retargeter::squeeze_targets), the change ramped in over the squeeze_frames frames
//     before the touch begins (a leading mean, so it also ramps out before the touch ends).
// A reference retargeted from a human capture rests the fingers on the object's surface; a PD hand
// aimed there grips with no force, and replay leaves the object where it lay. The squeeze is
// worked out from the reference's own geometry, so it serves a reference no demonstration saw.
#pragma once

#include <vector>

#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// Whether env.action sets anything that changes the baseline from the reference's qpos.
bool has_default_baseline(const ResidualActionConfig& c);

// `out` = the default baseline of `ref`, whose object is `object`. Throws ConfigError naming the
// key when the offset's length or the hand does not fit.
void default_baseline(const Experiment& e, const ObjectModel& object, const Reference& ref, std::vector<double>& out);

}  // namespace dt
