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
// A rerun that resumes what <run_dir> holds (finished mining tasks, stages, checkpoints) must run
// under the settings that made it: ConfigError listing the keys whose values differ from
// <run_dir>/config.yaml's, except those under a prefix in `free` (settings that change how fast
// it runs, or only what is evaluated). Nothing to check when there is no config.yaml yet.
void check_resumable(const std::string& run_dir, const ExperimentConfig& config, const std::vector<std::string>& free,
                     const std::string& what);
// The settings a resumed run may change: threads, where plugins are found, and the sections that
// other commands read (evaluation, deployment, generating and retargeting references).
inline const std::vector<std::string> kFreeOnResume = {"env.threads:", "plugins.search_path:", "eval.", "deploy.",
                                                       "simulate.", "generate.", "retarget."};
// A one-stage flywheel's rerun may also train longer and validate at another cadence: no later
// stage is built on its controller (in a flywheel of several stages it would change what they
// were drawn and mined with).
inline const std::vector<std::string> kFreeOnOneStageFlywheelResume = [] {
  std::vector<std::string> free = kFreeOnResume;
  free.insert(free.end(), {"train.iterations:", "train.eval_every:"});
  return free;
}();
// train --resume may do that too, and mine differently (train reads no mining settings).
inline const std::vector<std::string> kFreeOnTrainResume = [] {
  std::vector<std::string> free = kFreeOnOneStageFlywheelResume;
  free.insert(free.end(), {"track.", "homotopy.", "flywheel."});
  return free;
}();
// <run_dir>/metrics.json and metrics.txt (the table, a floor row under each split).
void write_run_metrics(RunOutputs& out, const EvalResult& result, const Experiment& experiment);

}  // namespace dt
