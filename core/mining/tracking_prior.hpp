// The tracking prior (DexTrack §3.2): a trained generalist whose rollout of a reference is the
// baseline a per-trajectory tracker's residual sits on (mining.hpp: mine_with_prior).
#pragma once

#include <memory>

#include "core/learning/policy_controller.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// track.prior's generalist; null when track.prior is ''.
std::unique_ptr<LoadedPolicy> load_tracking_prior(const Experiment& experiment);

}  // namespace dt
