#include "core/adapters/learner.hpp"

#include <vector>

#include "core/adapters/host_callbacks.hpp"
#include "core/common/error.hpp"

namespace dt {

Learner::Learner(std::shared_ptr<const Plugin> plugin, std::size_t observation_dim, std::size_t action_dim,
                 uint64_t seed, const LearnerOptions& options, const Collective* group)
    : instance_(std::move(plugin), DT_KIND_LEARNER),
      observation_dim_(observation_dim),
      action_dim_(action_dim),
      options_(options) {
  const Plugin& learner_plugin = instance_.plugin();
  const std::vector<dt_option> list = option_pairs(options_);
  dt_learner_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_LEARNER_SPEC_VERSION;
  spec.observation_dim = static_cast<uint32_t>(observation_dim);
  spec.action_dim = static_cast<uint32_t>(action_dim);
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(list.size());
  spec.options = list.data();
  if (group && group->ranks() > 1) {
    if (!learner_plugin.has(DT_LEARNER_CAP_COLLECTIVE))
      throw ConfigError("learner " + learner_plugin.name + " cannot learn across " + std::to_string(group->ranks()) +
                        " ranks (it lacks capability collective); run it without mpirun");
    collective_.struct_size = sizeof(collective_);
    collective_.struct_version = DT_COLLECTIVE_VERSION;
    collective_.rank = group->rank();
    collective_.ranks = group->ranks();
    collective_.context = const_cast<Collective*>(group);
    collective_.sum = collective_sum(learner_plugin);
    spec.collective = &collective_;
  }
  instance_.create(spec);
}

void Learner::act(const double* observations, std::size_t count, bool deterministic, double* actions, double* means,
                  double* log_probs, double* values) {
  instance_.call("act", &dt_learner_vtable::act, observations, static_cast<uint32_t>(count), deterministic ? 1 : 0, actions,
                 means, log_probs, values);
}

dt_learner_stats Learner::update(const RolloutBatch& b) {
  dt_learner_batch batch{};
  batch.struct_size = sizeof(batch);
  batch.struct_version = DT_LEARNER_BATCH_VERSION;
  batch.steps = static_cast<uint32_t>(b.steps);
  batch.envs = static_cast<uint32_t>(b.envs);
  batch.observations = b.observations;
  batch.actions = b.actions;
  batch.log_probs = b.log_probs;
  batch.values = b.values;
  batch.rewards = b.rewards;
  batch.dones = b.dones;
  batch.last_values = b.last_values;
  batch.expert_actions = b.expert_actions;
  batch.expert_mask = b.expert_mask;
  dt_learner_stats stats{};
  stats.struct_size = sizeof(stats);
  stats.struct_version = DT_LEARNER_STATS_VERSION;
  instance_.call("update", &dt_learner_vtable::update, &batch, &stats);
  return stats;
}

std::string Learner::export_policy(const std::string& format) const {
  const Plugin& plugin = instance_.plugin();
  if (!plugin.has(DT_LEARNER_CAP_EXPORT) || instance_.vt().export_policy == nullptr)
    throw PluginError(DT_ERROR_UNSUPPORTED, plugin.name + " cannot export its policy (capability export)");
  std::string bytes;
  instance_.call("export_policy", &dt_learner_vtable::export_policy, format.c_str(), string_writer(plugin), &bytes);
  return bytes;
}

nlohmann::json checkpoint_metadata(const Learner& learner, uint64_t seed) {
  nlohmann::json j;
  j["learner"] = learner.plugin().name;
  j["learner_version"] = learner.plugin().version;
  j["observation_dim"] = learner.observation_dim();
  j["action_dim"] = learner.action_dim();
  j["seed"] = seed;
  j["options"] = learner.options();
  return j;
}

void write_checkpoint(const std::string& path, const Learner& learner, const nlohmann::json& meta) {
  write_checkpoint_bytes(path, meta, learner.save());
}

std::unique_ptr<Learner> load_learner(const std::string& path, const PluginHost& host, nlohmann::json* meta_out) {
  std::string bytes;
  const nlohmann::json meta = read_checkpoint(path, &bytes);
  for (const char* key : {"learner", "observation_dim", "action_dim"})
    if (!meta.contains(key)) throw InputError("checkpoint " + path + ": not a learner's (metadata lacks '" + key + "')");
  auto plugin = host.get(meta["learner"].get<std::string>(), DT_KIND_LEARNER);
  auto learner = std::make_unique<Learner>(plugin, meta["observation_dim"].get<std::size_t>(),
                                           meta["action_dim"].get<std::size_t>(), meta["seed"].get<uint64_t>(),
                                           meta["options"].get<LearnerOptions>());
  try {
    learner->load(bytes);
  } catch (const PluginError& e) {
    throw InputError("checkpoint " + path + ": " + e.what());
  }
  if (meta_out) *meta_out = meta;
  return learner;
}

}  // namespace dt
