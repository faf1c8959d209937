// The C++ adapter over a learner plugin's vtable, and a learner's checkpoints (the envelope is
// checkpoint.hpp's).
#pragma once

#include <dextrack/dt_learner.h>

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/adapters/plugin_instance.hpp"
#include "core/common/collective.hpp"
#include "core/data/checkpoint.hpp"
#include "core/host/plugin_host.hpp"

namespace dt {

using LearnerOptions = std::map<std::string, std::string>;

// Caller-owned rollout buffers, rows = steps x envs (row = t * envs + n).
struct RolloutBatch {
  std::size_t steps = 0, envs = 0;
  const double *observations = nullptr, *actions = nullptr, *log_probs = nullptr, *values = nullptr,
               *rewards = nullptr, *last_values = nullptr, *expert_actions = nullptr, *expert_mask = nullptr;
  const uint8_t* dones = nullptr;
};

class Learner {
 public:
  // With a group of several ranks, the ranks learn as one (dt_learner.h: capability collective;
  // ConfigError for a learner without it). The group outlives the learner.
  Learner(std::shared_ptr<const Plugin> plugin, std::size_t observation_dim, std::size_t action_dim, uint64_t seed,
          const LearnerOptions& options, const Collective* group = nullptr);

  std::size_t observation_dim() const { return observation_dim_; }
  std::size_t action_dim() const { return action_dim_; }
  const Plugin& plugin() const { return instance_.plugin(); }
  const LearnerOptions& options() const { return options_; }

  // Null outputs are not computed.
  void act(const double* observations, std::size_t count, bool deterministic, double* actions, double* means = nullptr,
           double* log_probs = nullptr, double* values = nullptr);
  dt_learner_stats update(const RolloutBatch& batch);
  std::string save() const { return instance_.save(); }
  void load(const std::string& bytes) { instance_.load(bytes); }
  // The deterministic policy as a file of `format` (capability export; dt_learner.h says what
  // each format holds). PluginError when the plugin has no such format.
  std::string export_policy(const std::string& format) const;

 private:
  dt_collective collective_{};  // the plugin keeps a pointer to it: declared first, destroyed after the instance
  PluginInstance<dt_learner_vtable, dt_learner> instance_;
  std::size_t observation_dim_, action_dim_;
  LearnerOptions options_;
};

// The metadata every checkpoint carries (`meta` may add more: the training loop's state).
nlohmann::json checkpoint_metadata(const Learner& learner, uint64_t seed);
void write_checkpoint(const std::string& path, const Learner& learner, const nlohmann::json& meta);
// A learner as the checkpoint describes it, loaded with its state.
std::unique_ptr<Learner> load_learner(const std::string& path, const PluginHost& host, nlohmann::json* meta = nullptr);

}  // namespace dt
