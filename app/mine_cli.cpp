#include "mine_cli.hpp"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/config/config.hpp"
#include "core/env/tracking_env.hpp"
#include "core/mining/homotopy.hpp"
#include "core/mining/mining.hpp"
#include "core/mining/tracking_prior.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/stages/run_dir.hpp"

namespace dt::cli {
namespace fs = std::filesystem;


std::vector<Demonstration> mine_all(const Experiment& e, const ReferenceSet& refs,
                                    const std::vector<const Reference*>& chosen, const std::string& tracker,
                                    Controller* prior, const std::string& work_dir) {
  std::vector<Demonstration> demos;
  Progress progress("mine (" + tracker + (prior ? " tracker + prior)" : " tracker)"), static_cast<long>(chosen.size()),
                    "refs");
  for (const Reference* r : chosen) {
    demos.push_back(mine_with_prior(e, refs, *r, tracker, prior, work_dir));
    progress.update(static_cast<long>(demos.size()));
  }
  progress.finish();
  return demos;
}

int mine_command(const Experiment& e, const Ranks& ranks) {
  const ReferenceSet refs = load_experiment_references(e);
  const std::vector<const Reference*> tasks = select_track_references(e.config.track, e.config.source, refs);
  const std::string tracker = e.config.track.tracker;
  if (tracker == "both")
    throw ConfigError(e.config.where("track.tracker") + ": a mining stage uses one tracker: sampling or rl");
  const fs::path run_dir(e.config.run_dir);
  const MiningStage stage((run_dir / "mine").string(), e.hand.plugin_name, dof_names(e.hand));
  const std::unique_ptr<LoadedPolicy> prior = load_tracking_prior(e);

  std::vector<const Reference*> mine_here;
  std::size_t already = 0;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (i % ranks.ranks() != ranks.rank()) continue;
    if (stage.done(tasks[i]->name)) ++already;
    else mine_here.push_back(tasks[i]);
  }
  std::cout << "rank " << ranks.rank() << "/" << ranks.size() << ": " << mine_here.size() << " tasks to mine, "
            << already << " already mined (" << tracker << " tracker" << (prior ? " + prior" : "") << ")" << std::endl;
  const auto started = std::chrono::steady_clock::now();
  Progress progress("mine rank " + std::to_string(ranks.rank()), static_cast<long>(mine_here.size()), "tasks");
  long done = 0;
  bool ok = true;
  try {
    for (const Reference* r : mine_here) {
      // Atomic: a task is either mined or not.
      stage.save(mine_with_prior(e, refs, *r, tracker, prior.get(), (run_dir / "mine" / "rl").string()));
      progress.update(++done);
    }
  } catch (const std::exception& error) {
    std::cerr << "rank " << ranks.rank() << ": " << error.what() << "\n";
    ok = false;
  }
  progress.finish();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::cout << std::fixed << std::setprecision(2) << "rank " << ranks.rank() << ": mined " << done << " tasks in " << wall
            << " s" << std::endl;
  const bool everyone = ranks.all(ok);
  const double slowest = ranks.max(wall);  // the stage took as long as its slowest rank
  if (ranks.rank() != 0) return everyone ? 0 : 2;
  if (!everyone) {
    std::cerr << "error: a rank failed; its finished tasks are kept in " << (run_dir / "mine" / "tasks").string()
              << ", rerun to mine the rest\n";
    return 2;
  }
  const std::string out = (run_dir / e.config.track.demonstrations).string();
  const std::vector<Demonstration> all = stage.merge(tasks, out);
  std::size_t succeeded = 0;
  double task_seconds = 0;
  for (const Demonstration& d : all) succeeded += d.success, task_seconds += d.wall_s;
  RunOutputs config_out(run_dir);
  write_run_config(config_out, e.config);
  config_out.commit();
  std::cout << std::setprecision(1) << "stage: " << all.size() << " tasks, " << succeeded << " succeeded, "
            << task_seconds / static_cast<double>(all.size()) << " s of mining per task; this run " << slowest << " s on "
            << ranks.size() << " rank" << (ranks.size() > 1 ? "s" : "") << "; demonstrations in " << out << "\n";
  return 0;
}

int homotopy_command(const Experiment& e, const PluginHost& host, const Ranks& ranks) {
  const ReferenceSet refs = load_experiment_references(e);
  const std::vector<const Reference*> tasks = select_track_references(e.config.track, e.config.source, refs);
  const auto started = std::chrono::steady_clock::now();
  const fs::path run_dir(e.config.run_dir);
  // Under mpirun the tracking is split over the ranks, the results exchanged (and a killed search
  // resumed) through <run_dir>/homotopy_jobs, removed once the search is done.
  const fs::path jobs = run_dir / "homotopy_jobs";
  const HomotopyResult r = homotopy_search(e, refs, tasks, true, nullptr, &ranks, jobs.string());
  ranks.barrier();
  if (ranks.rank() != 0) return 0;
  fs::remove_all(jobs);
  fs::create_directories(run_dir);
  std::ostringstream table;
  table << std::fixed << std::left << std::setw(32) << "task" << std::right << std::setw(14) << "plain T_err" << std::setw(6)
        << "ok" << std::setw(13) << "best T_err" << std::setw(6) << "ok" << std::setw(8) << "round" << "  path (task <- parent <- ...)\n";
  std::size_t plain_solved = 0, path_solved = 0;
  std::vector<std::string> only_by_path;
  nlohmann::json json;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const std::vector<std::size_t> path = backtrace(r.parent, i);
    std::string path_text;
    for (std::size_t k = 0; k < path.size(); ++k) path_text += (k ? " <- " : "") + tasks[path[k]]->name;
    const bool solved_by_path = !r.plain[i].success && r.best[i].success;
    plain_solved += r.plain[i].success;
    path_solved += solved_by_path;
    if (solved_by_path) only_by_path.push_back(tasks[i]->name);
    const unsigned round = r.solved_at[i];
    table << std::left << std::setw(32) << tasks[i]->name.substr(0, 31) << std::right << std::setprecision(2)
          << std::setw(11) << 100 * r.plain[i].metrics.translation_error << " cm" << std::setw(6)
          << (r.plain[i].success ? "yes" : "no") << std::setw(10) << 100 * r.best[i].metrics.translation_error << " cm"
          << std::setw(6) << (r.best[i].success ? "yes" : "no") << std::setw(8)
          << (round == static_cast<unsigned>(-1) ? "-" : std::to_string(round)) << "  " << (path.size() > 1 ? path_text : "-")
          << "\n";
    nlohmann::json names = nlohmann::json::array();
    for (std::size_t k : path) names.push_back(tasks[k]->name);
    json["tasks"].push_back({{"name", tasks[i]->name},
                             {"plain_success", r.plain[i].success},
                             {"plain_episode_reward", r.plain[i].episode_reward},
                             {"plain_T_err_cm", 100 * r.plain[i].metrics.translation_error},
                             {"best_success", r.best[i].success},
                             {"best_episode_reward", r.best[i].episode_reward},
                             {"best_T_err_cm", 100 * r.best[i].metrics.translation_error},
                             {"solved_at_round", round == static_cast<unsigned>(-1) ? -1 : static_cast<int>(round)},
                             {"path", names}});
  }
  std::size_t searched = 0, searched_effective = 0, random = 0, random_effective = 0, first_round = 0, first_effective = 0;
  for (const HomotopyAttempt& a : r.attempts) {
    (a.random ? random : searched) += 1;
    (a.random ? random_effective : searched_effective) += a.effective;
    if (!a.random && a.iteration == 1) first_round += 1, first_effective += a.effective;
    json["attempts"].push_back({{"child", tasks[a.child]->name}, {"parent", tasks[a.parent]->name}, {"round", a.iteration},
                                {"random", a.random}, {"episode_reward", a.episode_reward}, {"success", a.success},
                                {"effective", a.effective}});
  }
  const auto share = [](std::size_t n, std::size_t of) {
    std::ostringstream s;
    s << n << "/" << of << " (" << std::fixed << std::setprecision(1) << (of ? 100.0 * static_cast<double>(n) / static_cast<double>(of) : 0.0) << "%)";
    return s.str();
  };
  // The generator's proposals against the search's nearest and random parents (all first-round
  // transfers of plain results, held out by fold).
  std::size_t proposed = 0, proposed_effective = 0, random_first = 0, random_first_effective = 0;
  for (const HomotopyAttempt& a : r.attempts)
    if (a.random && a.iteration == 1) random_first += 1, random_first_effective += a.effective;
  std::ostringstream generator_text;
  if (!e.config.homotopy.generator.empty()) {
    const GeneratorReport g = evaluate_generator(e, refs, r, host.get(e.config.homotopy.generator, DT_KIND_GENERATOR));
    for (const HomotopyAttempt& a : g.attempts) {
      proposed += 1, proposed_effective += a.effective;
      json["generator_attempts"].push_back({{"child", tasks[a.child]->name}, {"parent", tasks[a.parent]->name},
                                            {"episode_reward", a.episode_reward}, {"success", a.success},
                                            {"effective", a.effective}});
    }
    generator_text << "generator " << e.config.homotopy.generator << ": fine-tuned on " << g.pairs
                   << " effective (child, parent) pairs over two held-out folds (losses " << std::setprecision(3) << g.loss_unconditional << " / "
                   << g.loss_conditional << ")\nrecursive generator paths (no search) from the tasks the plain tracker fails:\n";
    for (const auto& path : g.paths) {
      generator_text << "  ";
      for (std::size_t k = 0; k < path.size(); ++k)
        generator_text << (k ? " <- " : "") << tasks[path[k]]->name << (r.plain[path[k]].success ? " (solved)" : "");
      generator_text << "\n";
      nlohmann::json names = nlohmann::json::array();
      for (std::size_t k : path) names.push_back(tasks[k]->name);
      json["generator_paths"].push_back(names);
    }
    json["effective_share"]["generator"] = proposed ? static_cast<double>(proposed_effective) / static_cast<double>(proposed) : 0.0;
  }
  table << "\n" << tasks.size() << " tasks: the plain sampling tracker solves " << plain_solved << "; a homotopy path solves "
        << path_solved << " more";
  for (std::size_t k = 0; k < only_by_path.size(); ++k) table << (k ? ", " : ": ") << only_by_path[k];
  table << "\neffective parents (first round, plain results transferred): nearest " << share(first_effective, first_round)
        << ", random " << share(random_first_effective, random_first);
  if (!e.config.homotopy.generator.empty()) table << ", generator-proposed " << share(proposed_effective, proposed);
  table << "\nall rounds of the search: " << share(searched_effective, searched) << " effective\n" << generator_text.str()
        << std::setprecision(1) << "wall " << std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
        << " s\n";
  json["plain_solved"] = plain_solved;
  json["solved_only_by_path"] = only_by_path;
  json["effective_share"] = {{"searched", searched ? static_cast<double>(searched_effective) / static_cast<double>(searched) : 0.0},
                             {"searched_round_1", first_round ? static_cast<double>(first_effective) / static_cast<double>(first_round) : 0.0},
                             {"random", random ? static_cast<double>(random_effective) / static_cast<double>(random) : 0.0}};
  json["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  RunOutputs out(run_dir);  // committed together
  write_run_config(out, e.config);
  out.write("homotopy.json", json.dump(2) + "\n");
  out.write("homotopy.txt", table.str());
  write_demonstrations(out.stage(e.config.track.demonstrations), e.hand.plugin_name, dof_names(e.hand), r.best);
  out.commit();
  std::cout << table.str() << "results in " << run_dir.string() << "/ (homotopy.txt, homotopy.json, "
            << e.config.track.demonstrations << ": the best result of every task)\n";
  return 0;
}

}  // namespace dt::cli
