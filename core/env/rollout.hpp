// A controller's deterministic rollout of one reference in the environment, as a demonstration:
// how a tracking prior's baseline and the RL tracker's result are made.
#pragma once

#include <vector>

#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/env/controller.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// One deterministic rollout of `reference` with the controller, as a demonstration (the residuals
// on `baseline`, frames x dofs, when given).
Demonstration rollout_demonstration(const Experiment& experiment, const ReferenceSet& references,
                                    const Reference& reference, Controller& controller,
                                    const std::vector<double>* baseline = nullptr);

}  // namespace dt
