#include "core/evaluate.hpp"

#include <algorithm>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/tracking_env.hpp"

namespace dt {

void ReplayController::act(const double*, std::size_t worlds, std::size_t, double* actions, std::size_t dofs) {
  std::fill(actions, actions + worlds * dofs, 0.0);
}

ReferenceSet load_experiment_references(const Experiment& e) {
  const JointLimits limits{e.scene.dof_lower(), e.scene.dof_upper()};
  ReadOptions options;
  options.fps = 1.0 / (e.scene.timestep_s * e.scene.substeps);
  options.limits = &limits;
  options.expected_hand = e.hand.plugin_name;
  return read_references(e.config.references.path, options);
}

std::vector<const Reference*> select_splits(const ReferenceSet& refs, const ExperimentConfig& config) {
  std::vector<const Reference*> out;
  if (config.eval.splits.empty()) {
    for (const Reference& r : refs.sequences) out.push_back(&r);
    return out;
  }
  const std::vector<std::string> known = refs.split_names();
  for (const std::string& split : config.eval.splits) {
    if (std::find(known.begin(), known.end(), split) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ConfigError(config.where("eval.splits") + ": no split '" + split + "' in " + config.references.path +
                        " (it has: " + list + ")");
    }
    for (const Reference* r : refs.split(split)) out.push_back(r);
  }
  return out;
}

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
      if (record) result.trajectories[env.reference(w)->name] = {env.recorded_object(w), env.recorded_qpos(w),
                                                                    env.recorded_contacts(w)};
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
  std::vector<std::string> splits;
  for (const Reference* r : sequences)
    if (std::find(splits.begin(), splits.end(), r->split) == splits.end()) splits.push_back(r->split);
  for (const std::string& s : splits) result.splits.push_back(summarise(s, result.sequences));
  if (splits.size() > 1) result.splits.push_back(summarise("all", result.sequences));
  return result;
}

namespace {

std::string threshold_label(const SuccessThreshold& t) {
  std::ostringstream s;
  s << std::lround(100 * t.translation_m) << "cm-" << std::lround(t.rotation_rad * 180.0 / M_PI) << "deg-" << t.hand;
  return s.str();
}

}  // namespace

std::string metrics_json(const EvalResult& r, const Experiment& e) {
  nlohmann::json j;
  j["controller"] = r.controller;
  j["physics"] = e.physics->name;
  j["hand"] = e.hand.plugin_name;
  j["references"] = e.config.references.path;
  for (const SuccessThreshold& t : default_thresholds()) j["success_thresholds"].push_back(threshold_label(t));
  for (const SplitMetrics& s : r.splits) {
    auto& o = j["splits"][s.split];
    o["sequences"] = s.sequences;
    o["R_err_rad"] = s.rotation_error;
    o["T_err_cm"] = 100.0 * s.translation_error;
    o["E_wrist"] = s.wrist_error;
    o["E_finger"] = s.finger_error;
    o["success_percent"] = s.success_rate;
  }
  for (const SequenceMetrics& m : r.sequences) {
    nlohmann::json o;
    o["name"] = m.name;
    o["split"] = m.split;
    o["object"] = m.object;
    o["motion"] = m.motion;
    o["frames"] = m.frames;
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
  const auto& th = default_thresholds();
  out << "controller: " << r.controller << " (medians per split; success in %)\n";
  out << std::left << std::setw(7) << "split" << std::right << std::setw(6) << "seqs" << std::setw(9) << "R_err"
      << std::setw(11) << "T_err(cm)" << std::setw(9) << "E_wrist" << std::setw(10) << "E_finger";
  for (const auto& t : th) out << std::setw(20) << ("succ " + threshold_label(t));
  out << "\n" << std::fixed;
  for (const SplitMetrics& s : r.splits) {
    out << std::left << std::setw(7) << s.split << std::right << std::setw(6) << s.sequences << std::setprecision(4)
        << std::setw(9) << s.rotation_error << std::setprecision(2) << std::setw(11) << 100.0 * s.translation_error
        << std::setprecision(4) << std::setw(9) << s.wrist_error << std::setw(10) << s.finger_error
        << std::setprecision(2);
    for (double v : s.success_rate) out << std::setw(20) << v;
    out << "\n";
  }
}

}  // namespace dt
