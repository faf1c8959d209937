// `dextrack deploy`: the deployment loop (core/deploy.hpp) with its tables and files.
#pragma once

#include "core/host/plugin_host.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

namespace dt::cli {

// Deploys the controller on deploy.sequences; a dry run also evaluates it on the same sequences
// (the comparison) and sweeps perception noise, latency and dropout when deploy.sweep_* are set.
// Results in <run_dir>_deploy/. Returns the exit code: 0, or 3 when the robot went to its safe state.
int deploy_command(const Experiment& experiment, Controller& controller, const PluginHost& host, bool dry_run);

}  // namespace dt::cli
