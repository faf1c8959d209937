#include "core/trackers/sampling_tracker.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "core/adapters/physics.hpp"
#include "core/common/error.hpp"
#include "core/data/hdf5_writer.hpp"
#include "core/env/control_step.hpp"
#include "core/env/hand_points.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/task/residual_action.hpp"

namespace dt {
namespace {

// One world with what a rollout needs next to it: its residual, state buffers and hand points.
struct Rollout {
  std::unique_ptr<World> world;
  WorldState state;
  std::vector<double> cum, target, action;
  std::vector<Eigen::Vector3d> tips;
  Eigen::Vector3d palm = Eigen::Vector3d::Zero();

  Rollout(std::unique_ptr<World> w, std::size_t dofs, std::size_t bodies, std::size_t fingertips)
      : world(std::move(w)), state(dofs, bodies), cum(dofs, 0.0), target(dofs), action(dofs), tips(fingertips) {}

  // One control step from reference frame t to t + 1; returns the reward.
  RewardTerms advance(const ControlStep& step, const Reference& ref, const double* baseline, std::size_t t) {
    return step(*world, {state, cum.data(), target.data(), tips.data(), nullptr, palm}, ref, t + 1,
                baseline + (t + 1) * ref.dofs, action.data());
  }
};

// Perturbations of the plan for candidates 1..N-1 (candidate 0 keeps the plan): independent per
// step, or drawn at `knots` points over the horizon and linear in between, so a candidate commits
// to a direction (a squeeze, a push) for long enough to see its effect.
void draw_noise(std::vector<double>& noise, std::size_t N, std::size_t H, std::size_t D, unsigned knots, double sigma,
                std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, sigma);
  std::fill(noise.begin(), noise.begin() + static_cast<long>(H * D), 0.0);
  if (knots == 0) {
    for (std::size_t i = H * D; i < N * H * D; ++i) noise[i] = gauss(rng);
    return;
  }
  const std::size_t K = std::min<std::size_t>(knots, H);
  std::vector<double> at(K * D);
  for (std::size_t k = 1; k < N; ++k) {
    for (double& v : at) v = gauss(rng);
    for (std::size_t h = 0; h < H; ++h) {
      const double x = K > 1 && H > 1 ? static_cast<double>(h) * static_cast<double>(K - 1) / static_cast<double>(H - 1) : 0.0;
      const std::size_t lo = std::min(static_cast<std::size_t>(x), K - 1), hi = std::min(lo + 1, K - 1);
      const double w = x - static_cast<double>(lo);
      for (std::size_t d = 0; d < D; ++d)
        noise[(k * H + h) * D + d] = (1 - w) * at[lo * D + d] + w * at[hi * D + d];
    }
  }
}

// One try of the tracker, its noise drawn from rng.
TrackResult track_once(const Experiment& e, const ReferenceSet& refs, const Reference& ref, const double* baseline,
                       std::mt19937_64& rng) {
  const auto start = std::chrono::steady_clock::now();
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
  const std::size_t N = c.samples, H = c.horizon;

  Rollout main(model->create_world(), D, scene.bodies.size(), points.fingertips());
  std::vector<Rollout> candidates;
  for (std::size_t k = 0; k < N; ++k) candidates.emplace_back(model->create_world(), D, scene.bodies.size(), points.fingertips());
  std::vector<double> q0(ref.qpos(0), ref.qpos(0) + D), object0(7);
  pose_to7(ref.object_pose(0), object0.data());
  main.world->reset(q0, object0.data());

  std::vector<double> plan(H * D, 0.0), noise(N * H * D, 0.0), returns(N, 0.0), weights(N, 0.0), saved;
  oneapi::tbb::task_arena arena(static_cast<int>(std::max(1u, c.threads)));

  TrackResult result;
  Demonstration& demo = result.demonstration;
  demo.reference = ref.name;
  demo.dofs = D;
  MetricsAccumulator metrics = MetricsAccumulator::for_table(e.config.scene.table.enabled, e.config.scene.table.height);
  // The main rollout's step t -> t + 1 into the metrics and the demonstration.
  const auto record = [&](std::size_t t, const RewardTerms& r) {
    metrics.add(pose_from7(main.state.object_pose), ref.object_pose(t + 1), main.state.hand_qpos.data(), ref.qpos(t + 1), D);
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
    // Candidate futures from the current state, refined `refinements` times around the plan.
    main.world->save(saved);
    const std::size_t steps = std::min(H, T - 1 - t);
    for (unsigned pass = 0; pass < c.refinements; ++pass) {
      draw_noise(noise, N, H, D, c.knots, c.noise, rng);
      arena.execute([&] {
        oneapi::tbb::parallel_for(std::size_t{0}, N, [&](std::size_t k) {
          Rollout& r = candidates[k];
          r.world->restore(saved);
          r.cum = main.cum;
          double total = 0;
          for (std::size_t h = 0; h < steps; ++h) {
            double effort = 0;
            for (std::size_t d = 0; d < D; ++d) {
              r.action[d] = std::clamp(plan[h * D + d] + noise[(k * H + h) * D + d], -1.0, 1.0);
              effort += r.action[d] * r.action[d];
            }
            // The control cost: the residual integrates every action, so an action that buys
            // nothing is drift that loosens the grasp.
            total += r.advance(step, ref, baseline, t + h).total() -
                     c.action_cost * effort / static_cast<double>(D);
          }
          returns[k] = total;
        });
      });
      result.physics_steps += static_cast<long>(N * steps * substeps);
      // Softmax over the returns, relative to their spread.
      const double best = *std::max_element(returns.begin(), returns.end());
      const double worst = *std::min_element(returns.begin(), returns.end());
      const double scale = c.temperature * std::max(best - worst, 1e-9);
      double sum = 0;
      for (std::size_t k = 0; k < N; ++k) sum += weights[k] = std::exp((returns[k] - best) / scale);
      for (std::size_t i = 0; i < H * D; ++i) {
        double v = 0;
        for (std::size_t k = 0; k < N; ++k) v += weights[k] * std::clamp(plan[i] + noise[k * H * D + i], -1.0, 1.0);
        plan[i] = v / sum;
      }
    }
    // Apply the plan's first action; shift the plan.
    std::copy(plan.begin(), plan.begin() + static_cast<long>(D), main.action.begin());
    const RewardTerms r = main.advance(step, ref, baseline, t);
    result.physics_steps += substeps;
    std::rotate(plan.begin(), plan.begin() + static_cast<long>(D), plan.end());
    std::fill(plan.end() - static_cast<long>(D), plan.end(), 0.0);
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
