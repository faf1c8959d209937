// Replaying demonstrations (`eval.controller: demonstration`): each demonstration's PD targets
// become its reference's baseline, so the zero residual sends exactly those targets, from the state
// the demonstration started in. That is what a policy that imitated it perfectly would do; with a
// finger offset, how close a policy's targets must come for the demonstration's result to hold.
#pragma once

#include <vector>

#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

// The sequences among `sequences` that `demonstrations` holds, in their order.
std::vector<const Reference*> demonstrated(const std::vector<const Reference*>& sequences,
                                           const DemonstrationSet& demonstrations);

// Baselines (frames x dofs) whose next frames are the demonstrations' targets; past a
// demonstration's end, the reference's own. Every finger target (the DoFs after the 6 of the wrist)
// is offset by a constant drawn from N(0, finger_offset_rad^2), per sequence and joint,
// deterministic for `seed`. Throws InputError where a demonstration's DoF count is not the
// reference's or it is longer than the reference.
Baselines demonstration_baselines(const std::vector<const Reference*>& sequences,
                                  const DemonstrationSet& demonstrations, double finger_offset_rad = 0.0,
                                  unsigned seed = 1);

}  // namespace dt
