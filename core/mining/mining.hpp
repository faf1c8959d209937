// Mining demonstrations (DexTrack §3.2): per-trajectory tracking of chosen references, from the
// plain reference or on top of a tracking prior — the current generalist's rollout of the
// reference, whose PD targets become the baseline the tracker's residual is optimised on.
//
// A mining stage keeps one file per task (<dir>/tasks/<reference>.h5, written atomically), so an
// interrupted stage — a killed process, a dead MPI rank — resumes by skipping the tasks whose file
// is there; merging writes the stage's demonstrations file atomically from the task files.
#pragma once

#include <string>
#include <vector>

#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

// track.sequences by name, or the first track.count of track.split (ConfigError naming the key).
std::vector<const Reference*> select_track_references(const TrackConfig& track, const ConfigSource& source,
                                                      const ReferenceSet& references);

// The tracking prior: `prior`'s deterministic rollout of `reference`; frames x dofs PD targets,
// frame 0 = the reference's first frame. An episode that ended early keeps its last offset from the
// reference for the frames it did not reach.
std::vector<double> prior_baseline(const Experiment& experiment, const ReferenceSet& references,
                                   const Reference& reference, Controller& prior);

// One task: tracker "sampling" or "rl" (RL runs under <work_dir>/<reference>), on `baseline` when
// given. The demonstration's tracker field says "<tracker>" or "<tracker>+prior".
Demonstration mine_reference(const Experiment& experiment, const ReferenceSet& references, const Reference& reference,
                             const std::string& tracker, const std::vector<double>* baseline,
                             const std::string& work_dir);

// mine_reference on `prior`'s rollout (null: from the plain reference); wall_s includes the rollout.
Demonstration mine_with_prior(const Experiment& experiment, const ReferenceSet& references, const Reference& reference,
                              const std::string& tracker, Controller* prior, const std::string& work_dir);

class MiningStage {
 public:
  MiningStage(std::string dir, std::string hand, std::vector<std::string> dof_names);
  std::string task_file(const std::string& reference) const;
  bool done(const std::string& reference) const;  // its task file exists
  void save(const Demonstration& demonstration) const;
  Demonstration load(const std::string& reference) const;  // InputError naming a damaged task file
  // Every task's demonstration, in the given order, into `path` (atomic). Throws Error naming the
  // first task without a file.
  std::vector<Demonstration> merge(const std::vector<const Reference*>& tasks, const std::string& path) const;

 private:
  std::string dir_, hand_;
  std::vector<std::string> dof_names_;
};

}  // namespace dt
