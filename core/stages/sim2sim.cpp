#include "core/stages/sim2sim.hpp"

#include <algorithm>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>

#include "core/common/error.hpp"
#include "core/common/statistics.hpp"
#include "core/setup/experiment.hpp"

namespace dt {
namespace {

Divergence compare(const std::string& name, const std::string& a, const std::string& b, const Trajectory& ta,
                   const Trajectory& tb, std::size_t dofs, const RotationSymmetry& symmetry) {
  Divergence d{name, a, b};
  const std::size_t frames = std::min(ta.object.size() / 7, tb.object.size() / 7);
  for (std::size_t t = 0; t < frames; ++t) {
    const Pose pa = pose_from7(ta.object.data() + 7 * t), pb = pose_from7(tb.object.data() + 7 * t);
    d.object_position_m += (pa.position - pb.position).norm();
    d.object_rotation_rad += symmetric_rotation_angle(pa.rotation, pb.rotation, symmetry);
    double q = 0;
    for (std::size_t k = 0; k < dofs; ++k) q += std::abs(ta.qpos[t * dofs + k] - tb.qpos[t * dofs + k]);
    d.hand_qpos += q / static_cast<double>(dofs);
  }
  const double n = frames ? static_cast<double>(frames) : 1.0;
  d.object_position_m /= n;
  d.object_rotation_rad /= n;
  d.hand_qpos /= n;
  return d;
}


}  // namespace

Sim2SimResult run_sim2sim(const ExperimentConfig& base, const PluginHost& host) {
  if (base.sim2sim.engines.size() < 2)
    throw ConfigError(base.where("sim2sim.engines") + ": expected at least two physics plugins");
  Sim2SimResult r;
  std::size_t dofs = 0;
  std::map<std::string, RotationSymmetry> symmetry;  // by sequence: the engines differ, the objects do not
  for (const std::string& engine : base.sim2sim.engines) {
    ExperimentConfig c = base;
    c.plugins.physics = engine;
    c.source.locations["plugins.physics"] = base.where("sim2sim.engines");
    const Experiment e = prepare_experiment(c, host);
    const ReferenceSet refs = load_experiment_references(e);
    for (const Reference& ref : refs.sequences) symmetry[ref.name] = ref.object_symmetry;
    ReplayController replay;
    r.engines.push_back(engine);
    r.evals.push_back(evaluate(e, refs, select_splits(refs, c.eval, c.source), replay, true));
    dofs = e.scene.dof_count();
  }
  for (std::size_t a = 0; a < r.engines.size(); ++a)
    for (std::size_t b = a + 1; b < r.engines.size(); ++b)
      for (const auto& [name, ta] : r.evals[a].trajectories) {
        const auto it = r.evals[b].trajectories.find(name);
        if (it != r.evals[b].trajectories.end())
          r.divergences.push_back(compare(name, r.engines[a], r.engines[b], ta, it->second, dofs, symmetry[name]));
      }
  return r;
}

void print_sim2sim(const Sim2SimResult& r, std::ostream& out) {
  out << "per engine, all evaluated splits (medians; success in %):\n" << std::fixed;
  out << std::left << std::setw(26) << "engine" << std::right << std::setw(6) << "seqs" << std::setw(9) << "R_err"
      << std::setw(11) << "T_err(cm)" << std::setw(9) << "E_wrist" << std::setw(10) << "E_finger" << std::setw(12)
      << "succ 20deg" << std::setw(12) << "succ 40deg\n";
  for (std::size_t i = 0; i < r.engines.size(); ++i) {
    const SplitMetrics s = summarise_every("all", r.evals[i].sequences);
    out << std::left << std::setw(26) << r.engines[i] << std::right << std::setw(6) << s.sequences
        << std::setprecision(4) << std::setw(9) << s.rotation_error << std::setprecision(2) << std::setw(11)
        << 100 * s.translation_error << std::setprecision(4) << std::setw(9) << s.wrist_error << std::setw(10)
        << s.finger_error << std::setprecision(2) << std::setw(12) << s.success_rate[0] << std::setw(11)
        << s.success_rate[1] << "\n";
  }
  out << "\nbetween engines, per sequence (medians over sequences of the per-frame mean):\n";
  out << std::left << std::setw(50) << "engines" << std::right << std::setw(14) << "object (cm)" << std::setw(14)
      << "object (rad)" << std::setw(14) << "hand (rad|m)\n";
  for (std::size_t a = 0; a < r.engines.size(); ++a)
    for (std::size_t b = a + 1; b < r.engines.size(); ++b) {
      std::vector<double> p, q, h;
      for (const Divergence& d : r.divergences)
        if (d.engine_a == r.engines[a] && d.engine_b == r.engines[b]) {
          p.push_back(d.object_position_m);
          q.push_back(d.object_rotation_rad);
          h.push_back(d.hand_qpos);
        }
      out << std::left << std::setw(50) << (r.engines[a] + " vs " + r.engines[b]) << std::right << std::setprecision(2)
          << std::setw(14) << 100 * median(p) << std::setprecision(4) << std::setw(14) << median(q) << std::setw(13)
          << median(h) << "\n";
    }
}

std::string sim2sim_json(const Sim2SimResult& r) {
  nlohmann::json j;
  for (std::size_t i = 0; i < r.engines.size(); ++i) {
    auto& e = j["engines"][r.engines[i]];
    for (const SplitMetrics& s : r.evals[i].splits)
      e[s.split] = {{"sequences", s.sequences}, {"R_err_rad", s.rotation_error}, {"T_err_cm", 100 * s.translation_error},
                    {"E_wrist", s.wrist_error}, {"E_finger", s.finger_error}, {"success_percent", s.success_rate}};
    for (const SequenceMetrics& m : r.evals[i].sequences)
      e["sequences"][m.name] = {{"T_err_cm", 100 * m.translation_error}, {"R_err_rad", m.rotation_error},
                                {"success", m.success}};
  }
  for (const Divergence& d : r.divergences)
    j["divergence"].push_back({{"sequence", d.sequence}, {"engines", {d.engine_a, d.engine_b}},
                               {"object_position_cm", 100 * d.object_position_m},
                               {"object_rotation_rad", d.object_rotation_rad}, {"hand_qpos", d.hand_qpos}});
  return j.dump(2) + "\n";
}

}  // namespace dt
