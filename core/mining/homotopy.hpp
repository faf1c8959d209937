// Homotopy paths (DexTrack §3.3): a reference the tracker cannot solve from its own reference may
// be solved from a neighbouring task's result, transferred as the baseline; such a neighbour is an
// effective parent, and following effective parents back gives a path T_K ... T_0 of ever easier
// tasks. Also the weighted draw of the flywheel's later stages.
//
// Task similarity (documented in README, "Homotopy"): each task is an object-geometry feature
// (the PointNet latent of `dextrack features` when env.object_features is on, otherwise the
// object's three radii of gyration, sorted) and a trajectory summary (object and wrist positions
// relative to their first frame at 16 evenly spaced times: 96 values). The distance of two tasks
// is |f_i - f_j| / s_f + |τ_i - τ_j| / s_τ, each term divided by its median over all pairs, so
// geometry and motion count alike whatever their units.
#pragma once

#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/common/collective.hpp"
#include "core/common/progress.hpp"
#include "core/common/statistics.hpp"
#include "core/data/demonstrations.hpp"
#include "core/data/reference.hpp"
#include "core/host/plugin_host.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

struct TaskFeature {
  std::vector<double> geometry;
  std::vector<double> trajectory;
};

constexpr std::size_t kTrajectorySamples = 16;

std::vector<TaskFeature> task_features(const Experiment& experiment, const ReferenceSet& references,
                                       const std::vector<const Reference*>& tasks);

class TaskDistance {
 public:
  explicit TaskDistance(std::vector<TaskFeature> features);
  double operator()(std::size_t i, std::size_t j) const;
  // The k nearest other tasks of task i, nearest first (ties by index).
  std::vector<std::size_t> neighbours(std::size_t i, std::size_t k) const;
  std::size_t size() const { return features_.size(); }

 private:
  std::vector<TaskFeature> features_;
  double geometry_scale_ = 1, trajectory_scale_ = 1;
};

// A parent's result as the child's baseline (frames x dofs): the parent's residual over its own
// reference (PD targets minus reference), in normalised time, added to the child's reference.
std::vector<double> transfer_result(const Demonstration& parent_result, const Reference& parent,
                                    const Reference& child);

// Follows parent links from `task` back to a root (-1): the path, task first. Stops at a cycle.
std::vector<std::size_t> backtrace(const std::vector<long>& parent, std::size_t task);

// Tracking jobs split over the ranks of `group` (job i on rank i mod R), each result passing
// through one file under <dir>/<round>/ (atomic; kept, so a rerun skips it), which every rank then
// reads in job order: all ranks get the same results. Alone, the jobs run here, nothing written.
class JobRunner {
 public:
  JobRunner(const Experiment& experiment, const Collective* group, std::string dir);
  // job(i) tracks job i (called on its rank only); every job's result, the same on every rank.
  std::vector<Demonstration> run(const std::string& round, std::size_t count,
                                 const std::function<Demonstration(std::size_t)>& job, Progress* progress) const;

 private:
  const Experiment& e_;
  const Collective* group_;
  std::string dir_;
  bool shared_;
};

struct HomotopyAttempt {
  std::size_t child = 0, parent = 0;
  unsigned iteration = 0;  // 1 .. K; random parents are tried in iteration 1
  bool random = false;     // a random other task, for comparison (never adopted)
  double episode_reward = 0;
  bool success = false;
  bool effective = false;  // better than the child's plain result
};

struct HomotopyResult {
  std::vector<const Reference*> tasks;
  std::vector<Demonstration> plain, best;  // per task: from its own reference; the best found
  std::vector<long> parent;                // the parent of the best result; -1: the plain one
  std::vector<unsigned> solved_at;         // iteration whose result solved it (0: plain; -1u: never)
  std::vector<HomotopyAttempt> attempts;
};

// The search with the sampling tracker (track.*): every task from its own reference; then K times,
// for every task not yet solved, each of its homotopy.neighbours nearest tasks' best result
// transferred as the baseline (a pair is retried only when the parent's best has changed); with
// homotopy.random_parents, as many random other tasks too in the first iteration.
// `base`: the tasks' first results, already mined (e.g. on a tracking prior); null = track each
// from its own reference.
//
// Across ranks (`group`, several): the tracking of each round (and of the plain results) is split,
// job i on rank i mod R, and every result passes through a file under `exchange_dir` (one per job,
// atomic), which every rank then reads in job order, so all ranks hold the same result. A rerun
// keeps the job files already there.
HomotopyResult homotopy_search(const Experiment& experiment, const ReferenceSet& references,
                               const std::vector<const Reference*>& tasks, bool show_progress = true,
                               const std::vector<Demonstration>* base = nullptr, const Collective* group = nullptr,
                               const std::string& exchange_dir = "");

// The generator's task representation: each feature block (geometry, trajectory) projected on its
// first `components` principal components over the task set, every value standardised;
// N x (2 components) (fewer when there are fewer tasks).
std::vector<double> task_representations(const std::vector<TaskFeature>& features, std::size_t components,
                                         std::size_t* dim);

class Generator;

// The task whose representation (`dim` values per task in `reps`) is nearest to x, skipping the
// excluded ones; reps.size() / dim when every task is excluded.
std::size_t nearest_task(const std::vector<double>& reps, std::size_t dim, const double* x, const std::vector<bool>& excluded);

// The homotopy generator (homotopy.generator*): trained on every task's representation, then on
// (child -> parent) pairs (examples: the parents' rows, conditions: the children's). `losses`
// (may be null) receives the unconditional and the conditional training loss.
std::unique_ptr<Generator> train_homotopy_generator(const Experiment& experiment, const std::shared_ptr<const Plugin>& plugin,
                                                    unsigned seed, const std::vector<double>& reps, std::size_t dim,
                                                    const std::vector<double>& parents,
                                                    const std::vector<double>& children, double* losses = nullptr);

// Up to `count` distinct tasks the generator proposes as parents for a task of representation
// `condition`: 4 x count samples, each mapped to the nearest task neither excluded nor proposed.
std::vector<std::size_t> propose_parents(Generator& generator, const std::vector<double>& reps, std::size_t dim,
                                         const std::vector<double>& condition, std::size_t count,
                                         std::vector<bool> excluded);

struct GeneratorReport {
  std::vector<HomotopyAttempt> attempts;  // parents it proposed, tried with their plain results
  std::vector<std::vector<std::size_t>> paths;  // recursive queries from each task the plain tracker fails
  std::size_t pairs = 0;                        // effective (child, parent) pairs it was fine-tuned on
  double loss_unconditional = 0, loss_conditional = 0;
};

// The homotopy generator (homotopy.generator) against the search: trained unconditionally on every
// task's representation, fine-tuned on the search's effective (child -> parent) pairs, it proposes
// homotopy.neighbours parents for each task the plain tracker fails; a proposal is mapped to the
// nearest real task (representation space), and tried like a first-round parent (its plain result
// transferred). Held out: two folds by task index, the model that proposes for a fold's children
// never saw their pairs. Also recursive queries (child -> proposed parent -> ...), up to
// homotopy.iterations steps or a task the plain tracker solves: paths without the search.
GeneratorReport evaluate_generator(const Experiment& experiment, const ReferenceSet& references,
                                   const HomotopyResult& search, const std::shared_ptr<const Plugin>& generator,
                                   bool show_progress = true);

}  // namespace dt
