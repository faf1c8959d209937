#include "core/adapters/learner.hpp"

#include <vector>

#include "core/adapters/host_callbacks.hpp"
#include "core/adapters/plugin_vtable.hpp"
#include "core/common/error.hpp"

namespace dt {

Learner::Learner(std::shared_ptr<const Plugin> plugin, std::size_t observation_dim, std::size_t action_dim,
                 uint64_t seed, const LearnerOptions& options, const Collective* group)
    : plugin_(std::move(plugin)), observation_dim_(observation_dim), action_dim_(action_dim), options_(options) {
  vt_ = plugin_vtable<dt_learner_vtable>(plugin_.get(), DT_KIND_LEARNER);
  std::vector<dt_option> list;
  for (const auto& [k, v] : options_) list.push_back({k.c_str(), v.c_str()});
  dt_learner_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_LEARNER_SPEC_VERSION;
  spec.observation_dim = static_cast<uint32_t>(observation_dim);
  spec.action_dim = static_cast<uint32_t>(action_dim);
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(list.size());
  spec.options = list.data();
  if (group && group->ranks() > 1) {
    if (!plugin_->has(DT_LEARNER_CAP_COLLECTIVE))
      throw ConfigError("learner " + plugin_->name + " cannot learn across " + std::to_string(group->ranks()) +
                        " ranks (it lacks capability collective); run it without mpirun");
    collective_.struct_size = sizeof(collective_);
    collective_.struct_version = DT_COLLECTIVE_VERSION;
    collective_.rank = group->rank();
    collective_.ranks = group->ranks();
    collective_.context = const_cast<Collective*>(group);
    collective_.sum = collective_sum(*plugin_);
    spec.collective = &collective_;
  }
  check(vt_.create(&spec, &handle_), "create");
}

Learner::~Learner() {
  if (handle_) vt_.destroy(handle_);
}

void Learner::act(const double* observations, std::size_t count, bool deterministic, double* actions, double* means,
                  double* log_probs, double* values) {
  check(vt_.act(handle_, observations, static_cast<uint32_t>(count), deterministic ? 1 : 0, actions, means, log_probs,
                values),
        "act");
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
  check(vt_.update(handle_, &batch, &stats), "update");
  return stats;
}

std::string Learner::save() const {
  std::string bytes;
  check(vt_.save(handle_, string_writer(*plugin_), &bytes), "save");
  return bytes;
}

void Learner::load(const std::string& bytes) { check(vt_.load(handle_, bytes.data(), bytes.size()), "load"); }

std::string Learner::export_policy(const std::string& format) const {
  if (!plugin_->has(DT_LEARNER_CAP_EXPORT) || vt_.export_policy == nullptr)
    throw PluginError(DT_ERROR_UNSUPPORTED, plugin_->name + " cannot export its policy (capability export)");
  std::string bytes;
  check(vt_.export_policy(handle_, format.c_str(), string_writer(*plugin_), &bytes), "export_policy");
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
