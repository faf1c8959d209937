// What a stage leaves in its run directory, written in one place (staged, committed with the
// command's other outputs: common/run_outputs.hpp): the resolved config and the evaluation's metrics. The recorded rollouts are the
// viewer's (report/viewer.hpp: write_run_recording).
#pragma once

#include <string>

#include "core/common/run_outputs.hpp"
#include "core/config/config.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

// <run_dir>/config.yaml: the config the stage ran with, every key resolved.
void write_run_config(RunOutputs& out, const ExperimentConfig& config);
// <run_dir>/metrics.json and metrics.txt (the table, a floor row under each split).
void write_run_metrics(RunOutputs& out, const EvalResult& result, const Experiment& experiment);

}  // namespace dt
