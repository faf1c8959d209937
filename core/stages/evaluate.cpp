#include "core/stages/evaluate.hpp"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/progress.hpp"
#include "core/env/tracking_env.hpp"
#include "core/setup/provenance.hpp"

namespace dt {

EvalResult evaluate(const Experiment& e, const ReferenceSet& refs, const std::vector<const Reference*>& sequences,
                    Controller& controller, bool record, bool show_progress, const Baselines* baselines) {
  const auto baseline_of = [&](const Reference& r) -> const double* {
    if (!baselines) return nullptr;
    const auto it = baselines->find(r.name);
    return it == baselines->end() ? nullptr : it->second.data();
  };
  TrackingEnv env(e, refs);
  env.set_recording(record);
  const std::size_t B = env.worlds(), D = env.dofs();
  std::vector<double> actions(B * D, 0.0);
  EvalResult result;
  result.controller = controller.name();
  std::size_t next = 0, finished = 0;
  std::vector<bool> busy(B, false);
  for (std::size_t w = 0; w < B && next < sequences.size(); ++w, ++next) {
    env.reset(w, *sequences[next], 0, baseline_of(*sequences[next]));
    busy[w] = true;
  }
  Progress progress("eval " + controller.name(), static_cast<long>(sequences.size()), "sequences");
  const auto report = [&](long n) {
    if (show_progress) progress.update(n);
  };
  while (finished < sequences.size()) {
    controller.act(env.observations(), B, env.observation_dim(), actions.data(), D);
    env.step(actions.data());
    for (std::size_t w = 0; w < B; ++w) {
      if (!busy[w] || !env.done(w)) continue;
      result.sequences.push_back(env.metrics(w));
      if (record)
        result.trajectories[env.reference(w)->name] = {env.recorded_object(w), env.recorded_qpos(w),
                                                       env.recorded_contacts(w), env.recorded_actions(w),
                                                       env.recorded_rewards(w)};
      ++finished;
      report(static_cast<long>(finished));
      busy[w] = next < sequences.size();
      if (busy[w]) {
        env.reset(w, *sequences[next], 0, baseline_of(*sequences[next]));
        ++next;
      }
    }
  }
  if (show_progress) progress.finish();
  // Keep the file order (sequence names) regardless of which world finished first.
  std::sort(result.sequences.begin(), result.sequences.end(),
            [](const SequenceMetrics& a, const SequenceMetrics& b) { return a.name < b.name; });
  result.splits = summarise_splits(sequences, result.sequences);
  result.floor = static_object_floor(sequences).splits;
  return result;
}

std::vector<SplitMetrics> summarise_splits(const std::vector<const Reference*>& sequences,
                                           const std::vector<SequenceMetrics>& metrics) {
  std::vector<std::string> splits;
  for (const Reference* r : sequences)
    if (std::find(splits.begin(), splits.end(), r->split) == splits.end()) splits.push_back(r->split);
  std::vector<SplitMetrics> out;
  for (const std::string& s : splits) out.push_back(summarise(s, metrics));
  // The summary row is "all", unless a split has that name (an importer's default): then "total".
  const bool taken = std::find(splits.begin(), splits.end(), "all") != splits.end();
  if (splits.size() > 1) out.push_back(summarise_every(taken ? "total" : "all", metrics));
  return out;
}

EvalResult static_object_floor(const std::vector<const Reference*>& sequences) {
  EvalResult r;
  r.controller = "floor (static object)";
  for (const Reference* ref : sequences) r.sequences.push_back(static_object_metrics(*ref, default_thresholds()));
  std::sort(r.sequences.begin(), r.sequences.end(),
            [](const SequenceMetrics& a, const SequenceMetrics& b) { return a.name < b.name; });
  r.splits = summarise_splits(sequences, r.sequences);
  r.floor = r.splits;
  return r;
}

namespace {

nlohmann::json split_json(const SplitMetrics& s) {
  nlohmann::json o;
  o["sequences"] = s.sequences;
  o["ended_early"] = {{"terminated", s.terminated}, {"fell", s.fell}, {"diverged", s.diverged}};
  o["R_err_rad"] = s.rotation_error;
  o["T_err_cm"] = 100.0 * s.translation_error;
  o["E_wrist"] = s.wrist_error;
  o["E_finger"] = s.finger_error;
  o["success_percent"] = s.success_rate;
  return o;
}

void print_row(std::ostream& out, const std::string& split, const std::string& method, const SplitMetrics& s) {
  out << std::left << std::setw(7) << split << std::setw(10) << method << std::right << std::setw(5) << s.sequences
      << std::setw(6) << s.ended_early() << std::setprecision(4) << std::setw(9) << s.rotation_error
      << std::setprecision(2) << std::setw(11) << 100.0 * s.translation_error << std::setprecision(4) << std::setw(9)
      << s.wrist_error << std::setw(10) << s.finger_error << std::setprecision(2);
  for (double v : s.success_rate) out << std::setw(20) << v;
  out << "\n";
}

}  // namespace

std::string metrics_json(const EvalResult& r, const Experiment& e) {
  nlohmann::json j;
  j["provenance"] = provenance(e);
  j["controller"] = r.controller;
  if (e.config.eval.controller == "policy")
    j["checkpoint"] = std::filesystem::absolute(policy_checkpoint(e.config)).string();
  j["physics"] = e.physics->name;
  j["hand"] = e.hand.plugin_name;
  j["references"] = e.config.references.path;
  for (const SuccessThreshold& t : default_thresholds()) j["success_thresholds"].push_back(threshold_label(t));
  for (const SplitMetrics& s : r.splits) j["splits"][s.split] = split_json(s);
  // The static-object floor of the same sequences: what leaving the object on the table scores.
  for (const SplitMetrics& s : r.floor) j["floor"][s.split] = split_json(s);
  for (const SequenceMetrics& m : r.sequences) {
    nlohmann::json o;
    o["name"] = m.name;
    o["split"] = m.split;
    o["object"] = m.object;
    o["motion"] = m.motion;
    o["frames"] = m.frames;
    o["tracked_frames"] = m.tracked_frames;
    o["outcome"] = outcome_name(m.outcome);
    o["R_err_rad"] = m.rotation_error;
    o["T_err_cm"] = 100.0 * m.translation_error;
    o["E_wrist"] = m.wrist_error;
    o["E_finger"] = m.finger_error;
    o["success"] = m.success;
    j["sequences"].push_back(o);
  }
  return j.dump(2) + "\n";
}

void print_metrics_table(const EvalResult& r, std::ostream& out) {
  out << "controller: " << r.controller
      << " (medians per split; success in %; floor: the object left at its first pose, the hand on the reference;"
         " ended: sequences that ended early (terminated, fell, diverged), each a failure)\n";
  out << std::left << std::setw(7) << "split" << std::setw(10) << "method" << std::right << std::setw(5) << "seqs"
      << std::setw(6) << "ended" << std::setw(9) << "R_err" << std::setw(11) << "T_err(cm)" << std::setw(9) << "E_wrist"
      << std::setw(10) << "E_finger";
  for (const auto& t : default_thresholds()) out << std::setw(20) << ("succ " + threshold_label(t));
  out << "\n" << std::fixed;
  const std::string name = r.controller == "demonstration" ? "demo" : r.controller.size() <= 9 ? r.controller : "policy";
  for (const SplitMetrics& s : r.splits) {
    print_row(out, s.split, name, s);
    for (const SplitMetrics& f : r.floor)
      if (f.split == s.split) print_row(out, "", "floor", f);
  }
}

}  // namespace dt
