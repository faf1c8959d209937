// The sampling tracker's planner: from a saved world state, N candidate futures of H control steps,
// each the plan plus Gaussian noise (candidate 0 is the plan itself), roll out in worlds restored
// from that state; the plan becomes the reward-weighted mean (softmax with temperature relative to
// the candidates' reward spread), `refinements` times. With robust_draws R, each candidate also
// rolls out R times on baselines whose finger targets carry small constant offsets, and scores the
// mean of its 1 + R returns. Its first action is what the sampling
// tracker applies, and what DAgger-style relabelling (train.dagger_labels) takes as the expert's
// label of a state the policy visited.
#pragma once

#include <oneapi/tbb/task_arena.h>

#include <map>
#include <memory>
#include <random>
#include <vector>

#include "core/adapters/physics.hpp"
#include "core/config/config.hpp"
#include "core/data/reference.hpp"
#include "core/env/control_step.hpp"

namespace dt {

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
    return advance_on(step, ref, baseline + (t + 1) * ref.dofs, t);
  }
  // The same with the baseline's next frame given directly.
  RewardTerms advance_on(const ControlStep& step, const Reference& ref, const double* baseline_next, std::size_t t) {
    return step(*world, {state, cum.data(), target.data(), tips.data(), nullptr, palm}, ref, t + 1, baseline_next,
                action.data());
  }
};

class SamplingPlanner {
 public:
  // `step` and the fingertip count are the caller's (the environment's or the tracker's), so the
  // candidates earn the reward the caller's own steps earn.
  SamplingPlanner(const TrackConfig& config, const ControlStep& step, unsigned substeps, std::size_t dofs,
                  std::size_t fingertips);

  // Refines the plan from `saved` (a state of a world of `model`) with cumulative residual `cum`
  // at frame t of `ref`, over at most the frames left. Candidate worlds of a model are created on
  // its first use and kept.
  void refine(PhysicsModel& model, const std::vector<double>& saved, const double* cum, const Reference& ref,
              const double* baseline, std::size_t t, std::mt19937_64& rng);
  const double* first_action() const { return plan_.data(); }
  void shift();  // after its first action was applied: the plan moves one step on
  void clear();  // a plan of zeros (a state the plan was not made for)
  // The plan itself (horizon x dofs), so that one planner can keep several worlds' plans: DAgger's
  // expert keeps each labelled world's plan between its steps (train.dagger_worlds).
  const std::vector<double>& plan() const { return plan_; }
  void set_plan(const std::vector<double>& plan);  // throws std::invalid_argument on a wrong size
  long physics_steps() const { return physics_steps_; }

 private:
  std::vector<Rollout>& candidates(PhysicsModel& model);

  const TrackConfig& c_;
  const ControlStep& step_;
  const unsigned substeps_;
  const std::size_t D_, N_, H_, tips_;
  const std::size_t R_;  // rollouts per candidate: 1 + robust_draws
  std::vector<double> plan_, noise_, returns_, weights_;
  std::vector<double> offset_baselines_;  // (R - 1) x (H + 1) x D: the baseline from frame t, a draw's offsets added
  std::map<const PhysicsModel*, std::vector<Rollout>> candidates_;
  oneapi::tbb::task_arena arena_;
  long physics_steps_ = 0;
};

}  // namespace dt
