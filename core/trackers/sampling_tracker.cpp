#include "core/trackers/sampling_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "core/adapters/physics.hpp"
#include "core/common/error.hpp"
#include "core/data/hdf5_writer.hpp"
#include "core/env/control_step.hpp"
#include "core/env/hand_points.hpp"
#include "core/env/sampling_planner.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/env/reference_baseline.hpp"
#include "core/task/residual_action.hpp"

namespace dt {
namespace {

// One try of the tracker, its noise drawn from rng.
TrackResult track_once(const Experiment& e, const ReferenceSet& refs, const Reference& ref, const double* baseline,
                       std::mt19937_64& rng) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<double> own_baseline;  // the environment's default baseline (reference_baseline.hpp)
  if (baseline == nullptr && has_default_baseline(e.config.env.action)) {
    default_baseline(e, refs.object(ref.object_id), ref, own_baseline);
    baseline = own_baseline.data();
  }
  if (baseline == nullptr) baseline = ref.hand_qpos.data();
  const TrackConfig& c = e.config.track;
  const std::size_t D = ref.dofs, T = ref.frames();
  if (D != e.scene.dof_count()) throw Error("reference '" + ref.name + "' does not fit the hand's DoF");
  const Scene scene = build_scene(e.hand, e.config.scene, refs.object(ref.object_id), Pose{});
  auto model = PhysicsModel::compile(e.physics, scene);
  if (!model->has(DT_PHYSICS_CAP_SAVE_RESTORE))
    throw ConfigError(e.config.where("plugins.physics") + ": the sampling tracker needs the capability save_restore");
  const unsigned substeps = scene.substeps;
  const ResidualAction rule(e.config.env.action, scene.timestep_s * substeps, scene.dof_lower(), scene.dof_upper());
  const HandPoints points(scene, e.hand);
  const ControlStep step(rule, points, e.config.env.reward, substeps);
  Rollout main(model->create_world(), D, scene.bodies.size(), points.fingertips());
  SamplingPlanner planner(c, step, substeps, D, points.fingertips());
  std::vector<double> q0(ref.qpos(0), ref.qpos(0) + D), object0(7);
  pose_to7(ref.object_pose(0), object0.data());
  main.world->reset(q0, object0.data());
  std::vector<double> saved;

  TrackResult result;
  Demonstration& demo = result.demonstration;
  demo.reference = ref.name;
  demo.dofs = D;
  MetricsAccumulator metrics = MetricsAccumulator::for_table(e.config.scene.table.enabled, e.config.scene.table.height);
  // The main rollout's step t -> t + 1 into the metrics and the demonstration.
  const auto record = [&](std::size_t t, const RewardTerms& r) {
    metrics.add(pose_from7(main.state.object_pose), ref.object_pose(t + 1), ref.object_symmetry, main.state.hand_qpos.data(),
                ref.qpos(t + 1), D);
    demo.qpos.insert(demo.qpos.end(), main.state.hand_qpos.begin(), main.state.hand_qpos.end());
    demo.object.insert(demo.object.end(), main.state.object_pose, main.state.object_pose + 7);
    demo.targets.insert(demo.targets.end(), main.target.begin(), main.target.end());
    demo.actions.insert(demo.actions.end(), main.action.begin(), main.action.end());
    demo.rewards.push_back(r.total());
    demo.episode_reward += r.total();
  };
  // Once the object is lost (it fell, the engine diverged, or with env.early_termination it is
  // too far from the reference), nothing is left to plan for: the rest of the reference is
  // replayed with a zero residual, so a failed demonstration keeps its length but costs no
  // sampling.
  bool over = false;
  for (std::size_t t = 0; t + 1 < T; ++t) {
    if (over) {
      std::fill(main.action.begin(), main.action.end(), 0.0);
      const RewardTerms r = main.advance(step, ref, baseline, t);
      result.physics_steps += substeps;
      record(t, r);
      continue;
    }
    // Candidate futures from the current state, refined `refinements` times around the plan;
    // the plan's first action is applied, and the plan shifts.
    main.world->save(saved);
    planner.refine(*model, saved, main.cum.data(), ref, baseline, t, rng);
    std::copy(planner.first_action(), planner.first_action() + D, main.action.begin());
    const RewardTerms r = main.advance(step, ref, baseline, t);
    result.physics_steps += substeps;
    if (c.warm_start)
      planner.shift();
    else
      planner.clear();
    record(t, r);
    over = episode_over(e.config.env, t + 1, T, metrics, r);
  }
  demo.metrics = metrics.finish(default_thresholds());
  demo.metrics.name = ref.name;
  demo.metrics.split = ref.split;
  demo.metrics.object = ref.object_id;
  demo.metrics.motion = ref.motion;
  demo.success = !demo.metrics.success.empty() && demo.metrics.success[0];
  demo.tracker = "sampling";
  result.physics_steps += planner.physics_steps();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  demo.wall_s = result.wall_s;
  return result;
}

}  // namespace

TrackResult track_sampling(const Experiment& e, const ReferenceSet& refs, const Reference& ref, const double* baseline) {
  const TrackConfig& c = e.config.track;
  TrackResult best;
  double wall_s = 0;
  long physics_steps = 0;
  // The tracker's success on a reference is largely luck (seeds succeed on different references:
  // README, "Restarts"), so independent tries find far more than one.
  for (unsigned k = 0; k < std::max(1u, c.restarts); ++k) {
    std::mt19937_64 rng(c.seed);  // try 0: the single try's draws
    if (k > 0) {
      std::seed_seq seq{c.seed, k};
      rng.seed(seq);
    }
    TrackResult r = track_once(e, refs, ref, baseline, rng);
    wall_s += r.wall_s;
    physics_steps += r.physics_steps;
    if (k == 0 || better_demonstration(r.demonstration, best.demonstration)) best = std::move(r);
    if (best.demonstration.success) break;
  }
  best.wall_s = best.demonstration.wall_s = wall_s;  // what finding it took, every try
  best.physics_steps = physics_steps;
  return best;
}


}  // namespace dt
