#include "core/learning/export.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "core/common/atomic_file.hpp"
#include "core/common/error.hpp"
#include "core/data/hdf5_writer.hpp"
#include "core/env/observation.hpp"
#include "core/env/tracking_env.hpp"
#include "core/learning/policy_controller.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/setup/experiment_references.hpp"

namespace dt {
namespace fs = std::filesystem;

namespace {

nlohmann::json observation_spec(const Experiment& e, std::size_t dim) {
  const bool goal_rotation = e.config.env.goal_rotation;
  const std::size_t base = observation_size(e.scene.dof_count(), e.hand.fingertips.size(), goal_rotation);
  nlohmann::json slices = nlohmann::json::array();
  for (const ObservationSlice& s : observation_layout(e.scene.dof_count(), e.hand.fingertips.size(), goal_rotation, dim - base))
    slices.push_back({{"name", s.name}, {"offset", s.offset}, {"size", s.size}, {"meaning", s.meaning}, {"units", s.units}});
  return {{"size", dim},
          {"dtype", "float64 rows (count, size); the module computes in float32"},
          {"normalisation", "inside the module (the learner's running mean and variance, clipped)"},
          {"frame", "world: z up, the table top at scene.table.height"},
          {"slices", slices}};
}

nlohmann::json action_spec(const Experiment& e) {
  const ResidualActionConfig& a = e.config.env.action;
  const double dt = e.scene.timestep_s * e.scene.substeps;
  std::vector<double> step;
  for (std::size_t d = 0; d < e.scene.dof_count(); ++d)
    step.push_back(dt * (d < 3 ? a.wrist_translation_speed : d < 6 ? a.wrist_rotation_speed : a.finger_speed));
  return {{"size", e.scene.dof_count()},
          {"range", {-1.0, 1.0}},
          {"dof_names", dof_names(e.hand)},
          {"rule",
           "cumulative residual on a baseline (DexTrack): cum = keep * cum + step * clamp(action, -1, 1); "
           "target = clamp(baseline_next + cum, lower, upper); cum = target - baseline_next; "
           "target is the PD position target of each DoF; cum starts at 0 at a sequence's first frame"},
          {"baseline", "the reference's hand qpos at the next frame (the observation's next_reference_qpos)"},
          {"step", step},
          {"keep", 1.0 - a.residual_decay},
          {"lower", e.scene.dof_lower()},
          {"upper", e.scene.dof_upper()},
          {"control_dt_s", dt},
          {"units", "m (x, y, z), rad (wrist roll, pitch, yaw; finger joints)"}};
}

}  // namespace

ExportedPolicy export_policy(const Experiment& e, const ReferenceSet& refs, const std::string& checkpoint,
                             const std::string& format, const std::string& out_dir, std::size_t samples) {
  LoadedPolicy policy(e, checkpoint, "policy");
  const std::string bytes = policy.learner().export_policy(format);  // first: refuses a format it lacks
  const std::size_t D = e.scene.dof_count();

  // The check: the policy acting on the evaluation sequences, observations and actions recorded.
  const std::vector<const Reference*> sequences = select_splits(refs, e.config.eval, e.config.source);
  if (sequences.empty()) throw ConfigError(e.config.where("eval.splits") + ": no sequence to record the check on");
  TrackingEnv env(e, refs, 1);
  const std::size_t O = env.observation_dim();
  std::vector<double> observations, actions, action(D);
  std::size_t next = 0;
  env.reset(0, *sequences[next++ % sequences.size()]);
  while (observations.size() < samples * O) {
    policy.act(env.observations(), 1, O, action.data(), D);
    observations.insert(observations.end(), env.observations(), env.observations() + O);
    actions.insert(actions.end(), action.begin(), action.end());
    env.step(action.data());
    if (env.done(0)) env.reset(0, *sequences[next++ % sequences.size()]);
  }

  fs::create_directories(out_dir);
  ExportedPolicy out;
  out.policy = (fs::path(out_dir) / "policy.pt").string();
  out.spec = (fs::path(out_dir) / "policy.json").string();
  out.check = (fs::path(out_dir) / "policy_check.h5").string();
  out.samples = samples;
  write_file_atomic(out.policy, bytes);
  hdf5::write_atomically(out.check, [&](hid_t file) {
    hdf5::write_dataset(file, "observations", observations, {samples, O},
                        {"raw observations (policy.json: observation.slices), one row per control step", "per slice, as policy.json gives them"});
    hdf5::write_dataset(file, "actions", actions, {samples, D},
                        {"the actions dextrack acted with on these observations (deterministic, clamped)", "[-1, 1] (policy.json: action.rule)"});
  });
  const nlohmann::json spec = {{"format", format},
                               {"policy", "policy.pt"},
                               {"load", "torch.jit.load('policy.pt'); actions = module(observations)"},
                               {"checkpoint", fs::absolute(checkpoint).string()},
                               {"learner", e.learner->name},
                               {"learner_version", e.learner->version},
                               {"hand", e.hand.plugin_name},
                               {"observation", observation_spec(e, O)},
                               {"action", action_spec(e)},
                               {"check", {{"file", "policy_check.h5"}, {"samples", samples},
                                          {"datasets", {"observations", "actions"}}}}};
  write_file_atomic(out.spec, spec.dump(2) + "\n");
  return out;
}

ExportedDemonstrations export_demonstrations_robomimic(const Experiment& e, const ReferenceSet& refs,
                                                       const DemonstrationSet& demos, const std::string& path) {
  if (demos.by_reference.empty()) throw InputError(path + ": no demonstrations to export");
  if (demos.hand != refs.hand)
    throw InputError("demonstrations of hand '" + demos.hand + "', references of '" + refs.hand + "'");
  TrackingEnv env(e, refs, 1);
  const std::size_t O = env.observation_dim(), D = env.dofs();
  const std::size_t base = observation_size(D, e.hand.fingertips.size(), e.config.env.goal_rotation);
  const std::vector<ObservationSlice> layout = observation_layout(D, e.hand.fingertips.size(), e.config.env.goal_rotation, O - base);

  struct Episode {
    std::string name;
    const Demonstration* demo;
    std::string split;
    std::vector<double> obs, next_obs, actions, rewards, dones;
  };
  std::vector<Episode> episodes;
  ExportedDemonstrations out;
  out.path = path;
  std::vector<double> label(D);
  for (const auto& [name, d] : demos.by_reference) {
    const Reference* ref = refs.find(name);
    if (ref == nullptr) throw InputError("demonstration '" + name + "': no such reference in " + e.config.references.path);
    if (d.dofs != D) throw InputError("demonstration '" + name + "': " + std::to_string(d.dofs) + " DoF, the hand has " + std::to_string(D));
    Episode ep{"demo_" + std::to_string(episodes.size()), &d, ref->split, {}, {}, {}, {}, {}};
    env.reset(0, *ref);
    for (std::size_t f = 0; f < d.frames() && !env.done(0); ++f) {
      env.action_rule().expert_action(env.baseline(0) + (f + 1) * D, &d.targets[f * D], env.cumulative_residual(0),
                                      label.data());
      ep.obs.insert(ep.obs.end(), env.observations(), env.observations() + O);
      env.step(label.data());
      for (std::size_t k = 0; k < D; ++k)
        out.worst_target_error = std::max(out.worst_target_error, std::abs(env.targets(0)[k] - d.targets[f * D + k]));
      ep.next_obs.insert(ep.next_obs.end(), env.observations(), env.observations() + O);
      ep.actions.insert(ep.actions.end(), label.begin(), label.end());
      ep.rewards.push_back(env.rewards()[0]);
      ep.dones.push_back(env.done(0) ? 1.0 : 0.0);
    }
    if (ep.rewards.empty()) continue;
    ep.dones.back() = 1.0;  // the demonstration ends here even where the environment would go on
    out.samples += ep.rewards.size();
    episodes.push_back(std::move(ep));
  }
  out.demos = episodes.size();
  out.observation_keys = layout.size();

  const ResidualActionConfig& a = e.config.env.action;
  const nlohmann::json env_args = {
      {"env_name", "dextrack.tracking/" + e.config.experiment},
      {"type", "dextrack"},
      {"env_kwargs",
       {{"physics", e.physics->name},
        {"hand", e.hand.plugin_name},
        {"references", e.config.references.path},
        {"control_dt_s", e.scene.timestep_s * e.scene.substeps},
        {"dof_names", dof_names(e.hand)},
        {"observation_size", O},
        {"action_rule", "cumulative residual on the reference (policy.json of `dextrack export`: action.rule)"},
        {"residual_decay", a.residual_decay}}}};
  hdf5::write_atomically(path, [&](hid_t file) {
    hdf5::Handle data = hdf5::create_group(file, "data");
    hdf5::write_attr_int(data.get(), "total", static_cast<long long>(out.samples));
    hdf5::write_attr(data.get(), "env_args", env_args.dump());
    std::map<std::string, std::vector<std::string>> by_split;
    for (const Episode& ep : episodes) {
      const hsize_t N = ep.rewards.size();
      hdf5::Handle g = hdf5::create_group(data.get(), ep.name);
      hdf5::write_attr_int(g.get(), "num_samples", static_cast<long long>(N));
      hdf5::write_attr(g.get(), "reference", ep.demo->reference);
      hdf5::write_attr(g.get(), "tracker", ep.demo->tracker);
      hdf5::write_attr(g.get(), "success", ep.demo->success ? 1.0 : 0.0);
      for (const char* group : {"obs", "next_obs"}) {
        const std::vector<double>& rows = group[0] == 'o' ? ep.obs : ep.next_obs;
        hdf5::Handle og = hdf5::create_group(g.get(), group);
        for (const ObservationSlice& s : layout) {
          std::vector<double> column(N * s.size);
          for (std::size_t t = 0; t < N; ++t)
            std::copy_n(rows.begin() + static_cast<long>(t * O + s.offset), s.size, column.begin() + static_cast<long>(t * s.size));
          hdf5::write_dataset(og.get(), s.name.c_str(), column, {N, s.size},
                              {std::string(group[0] == 'o' ? "before" : "after") + " each step: " + s.meaning, s.units});
        }
      }
      hdf5::write_dataset(g.get(), "actions", ep.actions, {N, D},
                          {"the residual action of each step (env_args: action_rule; the expert label of the demonstration's PD target)", "[-1, 1] (may exceed it where the demonstration's target needs more)"});
      hdf5::write_dataset(g.get(), "rewards", ep.rewards, {N}, {"the tracking reward of each step", "-"});
      hdf5::write_dataset(g.get(), "dones", ep.dones, {N}, {"1 at the demonstration's last step, else 0", "-"});
      by_split[ep.split].push_back(ep.name);
    }
    hdf5::Handle mask = hdf5::create_group(file, "mask");
    for (const auto& [split, names] : by_split)
      hdf5::write_strings(mask.get(), split.c_str(), names, {"the demos whose references are in split " + split, "-"});
  });
  return out;
}

}  // namespace dt
