#include "core/flywheel/flywheel.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <ostream>
#include <random>
#include <sstream>

#include "core/adapters/generator.hpp"
#include "core/common/run_outputs.hpp"
#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/common/statistics.hpp"
#include "core/data/checkpoint.hpp"
#include "core/data/demonstrations.hpp"
#include "core/learning/policy_controller.hpp"
#include "core/mining/homotopy.hpp"
#include "core/mining/mining.hpp"
#include "core/mining/tracking_prior.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/stages/run_dir.hpp"
#include "core/trackers/sampling_tracker.hpp"

namespace dt {
namespace fs = std::filesystem;

namespace {

// The training references, their positions, and each one's task representation (the homotopy
// generator's space).
struct Pool {
  std::vector<const Reference*> references;
  std::map<std::string, std::size_t> index;
  std::vector<double> reps;
  std::size_t rep_dim = 0;

  std::vector<double> rep(std::size_t i) const {
    return {reps.begin() + static_cast<long>(i * rep_dim), reps.begin() + static_cast<long>((i + 1) * rep_dim)};
  }
};

void check_rules(const Experiment& e) {
  const std::string& tracker = e.config.track.tracker;
  if (tracker != "sampling" && tracker != "rl")
    throw ConfigError(e.config.where("track.tracker") + ": the flywheel mines with one tracker: sampling or rl, not '" +
                      tracker + "'");
  if (e.config.flywheel.homotopy && e.config.flywheel.stages > 1 && tracker != "sampling")
    throw ConfigError(e.config.where("flywheel.homotopy") + ": homotopy paths are searched with the sampling tracker; "
                      "track.tracker is '" + tracker + "' (set flywheel.homotopy: false, or track.tracker: sampling)");
}

// Stage 1: uniform; later: proportional to the previous controller's T_err, demonstrated
// references excluded.
std::vector<const Reference*> draw(const Experiment& e, const ReferenceSet& refs, const Pool& pool, unsigned stage,
                                   Controller* previous, const std::map<std::string, Demonstration>& demos,
                                   std::mt19937_64& rng, const Collective* group) {
  const FlywheelConfig& f = e.config.flywheel;
  if (stage == 1) {
    std::vector<const Reference*> shuffled = pool.references;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    shuffled.resize(std::min<std::size_t>(shuffled.size(), f.samples));
    return shuffled;
  }
  // Each rank evaluates its share of the references; the weights are summed over the ranks.
  std::vector<const Reference*> share;
  for (std::size_t i = rank_of(group); i < pool.references.size(); i += ranks_of(group)) share.push_back(pool.references[i]);
  std::vector<double> weights(pool.references.size(), 0.0);
  if (!share.empty()) {
    const EvalResult on_share = evaluate(e, refs, share, *previous, false, false);
    for (const SequenceMetrics& m : on_share.sequences) {
      const auto it = demos.find(m.name);
      weights[pool.index.at(m.name)] = (it != demos.end() && it->second.success) ? 0.0 : std::max(m.translation_error, 1e-6);
    }
  }
  sum_over(group, weights.data(), weights.size());
  std::vector<const Reference*> sampled;
  for (std::size_t i : weighted_sample(weights, f.later_samples, rng)) sampled.push_back(pool.references[i]);
  return sampled;
}

// Stage 2: homotopy paths among the stage's tasks (split over the ranks, results exchanged under
// <stage>/homotopy); the generator learns the effective pairs (on rank 0, which writes it).
void search_paths(const Experiment& e, const ReferenceSet& refs, const PluginHost& host, const Pool& pool,
                  const std::vector<const Reference*>& sampled, const std::string& generator_state,
                  std::vector<Demonstration>& mined, FlywheelStage& stage, const Collective* group,
                  const std::string& exchange_dir) {
  const HomotopyResult h = homotopy_search(e, refs, sampled, true, &mined, group, exchange_dir);
  for (std::size_t i = 0; i < sampled.size(); ++i) {
    stage.by_path += !mined[i].success && h.best[i].success;
    mined[i] = h.best[i];
  }
  if (rank_of(group) != 0) return;
  std::vector<double> parents, children;
  for (const HomotopyAttempt& a : h.attempts) {
    if (a.random || !a.effective) continue;
    const auto p = pool.rep(pool.index.at(sampled[a.parent]->name)), c = pool.rep(pool.index.at(sampled[a.child]->name));
    parents.insert(parents.end(), p.begin(), p.end());
    children.insert(children.end(), c.begin(), c.end());
  }
  const HomotopyConfig& hc = e.config.homotopy;
  const auto g = train_homotopy_generator(e, host.get(hc.generator, DT_KIND_GENERATOR), hc.seed, pool.reps, pool.rep_dim,
                                          parents, children);
  write_checkpoint_bytes(generator_state,
                         {{"generator", hc.generator}, {"dim", pool.rep_dim}, {"seed", hc.seed}, {"options", hc.generator_options}},
                         g->save());
}

// Stage 3 and later: the generator's parents among the demonstrated references, for each task
// whose mining failed. Every rank asks the generator alike (the same proposals); the transfers are
// split over the ranks and exchanged under `exchange_dir`.
void generator_paths(const Experiment& e, const ReferenceSet& refs, const PluginHost& host, const Pool& pool,
                     const std::vector<const Reference*>& sampled, const std::string& generator_state,
                     const std::map<std::string, Demonstration>& demos, std::vector<Demonstration>& mined,
                     FlywheelStage& stage, const Collective* group, const std::string& exchange_dir) {
  const HomotopyConfig& hc = e.config.homotopy;
  Generator g(host.get(hc.generator, DT_KIND_GENERATOR), pool.rep_dim, pool.rep_dim, hc.seed, hc.generator_options);
  std::string bytes;
  read_checkpoint(generator_state, &bytes);
  g.load(bytes);
  struct Job {
    std::size_t task, parent;
  };
  std::vector<Job> jobs;
  std::vector<bool> excluded_base(pool.references.size(), true);
  for (const auto& [name, d] : demos)
    if (d.success) excluded_base[pool.index.at(name)] = false;
  for (std::size_t i = 0; i < sampled.size(); ++i) {
    if (mined[i].success) continue;
    std::vector<bool> excluded = excluded_base;
    const std::size_t child = pool.index.at(sampled[i]->name);
    excluded[child] = true;
    for (const std::size_t j : propose_parents(g, pool.reps, pool.rep_dim, pool.rep(child), hc.neighbours, excluded))
      jobs.push_back({i, j});
  }
  Progress progress("stage " + std::to_string(stage.stage) + ": generator paths", static_cast<long>(jobs.size()),
                    "transfers");
  const JobRunner runner(e, group, exchange_dir);
  const std::vector<Demonstration> results = runner.run(
      "generator", jobs.size(),
      [&](std::size_t k) {
        const Reference& parent = *pool.references[jobs[k].parent];
        const std::vector<double> baseline = transfer_result(demos.at(parent.name), parent, *sampled[jobs[k].task]);
        Demonstration d = track_sampling(e, refs, *sampled[jobs[k].task], baseline.data()).demonstration;
        d.tracker = "sampling+generator";
        return d;
      },
      rank_of(group) == 0 ? &progress : nullptr);
  if (rank_of(group) == 0) progress.finish();
  for (std::size_t k = 0; k < jobs.size(); ++k) {  // in the order one process would have tried them
    Demonstration& best = mined[jobs[k].task];
    if (better_demonstration(results[k], best)) {
      stage.by_path += !best.success && results[k].success;
      best = results[k];
    }
  }
}

std::string split_success(const SplitMetrics& m) {
  return std::to_string(static_cast<int>(std::lround(m.success_rate[0]))) + "/" +
         std::to_string(static_cast<int>(std::lround(m.success_rate[1])));
}

}  // namespace

std::vector<FlywheelStage> run_flywheel(const Experiment& e, const ReferenceSet& refs, const PluginHost& host,
                                        const FlywheelOptions& options) {
  check_rules(e);
  const FlywheelConfig& f = e.config.flywheel;
  const Collective* group = options.group;
  const unsigned rank = rank_of(group), ranks = ranks_of(group);
  const bool lead = rank == 0;  // searches paths, writes the union, evaluates
  const fs::path run_dir(e.config.run_dir);
  fs::create_directories(run_dir);
  check_resumable(run_dir.string(), e.config, f.stages == 1 ? kFreeOnOneStageFlywheelResume : kFreeOnResume, "flywheel");
  if (lead) {  // before the stages: a rerun resumes them under it
    RunOutputs out(run_dir);
    write_run_config(out, e.config);
    out.commit();
  }
  Pool pool;
  pool.references = training_references(e.config.train, e.config.source, refs);
  for (std::size_t i = 0; i < pool.references.size(); ++i) pool.index[pool.references[i]->name] = i;
  if (f.homotopy && f.stages > 1)
    pool.reps = task_representations(task_features(e, refs, pool.references), 8, &pool.rep_dim);
  const std::string generator_state = (run_dir / "stage2" / "generator.state").string();

  std::map<std::string, Demonstration> demos;  // the union so far: the best per reference
  std::mt19937_64 rng(f.seed);
  std::vector<FlywheelStage> stages;
  std::unique_ptr<LoadedPolicy> previous;  // the last stage's controller
  for (unsigned k = 1; k <= f.stages; ++k) {
    FlywheelStage stage;
    stage.stage = k;
    const fs::path dir = f.stages == 1 ? run_dir : run_dir / ("stage" + std::to_string(k));
    stage.dir = dir.string();
    fs::create_directories(dir);
    // 1. Draw.
    const std::vector<const Reference*> sampled = draw(e, refs, pool, k, previous.get(), demos, rng, group);
    stage.sampled = sampled.size();
    // 2. Mine: one file per task (resumable), on the tracking prior when there is one.
    std::vector<Demonstration> mined;
    if (k == 1 && !options.demonstrations_from.empty()) {
      stage.tracker = "file";
      for (const auto& [name, d] : read_demonstrations(options.demonstrations_from).by_reference) mined.push_back(d);
    } else {
      std::unique_ptr<LoadedPolicy> stage1_prior = k == 1 ? load_tracking_prior(e) : nullptr;
      Controller* prior = k == 1 ? stage1_prior.get() : f.prior ? previous.get() : nullptr;
      stage.tracker = e.config.track.tracker;
      stage.on_prior = prior != nullptr;
      const MiningStage mining((dir / "mine").string(), e.hand.plugin_name, dof_names(e.hand));
      std::vector<const Reference*> mine_here;  // task i on rank i mod R
      for (std::size_t i = rank; i < sampled.size(); i += ranks) mine_here.push_back(sampled[i]);
      Progress progress("stage " + std::to_string(k) + ": mine (" + stage.tracker + (prior ? " + prior" : "") +
                            (ranks > 1 ? ", rank " + std::to_string(rank) + "/" + std::to_string(ranks) : "") + ")",
                        static_cast<long>(mine_here.size()), "refs");
      long n = 0;
      for (const Reference* r : mine_here) {
        if (!mining.done(r->name))
          mining.save(mine_with_prior(e, refs, *r, e.config.track.tracker, prior, (dir / "rl").string()));
        progress.update(++n);
      }
      progress.finish();
      barrier_of(group);  // every task file is there
      for (const Reference* r : sampled) mined.push_back(mining.load(r->name));
    }
    // 3. Homotopy paths for what mining did not solve.
    if (f.homotopy && k == 2 && f.stages > 1)
      search_paths(e, refs, host, pool, sampled, generator_state, mined, stage, group, (dir / "homotopy").string());
    else if (f.homotopy && k >= 3 && fs::exists(generator_state))
      generator_paths(e, refs, host, pool, sampled, generator_state, demos, mined, stage, group,
                      (dir / "homotopy").string());
    // 4. The union: the best demonstration per reference.
    double reward = 0;
    for (const Demonstration& d : mined) {
      stage.mined_successful += d.success;
      stage.passing += d.episode_reward >= e.config.train.demonstration_threshold;
      stage.mining_s += d.wall_s;
      reward += d.episode_reward;
      const auto it = demos.find(d.reference);
      if (it == demos.end() || better_demonstration(d, it->second)) demos[d.reference] = d;
    }
    stage.mined = mined.size();
    stage.mean_reward = mined.empty() ? 0.0 : reward / static_cast<double>(mined.size());
    std::vector<Demonstration> all;
    for (const auto& [name, d] : demos) all.push_back(d), stage.union_successful += d.success;
    stage.union_size = all.size();
    const std::string demo_path = (dir / "demonstrations.h5").string();
    if (lead) write_demonstrations(demo_path, e.hand.plugin_name, dof_names(e.hand), all);
    barrier_of(group);
    // 5. Train the generalist from scratch on every training reference, supervised by the union.
    const DemonstrationSet set = read_demonstrations(demo_path);
    if (!lead) demos = set.by_reference;  // rank 0's union, with its paths
    TrainRun run;
    run.references = pool.references;
    run.validation = validation_references(e.config.train, e.config.source, refs);
    run.demonstrations = &set;
    run.run_dir = dir.string();
    run.resume = fs::exists(dir / "last.ckpt");
    run.label = "stage " + std::to_string(k) + ": train";
    run.group = group;
    stage.trained = train_policy(e, refs, run);
    // 6. Evaluate its best checkpoint on eval.splits (the last stage's rollouts recorded).
    previous = std::make_unique<LoadedPolicy>(e, stage.trained.best_checkpoint, "flywheel stage " + std::to_string(k));
    if (lead) {
      stage.eval = evaluate(e, refs, select_splits(refs, e.config.eval, e.config.source), *previous, /*record=*/k == f.stages, true);
      RunOutputs out(dir);
      write_run_metrics(out, stage.eval, e);
      out.commit();
      if (options.on_stage) options.on_stage(stage);
    }
    stages.push_back(std::move(stage));
  }
  if (!lead) return stages;
  std::ostringstream table;
  print_flywheel_table(stages, table);
  RunOutputs out(run_dir);
  out.write("flywheel.txt", table.str());
  out.write("flywheel.json", flywheel_json(stages).dump(2) + "\n");
  out.commit();
  return stages;
}

void print_flywheel_table(const std::vector<FlywheelStage>& stages, std::ostream& out) {
  if (stages.empty()) return;
  std::ostringstream table;
  table << std::left << std::setw(7) << "stage" << std::right << std::setw(7) << "drawn" << std::setw(7) << "succ"
        << std::setw(7) << "path" << std::setw(10) << "reward" << std::setw(7) << "demos";
  for (const SplitMetrics& s : stages.front().eval.splits) table << std::setw(14) << (s.split + " succ%");
  table << std::setw(12) << "T_err(cm)" << "\n";
  for (const FlywheelStage& s : stages) {
    table << std::left << std::setw(7) << s.stage << std::right << std::setw(7) << s.sampled << std::setw(7)
          << s.mined_successful << std::setw(7) << s.by_path << std::setw(10) << std::fixed << std::setprecision(1)
          << s.mean_reward << std::setw(7) << s.union_size;
    for (const SplitMetrics& m : s.eval.splits) table << std::setw(14) << split_success(m);
    table << std::setw(12) << std::setprecision(2) << 100 * s.eval.splits.back().translation_error << "\n";
  }
  // The static-object floor of the same sequences: the row every stage must clear.
  const std::vector<SplitMetrics>& floor = stages.front().eval.floor;
  table << std::left << std::setw(7) << "floor" << std::right << std::setw(38) << "(object left at its first pose)";
  for (const SplitMetrics& m : floor) table << std::setw(14) << split_success(m);
  if (!floor.empty()) table << std::setw(12) << std::setprecision(2) << 100 * floor.back().translation_error;
  table << "\n";
  out << table.str();
}

nlohmann::json flywheel_json(const std::vector<FlywheelStage>& stages) {
  nlohmann::json json;
  for (const FlywheelStage& s : stages)
    json["stages"].push_back({{"stage", s.stage}, {"drawn", s.sampled}, {"successful", s.mined_successful},
                              {"through_paths", s.by_path}, {"mean_episode_reward", s.mean_reward},
                              {"demonstrations", s.union_size},
                              {"metrics", (fs::path(s.dir) / "metrics.json").string()}});
  return json;
}

}  // namespace dt
