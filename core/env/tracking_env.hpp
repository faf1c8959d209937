// The batched tracking environment: B worlds, each tracking one reference, stepped in parallel
// with oneTBB. Per control step and world: the cumulative residual action on the baseline
// (residual_action.hpp), the physics substeps, the tracking reward (reward.hpp), the termination
// rules, the metrics' frame errors (metrics.hpp) and the next observation. Nothing in step()
// allocates.
//
// The observation of each world is observation.hpp's.
#pragma once

#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/adapters/physics.hpp"
#include "core/data/reference.hpp"
#include "core/env/control_step.hpp"
#include "core/env/hand_points.hpp"
#include "core/env/observation.hpp"
#include "core/setup/experiment.hpp"
#include "core/task/metrics.hpp"
#include "core/task/residual_action.hpp"
#include "core/task/reward.hpp"


namespace dt {


class TrackingEnv {
 public:
  // worlds = 0: env.worlds of the config.
  TrackingEnv(const Experiment& experiment, const ReferenceSet& references, std::size_t worlds = 0);
  ~TrackingEnv();
  TrackingEnv(const TrackingEnv&) = delete;
  TrackingEnv& operator=(const TrackingEnv&) = delete;

  std::size_t worlds() const;
  std::size_t dofs() const { return dofs_; }
  std::size_t observation_dim() const { return obs_dim_; }

  // Puts world i at frame `frame` of `reference` with a zero residual. The baseline (frames x
  // dofs) defaults to the reference's own hand trajectory. Allocates only when the world changes
  // object (a new physics world of that object's model).
  void reset(std::size_t world, const Reference& reference, std::size_t frame = 0, const double* baseline = nullptr);
  // One control step of every world that is not done; actions: worlds x dofs in [-1, 1].
  void step(const double* actions);
  // The same for worlds first, first + stride, ... only, started on the environment's threads and
  // returned from at once, so that the caller can act for the other worlds meanwhile (training
  // hides the learner's act behind physics this way). finish_steps() waits for every step started,
  // the calling thread helping; until then `actions` must stay valid and the started worlds
  // untouched. With env.threads = 1 the step runs inside finish_steps(): the same results, nothing
  // overlapped.
  void start_step(const double* actions, std::size_t first, std::size_t stride);
  void finish_steps();

  const double* observations() const { return observations_.data(); }
  const double* rewards() const { return rewards_.data(); }
  bool done(std::size_t world) const;
  bool active(std::size_t world) const;
  const Reference* reference(std::size_t world) const;
  std::size_t frame(std::size_t world) const;
  double episode_reward(std::size_t world) const;
  SequenceMetrics metrics(std::size_t world) const;  // of the episode so far
  const WorldState& state(std::size_t world) const;
  // The residual action's state: what an expert label is computed against.
  const ResidualAction& action_rule() const { return action_rule_; }
  const double* cumulative_residual(std::size_t world) const;
  const double* baseline(std::size_t world) const;  // frames x dofs
  const double* targets(std::size_t world) const;   // the PD targets of the last step
  // What an online expert (train.dagger_labels) plans from: world i's physics state (saved into
  // `buffer`), its object's model, and the step rule and hand points every world steps with.
  void save_world(std::size_t world, std::vector<double>& buffer) const;
  PhysicsModel& model(std::size_t world);
  const ControlStep& control_step() const { return control_step_; }
  std::size_t fingertips() const { return points_.fingertips(); }
  // Deployment: world i's observation shows this object state (a perception estimate: pose 7,
  // velocity 6) instead of its simulated object's, until reset. Rewrites the current observation.
  void observe_object(std::size_t world, const double* pose7, const double* velocity6);

  // CPU seconds spent in every world's physics and in the whole of its steps, and wall seconds in
  // reset() with the worlds it had to create, since construction.
  struct Timing {
    double physics_s = 0, step_s = 0, reset_s = 0;
    std::size_t worlds_created = 0;
  };
  Timing timing() const;

  // Keep every frame's object pose (7) and hand qpos (dofs) of each episode, for sim-to-sim
  // comparisons. Buffers are reserved at reset, so recording does not allocate in step().
  void set_recording(bool on) { recording_ = on; }
  const std::vector<double>& recorded_object(std::size_t world) const;
  const std::vector<double>& recorded_qpos(std::size_t world) const;
  const std::vector<double>& recorded_contacts(std::size_t world) const;  // hand-object contacts per frame
  const std::vector<double>& recorded_actions(std::size_t world) const;   // the actions stepped with, per frame
  const std::vector<double>& recorded_rewards(std::size_t world) const;   // each step's reward

 private:
  struct Slot;
  void step_world(Slot& s, const double* action);
  void step_worlds(const double* actions, std::size_t first, std::size_t stride);
  void observe(Slot& s, double* out) const;
  void update_tips(Slot& s, bool first);
  const double* default_baseline(Slot& s, const Reference& ref);  // reference_baseline.hpp's
  std::shared_ptr<PhysicsModel> model_for(const std::string& object_id);
  // A world a slot gave up, kept as a spare of its object (at most one spare per slot in all).
  void keep_spare(const std::string& object_id, std::unique_ptr<World> world);

  const Experiment& experiment_;
  const ReferenceSet& references_;
  EnvConfig config_;
  std::size_t dofs_, obs_dim_;
  double control_dt_;
  unsigned substeps_;
  ResidualAction action_rule_;
  HandPoints points_;
  ControlStep control_step_;
  std::map<std::string, std::shared_ptr<PhysicsModel>> models_;
  // Worlds a slot gave up when it moved to another object, by object id: the next slot to need that
  // object takes one instead of creating it (a world's creation allocates and first touches its
  // whole arena, ~10 ms in MuJoCo: with a spare cap of 2 per object, training on 8 objects created
  // a world at every fourth reset, 14 % of its wall time). At most one spare per slot in all.
  std::map<std::string, std::vector<std::unique_ptr<World>>> spare_worlds_;
  std::size_t spare_count_ = 0;
  std::vector<Slot> slots_;
  std::vector<double> observations_, rewards_;
  std::unique_ptr<oneapi::tbb::task_arena> arena_;
  oneapi::tbb::task_group started_;  // the steps start_step() began
  std::map<std::string, std::vector<double>> features_;  // by object id
  std::map<const Reference*, std::vector<double>> baselines_;  // the default baselines made so far
  std::mutex baselines_mutex_;
  std::size_t feature_dim_ = 0;
  bool recording_ = false;
  std::chrono::steady_clock::duration reset_time_{};
  std::size_t worlds_created_ = 0;
};

}  // namespace dt
