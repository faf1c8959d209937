// The callbacks the host hands to a plugin — a writer for its saved state, a collective's sum —
// in the convention of the ABI the plugin was built for: a dt_status from 1.9 (DT_OK = go on),
// nonzero = go on before (dt_abi.h, DT_ABI_STATUS_CALLBACKS). No exception reaches the plugin.
#pragma once

#include <dextrack/dt_abi.h>
#include <dextrack/dt_learner.h>

#include "core/host/plugin_host.hpp"

namespace dt {

using CollectiveSumFn = decltype(dt_collective::sum);

// Appends what it receives to the std::string* it is given as context.
dt_write_fn string_writer(const Plugin& plugin);
// Sums over the ranks of the const Collective* it is given as context.
CollectiveSumFn collective_sum(const Plugin& plugin);

}  // namespace dt
