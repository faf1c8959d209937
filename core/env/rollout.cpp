#include "core/env/rollout.hpp"

#include "core/common/error.hpp"
#include "core/env/tracking_env.hpp"

namespace dt {

Demonstration rollout_demonstration(const Experiment& e, const ReferenceSet& refs, const Reference& ref,
                                    Controller& controller, const std::vector<double>* baseline) {
  TrackingEnv env(e, refs, 1);
  const std::size_t D = env.dofs();
  if (baseline && baseline->size() != ref.frames() * D)
    throw Error("baseline for '" + ref.name + "': " + std::to_string(baseline->size()) + " values, expected frames x dofs");
  env.reset(0, ref, 0, baseline ? baseline->data() : nullptr);
  Demonstration demo;
  demo.reference = ref.name;
  demo.dofs = D;
  std::vector<double> action(D);
  while (!env.done(0)) {
    controller.act(env.observations(), 1, env.observation_dim(), action.data(), D);
    env.step(action.data());
    const WorldState& s = env.state(0);
    demo.qpos.insert(demo.qpos.end(), s.hand_qpos.begin(), s.hand_qpos.end());
    demo.object.insert(demo.object.end(), s.object_pose, s.object_pose + 7);
    demo.targets.insert(demo.targets.end(), env.targets(0), env.targets(0) + D);
    demo.actions.insert(demo.actions.end(), action.begin(), action.end());
    demo.rewards.push_back(env.rewards()[0]);
  }
  demo.episode_reward = env.episode_reward(0);
  demo.metrics = env.metrics(0);
  demo.success = !demo.metrics.success.empty() && demo.metrics.success[0];
  return demo;
}

}  // namespace dt
