// DexTrack's data flywheel (§3.3): stages 1..flywheel.stages as one algorithm, under one set of
// rules, with any tracker.
//
// Stage k draws training references: flywheel.samples uniformly in stage 1; from stage 2 on,
// flywheel.later_samples with probability proportional to the previous stage's controller's
// object position error (references with a successful demonstration are not drawn again). Each is
// mined with track.tracker: on track.prior's rollout in stage 1 when it is set, on the previous
// stage's controller from stage 2 on (flywheel.prior). With flywheel.homotopy (the sampling
// tracker), stage 2 also searches homotopy paths among its tasks and trains the generator on the
// effective pairs; stage 3 and later ask the generator for parents among the demonstrated
// references for each task whose mining failed. The best demonstration per reference is kept
// across stages; each stage trains the generalist from scratch on every training reference,
// supervised by that union, and evaluates its best checkpoint (chosen on the validation split) on
// eval.splits.
//
// A one-stage flywheel lives in <run_dir>, stage k of several in <run_dir>/stage<k>/. A rerun
// resumes: mined tasks are not mined again (one file per task under mine/), training continues
// from last.ckpt, and the draws are deterministic, so it draws the same references.
//
// Across ranks (FlywheelOptions::group, mpirun): every rank draws alike; task i of a stage is mined
// on rank i mod R, and the previous controller's evaluation for the draw, stage 2's homotopy
// search and the generator's transfers (stage 3 on) are split the same way; rank 0 alone trains
// the generator, writes the union and evaluates; all ranks train the generalist together
// (train.hpp). The run directory must be one folder for all ranks (a shared file system
// across machines). A killed rank ends the job (mpirun); a rerun resumes as above.
#pragma once

#include <functional>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/data/reference.hpp"
#include "core/host/plugin_host.hpp"
#include "core/learning/train.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

struct FlywheelStage {
  unsigned stage = 0;
  std::string dir;        // its run directory
  std::string tracker;    // what mined it ("sampling", "rl", "file" for demonstrations_from)
  bool on_prior = false;  // mined on a tracking prior's rollout
  std::size_t sampled = 0, mined = 0, mined_successful = 0, passing = 0, by_path = 0, union_size = 0, union_successful = 0;
  double mean_reward = 0, mining_s = 0;  // over the stage's mined demonstrations; their tracker time
  TrainResult trained;
  EvalResult eval;  // of the best checkpoint on eval.splits (the last stage's recorded)
};

struct FlywheelOptions {
  std::string demonstrations_from;  // stage 1 takes its demonstrations from this file instead of mining
  std::function<void(const FlywheelStage&)> on_stage;  // after each stage, on rank 0 (the CLI prints it)
  const Collective* group = nullptr;                   // the ranks that run it together (null: alone)
};

// Runs (or resumes) every stage; writes flywheel.txt and flywheel.json in <run_dir>. On ranks other
// than 0 the stages' statistics and evaluations are left empty.
std::vector<FlywheelStage> run_flywheel(const Experiment& experiment, const ReferenceSet& references,
                                        const PluginHost& host, const FlywheelOptions& options = {});

// One row per stage (drawn, successful, through paths, mean reward, demonstrations, success per
// split at both thresholds, T_err), then the static-object floor of the same sequences.
void print_flywheel_table(const std::vector<FlywheelStage>& stages, std::ostream& out);
nlohmann::json flywheel_json(const std::vector<FlywheelStage>& stages);

}  // namespace dt
