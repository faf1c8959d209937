// `dextrack mine` (a mining stage, resumable, spread over MPI ranks) and `dextrack homotopy`.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/adapters/learner.hpp"
#include "core/data/demonstrations.hpp"
#include "core/host/plugin_host.hpp"
#include "core/learning/train.hpp"
#include "core/setup/experiment.hpp"
#include "mpi_ranks.hpp"

namespace dt::cli {

// Mines each reference with one tracker, from the plain reference or on the prior's rollout.
std::vector<Demonstration> mine_all(const Experiment& experiment, const ReferenceSet& references,
                                    const std::vector<const Reference*>& chosen, const std::string& tracker,
                                    Controller* prior, const std::string& work_dir);

// The tasks of track.* split across the ranks (task i on rank i mod R), one file per task under
// <run_dir>/mine/tasks (done ones skipped), then rank 0 merges them into
// <run_dir>/<track.demonstrations>. Returns the exit code.
int mine_command(const Experiment& experiment, const Ranks& ranks);

// The homotopy path search over track.* references (homotopy.*): which tasks only a path solves,
// their paths, and the share of searched vs random parents that are effective. Writes
// <run_dir>/homotopy.json, homotopy.txt and the best results as demonstrations. Under mpirun the
// tracking is split over the ranks; rank 0 evaluates the generator and writes.
int homotopy_command(const Experiment& experiment, const PluginHost& host, const Ranks& ranks);

}  // namespace dt::cli
