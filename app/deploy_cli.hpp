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

// `dextrack deploy --probe`: the robot plugin's first contact with its device (capability probe):
// it checks the adapter and that every motor answers, and prints how each is set up, writing and
// moving nothing. With dry_run, the plugin's stand-in. Returns 0; throws when a motor is missing.
int probe_command(const Experiment& experiment, const PluginHost& host, bool dry_run);

// `dextrack deploy --hold S`: the full bring-up (configure, activate: torque on where the hand is),
// then reads at deploy.rate_hz for S seconds and prints how far each joint drifted. The first
// test with force on; no controller, no command. Returns 0, or 3 when the robot went to its safe state.
int hold_command(const Experiment& experiment, const PluginHost& host, bool dry_run, double seconds);

}  // namespace dt::cli
