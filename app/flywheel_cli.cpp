#include "flywheel_cli.hpp"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/generator.hpp"
#include "core/homotopy.hpp"
#include "core/learner.hpp"
#include "core/mining.hpp"
#include "core/progress.hpp"
#include "core/sampling_tracker.hpp"
#include "core/scene_builder.hpp"
#include "core/tracking_env.hpp"
#include "core/train.hpp"

namespace dt::cli {
namespace fs = std::filesystem;

namespace {

struct StageSummary {
  unsigned stage = 0;
  std::size_t sampled = 0, mined_successful = 0, union_size = 0, union_successful = 0, by_path = 0;
  double mean_reward = 0;
  EvalResult eval;
};

std::unique_ptr<Learner> load_stage_policy(const Experiment& e, const ReferenceSet& refs, const std::string& path) {
  const TrackingEnv probe(e, refs, 1);
  return load_policy(e, path, probe.observation_dim(), probe.dofs());
}

}  // namespace

int flywheel_stages_command(const Experiment& e, const PluginHost& host) {
  const FlywheelConfig& f = e.config.flywheel;
  const ReferenceSet refs = load_experiment_references(e);
  const fs::path run_dir(e.config.run_dir);
  fs::create_directories(run_dir);
  write_file_atomic((run_dir / "config.yaml").string(), to_yaml(e.config));
  if (e.config.track.tracker != "sampling")
    throw ConfigError(e.config.where("track.tracker") + ": the staged flywheel mines with the sampling tracker");
  const std::vector<const Reference*> pool = training_references(e, refs);
  std::map<std::string, std::size_t> index;  // training reference -> position in pool
  for (std::size_t i = 0; i < pool.size(); ++i) index[pool[i]->name] = i;
  std::map<std::string, Demonstration> demos;  // the union so far: the best per reference
  std::mt19937_64 rng(f.seed);
  std::vector<StageSummary> summaries;
  std::string previous_checkpoint;
  std::size_t rep_dim = 0;
  const std::vector<double> reps = task_representations(task_features(e, refs, pool), 8, &rep_dim);
  const auto rep_row = [&](std::size_t i) {
    return std::vector<double>(reps.begin() + static_cast<long>(i * rep_dim), reps.begin() + static_cast<long>((i + 1) * rep_dim));
  };

  for (unsigned k = 1; k <= f.stages; ++k) {
    const fs::path dir = run_dir / ("stage" + std::to_string(k));
    fs::create_directories(dir);
    StageSummary sum;
    sum.stage = k;
    // 1. Which references: uniform in stage 1, then weighted by the previous controller's T_err
    //    (references with a successful demonstration are not drawn again).
    std::vector<const Reference*> sampled;
    std::unique_ptr<Learner> prior_learner;
    std::unique_ptr<PolicyController> prior;
    if (k == 1) {
      std::vector<const Reference*> shuffled = pool;
      std::shuffle(shuffled.begin(), shuffled.end(), rng);
      shuffled.resize(std::min<std::size_t>(shuffled.size(), f.samples));
      sampled = shuffled;
    } else {
      prior_learner = load_stage_policy(e, refs, previous_checkpoint);
      prior = std::make_unique<PolicyController>(*prior_learner, "stage " + std::to_string(k - 1));
      const EvalResult on_train = evaluate(e, refs, pool, *prior, false, false);
      std::vector<double> weights(pool.size(), 0.0);
      for (const SequenceMetrics& m : on_train.sequences) {
        const std::size_t i = index.at(m.name);
        const auto it = demos.find(m.name);
        weights[i] = (it != demos.end() && it->second.success) ? 0.0 : std::max(m.translation_error, 1e-6);
      }
      for (std::size_t i : weighted_sample(weights, f.later_samples, rng)) sampled.push_back(pool[i]);
    }
    sum.sampled = sampled.size();
    // 2. Mine: one file per task (resumable), on the prior from stage 2 on.
    const MiningStage stage((dir / "mine").string(), e.hand.plugin_name, dof_names(e.hand));
    const bool use_prior = k > 1 && f.prior;
    {
      Progress progress("stage " + std::to_string(k) + ": mine" + (use_prior ? " (prior)" : ""), static_cast<long>(sampled.size()), "refs");
      long n = 0;
      for (const Reference* r : sampled) {
        if (!stage.done(r->name))
          stage.save(mine_with_prior(e, refs, *r, "sampling", use_prior ? prior.get() : nullptr, (dir / "rl").string()));
        progress.update(++n);
      }
      progress.finish();
    }
    std::vector<Demonstration> mined;
    for (const Reference* r : sampled) mined.push_back(stage.load(r->name));
    // 3. Homotopy: stage 2 searches paths among its tasks and trains the generator on them;
    //    stage 3 asks the generator for parents among the references already demonstrated.
    const fs::path generator_state = run_dir / "stage2" / "generator.state";
    if (f.homotopy && k == 2) {
      const HomotopyResult h = homotopy_search(e, refs, sampled, true, &mined);
      std::vector<double> parents, children;
      for (const HomotopyAttempt& a : h.attempts) {
        if (a.random || !a.effective) continue;
        const auto p = rep_row(index.at(sampled[a.parent]->name)), c = rep_row(index.at(sampled[a.child]->name));
        parents.insert(parents.end(), p.begin(), p.end());
        children.insert(children.end(), c.begin(), c.end());
      }
      const auto g = train_homotopy_generator(e, host.get(e.config.homotopy.generator, DT_KIND_GENERATOR),
                                              e.config.homotopy.seed, reps, rep_dim, parents, children);
      write_checkpoint_bytes(generator_state.string(), {{"generator", e.config.homotopy.generator}, {"dim", rep_dim},
                                                          {"seed", e.config.homotopy.seed},
                                                          {"options", e.config.homotopy.generator_options}},
                             g->save());
      for (std::size_t i = 0; i < sampled.size(); ++i) {
        sum.by_path += !mined[i].success && h.best[i].success;
        mined[i] = h.best[i];
      }
    } else if (f.homotopy && k == 3 && fs::exists(generator_state)) {
      Generator g(host.get(e.config.homotopy.generator, DT_KIND_GENERATOR), rep_dim, rep_dim, e.config.homotopy.seed,
                  e.config.homotopy.generator_options);
      std::string bytes;
      read_checkpoint(generator_state.string(), &bytes);
      g.load(bytes);
      const std::size_t M = e.config.homotopy.neighbours;
      Progress progress("stage 3: generator paths", static_cast<long>(sampled.size()), "refs");
      long n = 0;
      for (std::size_t i = 0; i < sampled.size(); ++i) {
        progress.update(++n);
        if (mined[i].success) continue;
        // Parents among the references with a successful demonstration.
        std::vector<bool> excluded(pool.size(), true);
        for (const auto& [name, d] : demos)
          if (d.success) excluded[index.at(name)] = false;
        const std::size_t child = index.at(sampled[i]->name);
        excluded[child] = true;
        for (const std::size_t j : propose_parents(g, reps, rep_dim, rep_row(child), M, excluded)) {
          const std::vector<double> baseline = transfer_result(demos.at(pool[j]->name), *pool[j], *sampled[i]);
          Demonstration d = track_sampling(e, refs, *sampled[i], baseline.data()).demonstration;
          d.tracker = "sampling+generator";
          if (better_demonstration(d, mined[i])) {
            sum.by_path += !mined[i].success && d.success;
            mined[i] = d;
          }
        }
      }
      progress.finish();
    }
    double reward = 0;
    for (const Demonstration& d : mined) {
      sum.mined_successful += d.success;
      reward += d.episode_reward;
      const auto it = demos.find(d.reference);
      if (it == demos.end() || better_demonstration(d, it->second)) demos[d.reference] = d;
    }
    sum.mean_reward = mined.empty() ? 0.0 : reward / static_cast<double>(mined.size());
    std::vector<Demonstration> all;
    for (const auto& [name, d] : demos) all.push_back(d), sum.union_successful += d.success;
    sum.union_size = all.size();
    const std::string demo_path = (dir / "demonstrations.h5").string();
    write_demonstrations(demo_path, e.hand.plugin_name, dof_names(e.hand), all);
    // 4. Train the generalist (from scratch) on every training reference, supervised by the union.
    const DemonstrationSet set = read_demonstrations(demo_path);
    TrainRun run;
    run.references = pool;
    run.validation = validation_references(e, refs);
    run.demonstrations = &set;
    run.run_dir = dir.string();
    run.resume = fs::exists(dir / "last.ckpt");
    run.label = "stage " + std::to_string(k) + ": train";
    const TrainResult trained = train_policy(e, refs, run);
    previous_checkpoint = trained.best_checkpoint;
    // 5. Evaluate on eval.splits.
    auto learner = load_stage_policy(e, refs, previous_checkpoint);
    PolicyController controller(*learner, "flywheel stage " + std::to_string(k));
    const std::vector<const Reference*> evaluated = select_splits(refs, e.config);
    sum.eval = evaluate(e, refs, evaluated, controller, false, true);
    write_file_atomic((dir / "metrics.json").string(), metrics_json(sum.eval, e));
    std::ostringstream t;
    print_metrics_table(sum.eval, t);
    write_file_atomic((dir / "metrics.txt").string(), t.str());
    std::cout << "stage " << k << ": " << sum.sampled << " references drawn, " << sum.mined_successful << " demonstrations successful ("
              << sum.by_path << " through a homotopy path), mean episode reward " << std::fixed << std::setprecision(1)
              << sum.mean_reward << "; " << sum.union_size << " demonstrations so far (" << sum.union_successful
              << " successful)\n" << t.str() << std::flush;
    summaries.push_back(std::move(sum));
  }
  // The table per stage.
  std::ostringstream table;
  table << std::left << std::setw(7) << "stage" << std::right << std::setw(7) << "drawn" << std::setw(7) << "succ" << std::setw(7)
        << "path" << std::setw(10) << "reward" << std::setw(7) << "demos";
  for (const SplitMetrics& s : summaries.front().eval.splits) table << std::setw(14) << (s.split + " succ%");
  table << std::setw(12) << "T_err(cm)" << "\n";
  nlohmann::json json;
  for (const StageSummary& s : summaries) {
    table << std::left << std::setw(7) << s.stage << std::right << std::setw(7) << s.sampled << std::setw(7) << s.mined_successful
          << std::setw(7) << s.by_path << std::setw(10) << std::fixed << std::setprecision(1) << s.mean_reward << std::setw(7)
          << s.union_size;
    for (const SplitMetrics& m : s.eval.splits)
      table << std::setw(14) << (std::to_string(static_cast<int>(std::lround(m.success_rate[0]))) + "/" +
                                 std::to_string(static_cast<int>(std::lround(m.success_rate[1]))));
    table << std::setw(12) << std::setprecision(2) << 100 * s.eval.splits.back().translation_error << "\n";
    json["stages"].push_back({{"stage", s.stage}, {"drawn", s.sampled}, {"successful", s.mined_successful},
                              {"through_paths", s.by_path}, {"mean_episode_reward", s.mean_reward},
                              {"demonstrations", s.union_size}, {"metrics", (run_dir / ("stage" + std::to_string(s.stage)) / "metrics.json").string()}});
  }
  // The static-object floor of the same sequences, the row every stage must clear.
  const std::vector<SplitMetrics>& floor = summaries.front().eval.floor;
  table << std::left << std::setw(7) << "floor" << std::right << std::setw(38) << "(object left at its first pose)";
  for (const SplitMetrics& m : floor)
    table << std::setw(14) << (std::to_string(static_cast<int>(std::lround(m.success_rate[0]))) + "/" +
                               std::to_string(static_cast<int>(std::lround(m.success_rate[1]))));
  if (!floor.empty()) table << std::setw(12) << std::setprecision(2) << 100 * floor.back().translation_error;
  table << "\n";
  write_file_atomic((run_dir / "flywheel.txt").string(), table.str());
  write_file_atomic((run_dir / "flywheel.json").string(), json.dump(2) + "\n");
  std::cout << table.str() << "(succ%: success at the two thresholds per split, of the stage's controller)\nresults in "
            << run_dir.string() << "/ (flywheel.txt, flywheel.json, stage*/: demonstrations.h5, best.ckpt, metrics.json)\n";
  return 0;
}

}  // namespace dt::cli
