#include "core/learning/policy_controller.hpp"

#include <algorithm>

#include "core/common/error.hpp"
#include "core/data/checkpoint.hpp"
#include "core/env/tracking_env.hpp"

namespace dt {

void PolicyController::act(const double* observations, std::size_t worlds, std::size_t, double* actions,
                           std::size_t dofs) {
  learner_.act(observations, worlds, true, actions);
  for (std::size_t i = 0; i < worlds * dofs; ++i) actions[i] = std::clamp(actions[i], -1.0, 1.0);
}

std::unique_ptr<Learner> load_policy(const Experiment& e, const std::string& path, std::size_t observation_dim,
                                     std::size_t dofs, const Collective* group) {
  std::string bytes;
  const nlohmann::json meta = read_checkpoint(path, &bytes);
  require_learner(e);
  for (const char* key : {"learner", "observation_dim", "action_dim"})
    if (!meta.contains(key)) throw InputError("checkpoint " + path + ": not a learner's (metadata lacks '" + key + "')");
  const std::string name = meta["learner"].get<std::string>();
  if (name != e.learner->name)
    throw InputError("checkpoint " + path + ": made by learner '" + name + "', the experiment uses '" + e.learner->name + "'");
  if (meta["observation_dim"].get<std::size_t>() != observation_dim || meta["action_dim"].get<std::size_t>() != dofs)
    throw InputError("checkpoint " + path + ": a policy for " + meta["observation_dim"].dump() + " observations and " +
                     meta["action_dim"].dump() + " actions, the environment has " + std::to_string(observation_dim) +
                     " and " + std::to_string(dofs));
  auto learner = std::make_unique<Learner>(e.learner, observation_dim, dofs, meta["seed"].get<uint64_t>(),
                                           meta["options"].get<LearnerOptions>(), group);
  try {
    learner->load(bytes);
  } catch (const PluginError& error) {
    throw InputError("checkpoint " + path + ": " + error.what());
  }
  return learner;
}

LoadedPolicy::LoadedPolicy(const Experiment& e, const std::string& checkpoint, std::string name)
    : learner_(load_policy(e, checkpoint, observation_dim(e), e.scene.dof_count())), controller_(*learner_, std::move(name)) {}

}  // namespace dt
