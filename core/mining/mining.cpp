#include "core/mining/mining.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "core/common/error.hpp"
#include "core/env/rollout.hpp"
#include "core/env/tracking_env.hpp"
#include "core/learning/train.hpp"
#include "core/setup/experiment_references.hpp"
#include "core/trackers/rl_tracker.hpp"
#include "core/trackers/sampling_tracker.hpp"

namespace dt {
namespace fs = std::filesystem;

std::vector<const Reference*> select_track_references(const TrackConfig& tc, const ConfigSource& source,
                                                      const ReferenceSet& refs) {
  std::vector<const Reference*> chosen = sequences_named(refs, tc.sequences, source.where("track.sequences"));
  if (chosen.empty())
    for (const Reference* r : refs.split(tc.split))
      if (chosen.size() < tc.count) chosen.push_back(r);
  if (chosen.empty()) throw ConfigError(source.where("track.split") + ": no sequence in split '" + tc.split + "'");
  return chosen;
}

std::vector<double> prior_baseline(const Experiment& e, const ReferenceSet& refs, const Reference& ref, Controller& prior) {
  const Demonstration rollout = rollout_demonstration(e, refs, ref, prior);
  const std::size_t D = ref.dofs, T = ref.frames(), reached = rollout.frames();
  std::vector<double> baseline(T * D);
  std::copy(ref.qpos(0), ref.qpos(0) + D, baseline.begin());
  std::copy(rollout.targets.begin(), rollout.targets.end(), baseline.begin() + static_cast<long>(D));
  for (std::size_t t = reached + 1; t < T; ++t)
    for (std::size_t d = 0; d < D; ++d)
      baseline[t * D + d] = ref.qpos(t)[d] + (baseline[reached * D + d] - ref.qpos(reached)[d]);
  return baseline;
}

Demonstration mine_reference(const Experiment& e, const ReferenceSet& refs, const Reference& ref,
                             const std::string& tracker, const std::vector<double>* baseline,
                             const std::string& work_dir) {
  Demonstration d;
  if (tracker == "rl") {
    d = track_rl(e, refs, ref, work_dir, baseline);
  } else if (tracker == "sampling") {
    d = track_sampling(e, refs, ref, baseline ? baseline->data() : nullptr).demonstration;
  } else {
    throw ConfigError(e.config.where("track.tracker") + ": unknown tracker '" + tracker + "'");
  }
  d.tracker = tracker + (baseline ? "+prior" : "");
  return d;
}

Demonstration mine_with_prior(const Experiment& e, const ReferenceSet& refs, const Reference& ref,
                              const std::string& tracker, Controller* prior, const std::string& work_dir) {
  const auto started = std::chrono::steady_clock::now();
  std::vector<double> baseline;
  if (prior) baseline = prior_baseline(e, refs, ref, *prior);
  Demonstration d = mine_reference(e, refs, ref, tracker, prior ? &baseline : nullptr, work_dir);
  d.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return d;
}

MiningStage::MiningStage(std::string dir, std::string hand, std::vector<std::string> dof_names)
    : dir_(std::move(dir)), hand_(std::move(hand)), dof_names_(std::move(dof_names)) {
  fs::create_directories(fs::path(dir_) / "tasks");
}

std::string MiningStage::task_file(const std::string& reference) const {
  return (fs::path(dir_) / "tasks" / (reference + ".h5")).string();
}

bool MiningStage::done(const std::string& reference) const { return fs::exists(task_file(reference)); }

void MiningStage::save(const Demonstration& d) const { write_demonstrations(task_file(d.reference), hand_, dof_names_, {d}); }

Demonstration MiningStage::load(const std::string& reference) const {
  const std::string path = task_file(reference);
  DemonstrationSet set = read_demonstrations(path);
  const auto it = set.by_reference.find(reference);
  if (it == set.by_reference.end()) throw InputError(path + ": holds no demonstration of '" + reference + "'");
  return it->second;
}

std::vector<Demonstration> MiningStage::merge(const std::vector<const Reference*>& tasks, const std::string& path) const {
  std::vector<Demonstration> all;
  for (const Reference* r : tasks) {
    if (!done(r->name)) throw Error("mining stage " + dir_ + ": task '" + r->name + "' is not mined yet (rerun to finish it)");
    all.push_back(load(r->name));
  }
  write_demonstrations(path, hand_, dof_names_, all);
  return all;
}

}  // namespace dt
