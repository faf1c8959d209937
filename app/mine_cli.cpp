#include "mine_cli.hpp"

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/mining.hpp"
#include "core/progress.hpp"
#include "core/scene_builder.hpp"
#include "core/tracking_env.hpp"

namespace dt::cli {
namespace fs = std::filesystem;

Prior load_prior(const Experiment& e, const ReferenceSet& refs) {
  Prior p;
  if (e.config.track.prior.empty()) return p;
  const TrackingEnv probe(e, refs, 1);
  p.learner = load_policy(e, e.config.track.prior, probe.observation_dim(), probe.dofs());
  p.controller = std::make_unique<PolicyController>(*p.learner, "prior " + fs::path(e.config.track.prior).filename().string());
  return p;
}

std::vector<Demonstration> mine_all(const Experiment& e, const ReferenceSet& refs,
                                    const std::vector<const Reference*>& chosen, const std::string& tracker,
                                    Controller* prior, const std::string& work_dir) {
  std::vector<Demonstration> demos;
  Progress progress("mine (" + tracker + (prior ? " tracker + prior)" : " tracker)"), static_cast<long>(chosen.size()),
                    "refs");
  for (const Reference* r : chosen) {
    const auto started = std::chrono::steady_clock::now();
    std::vector<double> baseline;
    if (prior) baseline = prior_baseline(e, refs, *r, *prior);
    Demonstration d = mine_reference(e, refs, *r, tracker, prior ? &baseline : nullptr, work_dir);
    d.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();  // prior included
    demos.push_back(std::move(d));
    progress.update(static_cast<long>(demos.size()));
  }
  progress.finish();
  return demos;
}

int mine_command(const Experiment& e, const Ranks& ranks) {
  const ReferenceSet refs = load_experiment_references(e);
  const std::vector<const Reference*> tasks = select_track_references(e, refs);
  const std::string tracker = e.config.track.tracker;
  if (tracker == "both")
    throw ConfigError(e.config.where("track.tracker") + ": a mining stage uses one tracker: sampling or rl");
  const fs::path run_dir(e.config.run_dir);
  const MiningStage stage((run_dir / "mine").string(), e.hand.plugin_name, dof_names(e.hand));
  Prior prior = load_prior(e, refs);

  std::vector<const Reference*> mine_here;
  std::size_t already = 0;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(ranks.size())) != ranks.rank()) continue;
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
      const auto task_start = std::chrono::steady_clock::now();
      std::vector<double> baseline;
      if (prior) baseline = prior_baseline(e, refs, *r, *prior.controller);
      Demonstration d = mine_reference(e, refs, *r, tracker, prior ? &baseline : nullptr, (run_dir / "mine" / "rl").string());
      d.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - task_start).count();
      stage.save(d);  // atomic: a task is either mined or not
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
  write_file_atomic((run_dir / "config.yaml").string(), to_yaml(e.config));
  std::cout << std::setprecision(1) << "stage: " << all.size() << " tasks, " << succeeded << " succeeded, "
            << task_seconds / static_cast<double>(all.size()) << " s of mining per task; this run " << wall << " s on "
            << ranks.size() << " rank" << (ranks.size() > 1 ? "s" : "") << "; demonstrations in " << out << "\n";
  return 0;
}

}  // namespace dt::cli
