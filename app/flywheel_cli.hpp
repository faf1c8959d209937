// `dextrack flywheel` with flywheel.stages: 3 — DexTrack's data flywheel (§3.3) as one run.
#pragma once

#include "core/experiment.hpp"
#include "core/plugin_host.hpp"

namespace dt::cli {

// Stage 1: flywheel.samples training references drawn uniformly, mined, the generalist trained on
// every training reference with their demonstrations. Stages 2 and 3: flywheel.later_samples drawn
// with probability proportional to the previous controller's object position error (references
// with a successful demonstration are not drawn again), mined on that controller's rollout
// (flywheel.prior); stage 2 then searches homotopy paths among them and trains the generator on
// the effective pairs (flywheel.homotopy), stage 3 asks the generator for parents among the
// demonstrated references for each one the prior-mining fails. Each stage retrains the generalist
// from scratch on the union of demonstrations (the best per reference) and evaluates it.
// Stage k lives in <run_dir>/stage<k>/; a rerun resumes: mined tasks are not mined again (one file
// per task), training continues from last.ckpt; the draws are deterministic, so a rerun draws the
// same references. Prints a table per stage. Returns the exit code.
int flywheel_stages_command(const Experiment& experiment, const PluginHost& host);

}  // namespace dt::cli
