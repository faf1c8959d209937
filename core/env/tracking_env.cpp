#include "core/env/tracking_env.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>

#include "core/common/error.hpp"
#include "core/data/object_features.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/env/reference_baseline.hpp"

namespace dt {

struct TrackingEnv::Slot {
  std::unique_ptr<World> world;
  std::string object_id;
  const Reference* reference = nullptr;
  const double* baseline = nullptr;  // frames x dofs
  std::vector<double> own_baseline;  // the default baseline of a reference not in the environment's set
  const double* feature = nullptr;   // the object's geometry feature (env.object_features)
  std::size_t t = 0, start = 0;  // the current and the first frame of the episode
  bool done = true;
  std::vector<double> cum, target, previous_action, reset_qpos;
  WorldState state{0, 0};
  std::vector<Eigen::Vector3d> tips, previous_tips;
  std::vector<Eigen::Quaterniond> tip_rotations, previous_tip_rotations;
  Eigen::Vector3d palm = Eigen::Vector3d::Zero();
  MetricsAccumulator metrics;
  double episode_reward = 0;
  std::vector<double> recorded_object, recorded_qpos, recorded_contacts, recorded_actions, recorded_rewards;
  bool object_observed = false;  // observe_object(): the observation's object comes from outside
  double observed_pose[7] = {0, 0, 0, 1, 0, 0, 0}, observed_velocity[6] = {0, 0, 0, 0, 0, 0};
  std::chrono::steady_clock::duration physics_time{}, step_time{};
};

TrackingEnv::TrackingEnv(const Experiment& experiment, const ReferenceSet& references, std::size_t worlds)
    : experiment_(experiment),
      references_(references),
      config_(experiment.config.env),
      dofs_(experiment.scene.dof_count()),
      obs_dim_(observation_size(dofs_, experiment.hand.fingertips.size(), experiment.config.env.goal_rotation)),
      control_dt_(experiment.scene.timestep_s * experiment.scene.substeps),
      substeps_(experiment.scene.substeps),
      action_rule_(config_.action, control_dt_, experiment.scene.dof_lower(), experiment.scene.dof_upper()),
      points_(experiment.scene, experiment.hand),
      control_step_(action_rule_, points_, config_.reward, substeps_) {
  const Scene& scene = experiment.scene;
  if (config_.object_features) {
    const std::string path = features_path(experiment.config.features, experiment.config.references);
    for (auto& [id, v] : read_object_features(path).by_object) features_[id] = std::move(v);
    feature_dim_ = features_.empty() ? 0 : features_.begin()->second.size();
    obs_dim_ += feature_dim_;
    for (const auto& [id, object] : references.objects)
      if (!features_.count(id))
        throw InputError(path + ": no feature for object '" + id + "' of " + experiment.config.references.path +
                         " (run `dextrack features` on these references)");
  }
  slots_.resize(worlds > 0 ? worlds : config_.worlds);
  for (Slot& s : slots_) {
    s.cum.assign(dofs_, 0.0);
    s.target.assign(dofs_, 0.0);
    s.previous_action.assign(dofs_, 0.0);
    s.reset_qpos.assign(dofs_, 0.0);
    s.state = WorldState(dofs_, scene.bodies.size());
    s.tips.assign(points_.fingertips(), Eigen::Vector3d::Zero());
    s.previous_tips = s.tips;
    s.tip_rotations.assign(points_.fingertips(), Eigen::Quaterniond::Identity());
    s.previous_tip_rotations = s.tip_rotations;
  }
  observations_.assign(slots_.size() * obs_dim_, 0.0);
  rewards_.assign(slots_.size(), 0.0);
  arena_ = std::make_unique<oneapi::tbb::task_arena>(static_cast<int>(std::max(1u, config_.threads)));
}

TrackingEnv::~TrackingEnv() {
  // A step still in flight uses the slots: wait for it. Its error, if any, was the caller's to
  // collect in finish_steps(); a destructor has nowhere to report it.
  try {
    finish_steps();
  } catch (...) {
  }
}

std::size_t TrackingEnv::worlds() const { return slots_.size(); }
bool TrackingEnv::done(std::size_t world) const { return slots_[world].done; }
bool TrackingEnv::active(std::size_t world) const { return slots_[world].reference != nullptr; }
const Reference* TrackingEnv::reference(std::size_t world) const { return slots_[world].reference; }
std::size_t TrackingEnv::frame(std::size_t world) const { return slots_[world].t; }
double TrackingEnv::episode_reward(std::size_t world) const { return slots_[world].episode_reward; }
const WorldState& TrackingEnv::state(std::size_t world) const { return slots_[world].state; }
const double* TrackingEnv::cumulative_residual(std::size_t world) const { return slots_[world].cum.data(); }
const double* TrackingEnv::baseline(std::size_t world) const { return slots_[world].baseline; }
const double* TrackingEnv::targets(std::size_t world) const { return slots_[world].target.data(); }
void TrackingEnv::save_world(std::size_t world, std::vector<double>& buffer) const { slots_[world].world->save(buffer); }
PhysicsModel& TrackingEnv::model(std::size_t world) { return *model_for(slots_[world].object_id); }

TrackingEnv::Timing TrackingEnv::timing() const {
  Timing t;
  for (const Slot& s : slots_) {
    t.physics_s += std::chrono::duration<double>(s.physics_time).count();
    t.step_s += std::chrono::duration<double>(s.step_time).count();
  }
  t.reset_s = std::chrono::duration<double>(reset_time_).count();
  t.worlds_created = worlds_created_;
  return t;
}

const std::vector<double>& TrackingEnv::recorded_object(std::size_t world) const { return slots_[world].recorded_object; }
const std::vector<double>& TrackingEnv::recorded_qpos(std::size_t world) const { return slots_[world].recorded_qpos; }
const std::vector<double>& TrackingEnv::recorded_contacts(std::size_t world) const { return slots_[world].recorded_contacts; }
const std::vector<double>& TrackingEnv::recorded_actions(std::size_t world) const { return slots_[world].recorded_actions; }
const std::vector<double>& TrackingEnv::recorded_rewards(std::size_t world) const { return slots_[world].recorded_rewards; }

std::shared_ptr<PhysicsModel> TrackingEnv::model_for(const std::string& object_id) {
  auto it = models_.find(object_id);
  if (it != models_.end()) return it->second;
  const ObjectModel& object = references_.object(object_id);
  const Scene scene = build_scene(experiment_.hand, experiment_.config.scene, object, Pose{});
  auto model = PhysicsModel::compile(experiment_.physics, scene);
  models_[object_id] = model;
  return model;
}

const double* TrackingEnv::default_baseline(Slot& s, const Reference& ref) {
  // The environment's own references keep theirs (the squeeze solves a least squares per frame);
  // any other (a caller's copy) gets its own, made at every reset.
  const auto& sequences = references_.sequences;
  const bool own = !sequences.empty() && &ref >= sequences.data() && &ref < sequences.data() + sequences.size();
  if (!own) {
    dt::default_baseline(experiment_, references_.object(ref.object_id), ref, s.own_baseline);
    return s.own_baseline.data();
  }
  const std::lock_guard<std::mutex> lock(baselines_mutex_);
  std::vector<double>& kept = baselines_[&ref];
  if (kept.empty()) dt::default_baseline(experiment_, references_.object(ref.object_id), ref, kept);
  return kept.data();
}

void TrackingEnv::reset(std::size_t i, const Reference& ref, std::size_t frame, const double* baseline) {
  const auto started = std::chrono::steady_clock::now();
  Slot& s = slots_.at(i);
  if (ref.dofs != dofs_) throw Error("reference '" + ref.name + "' has " + std::to_string(ref.dofs) + " DoF, the hand " + std::to_string(dofs_));
  if (frame + 1 >= ref.frames()) throw Error("reference '" + ref.name + "': cannot start at its last frame");
  if (!s.world || s.object_id != ref.object_id) {
    if (s.world) keep_spare(s.object_id, std::move(s.world));
    auto& spares = spare_worlds_[ref.object_id];
    if (!spares.empty()) {
      s.world = std::move(spares.back());
      spares.pop_back();
      --spare_count_;
    } else {
      s.world = model_for(ref.object_id)->create_world();
      ++worlds_created_;
    }
    s.object_id = ref.object_id;
  }
  if (feature_dim_ > 0) s.feature = features_.at(ref.object_id).data();
  s.reference = &ref;
  if (baseline) {
    s.baseline = baseline;  // a controller's rollout or a demonstration: used as it is
  } else if (has_default_baseline(config_.action)) {
    s.baseline = default_baseline(s, ref);
  } else {
    s.baseline = ref.hand_qpos.data();
  }
  s.t = frame;
  s.start = frame;
  s.done = false;
  s.episode_reward = 0;
  s.object_observed = false;
  s.metrics = MetricsAccumulator::for_table(experiment_.config.scene.table.enabled, experiment_.config.scene.table.height);
  std::fill(s.cum.begin(), s.cum.end(), 0.0);
  std::fill(s.previous_action.begin(), s.previous_action.end(), 0.0);
  std::copy(ref.qpos(frame), ref.qpos(frame) + dofs_, s.reset_qpos.begin());
  double object[7];
  pose_to7(ref.object_pose(frame), object);
  s.world->reset(s.reset_qpos, object);
  s.recorded_object.clear();
  s.recorded_qpos.clear();
  s.recorded_contacts.clear();
  s.recorded_actions.clear();
  s.recorded_rewards.clear();
  if (recording_) {
    s.recorded_object.reserve(7 * ref.frames());
    s.recorded_qpos.reserve(dofs_ * ref.frames());
    s.recorded_contacts.reserve(ref.frames());
    s.recorded_actions.reserve(dofs_ * ref.frames());
    s.recorded_rewards.reserve(ref.frames());
  }
  s.world->read(s.state, false);
  update_tips(s, true);
  observe(s, observations_.data() + i * obs_dim_);
  rewards_[i] = 0;
  reset_time_ += std::chrono::steady_clock::now() - started;
}

void TrackingEnv::keep_spare(const std::string& object_id, std::unique_ptr<World> world) {
  spare_worlds_[object_id].push_back(std::move(world));
  // At most one spare per slot in all: past that, the object with the most spares gives one up.
  if (++spare_count_ <= slots_.size()) return;
  auto most = spare_worlds_.begin();
  for (auto it = spare_worlds_.begin(); it != spare_worlds_.end(); ++it)
    if (it->second.size() > most->second.size()) most = it;
  most->second.pop_back();
  --spare_count_;
}

void TrackingEnv::update_tips(Slot& s, bool first) {
  std::swap(s.previous_tips, s.tips);
  std::swap(s.previous_tip_rotations, s.tip_rotations);
  points_.compute(s.state, s.tips.data(), s.tip_rotations.data(), s.palm);
  if (first) {
    s.previous_tips = s.tips;
    s.previous_tip_rotations = s.tip_rotations;
  }
}

void TrackingEnv::step(const double* actions) {
  arena_->execute([&] { step_worlds(actions, 0, 1); });
}

void TrackingEnv::start_step(const double* actions, std::size_t first, std::size_t stride) {
  if (stride == 0 || first >= slots_.size())
    throw Error("start_step: world " + std::to_string(first) + " with stride " + std::to_string(stride) + " of " +
                std::to_string(slots_.size()) + " worlds");
  // The task runs on the arena's worker while this thread returns; a one-thread arena has none, so
  // it waits for finish_steps().
  arena_->execute([&, actions, first, stride] {
    started_.run([this, actions, first, stride] { step_worlds(actions, first, stride); });
  });
}

void TrackingEnv::finish_steps() {
  arena_->execute([&] { started_.wait(); });
}

void TrackingEnv::step_worlds(const double* actions, std::size_t first, std::size_t stride) {
  const std::size_t count = (slots_.size() - first + stride - 1) / stride;
  oneapi::tbb::parallel_for(std::size_t{0}, count, [&](std::size_t k) {
    const std::size_t i = first + k * stride;
    Slot& s = slots_[i];
    if (s.done || s.reference == nullptr) {
      rewards_[i] = 0;
      return;
    }
    step_world(s, actions + i * dofs_);
  });
}

void TrackingEnv::step_world(Slot& s, const double* action) {
  const auto started = std::chrono::steady_clock::now();
  const Reference& ref = *s.reference;
  const std::size_t next = s.t + 1;
  std::copy(action, action + dofs_, s.previous_action.begin());
  std::swap(s.previous_tips, s.tips);  // the tips' velocities in the observation
  std::swap(s.previous_tip_rotations, s.tip_rotations);
  const RewardTerms r = control_step_(*s.world, {s.state, s.cum.data(), s.target.data(), s.tips.data(), s.tip_rotations.data(), s.palm},
                                      ref, next, s.baseline + next * dofs_, action, recording_, &s.physics_time);
  const Pose object = pose_from7(s.state.object_pose);
  const Pose object_ref = ref.object_pose(next);
  s.metrics.add(object, object_ref, ref.object_symmetry, s.state.hand_qpos.data(), ref.qpos(next), dofs_);
  s.done = episode_over(config_, next, ref.frames(), s.metrics, r);
  double reward = r.total();
  if (s.done) reward += early_end_charge(reward, next, ref.frames());
  s.episode_reward += reward;
  if (recording_) {
    s.recorded_object.insert(s.recorded_object.end(), s.state.object_pose, s.state.object_pose + 7);
    s.recorded_qpos.insert(s.recorded_qpos.end(), s.state.hand_qpos.begin(), s.state.hand_qpos.end());
    const std::size_t held = std::min(s.state.contact_count, s.state.contacts.size());
    int touching = 0;
    for (std::size_t c = 0; c < held; ++c) touching += s.state.contacts[c].other_body == experiment_.scene.object_body;
    s.recorded_contacts.push_back(touching);
    s.recorded_actions.insert(s.recorded_actions.end(), action, action + dofs_);
    s.recorded_rewards.push_back(reward);
  }
  s.t = next;
  const std::size_t i = static_cast<std::size_t>(&s - slots_.data());
  observe(s, observations_.data() + i * obs_dim_);
  rewards_[i] = reward;
  s.step_time += std::chrono::steady_clock::now() - started;
}

void TrackingEnv::observe(Slot& s, double* o) const {
  const ObservationInput in{s.state,
                            s.tips.data(),
                            s.tip_rotations.data(),
                            s.previous_tips.data(),
                            s.previous_tip_rotations.data(),
                            s.tips.size(),
                            s.palm,
                            s.previous_action.data(),
                            s.object_observed ? s.observed_pose : s.state.object_pose,
                            s.object_observed ? s.observed_velocity : s.state.object_velocity,
                            *s.reference,
                            std::min(s.t + 1, s.reference->frames() - 1),
                            s.cum.data(),
                            s.feature,
                            feature_dim_,
                            control_dt_,
                            config_.goal_rotation};
  write_observation(in, o);
}

void TrackingEnv::observe_object(std::size_t world, const double* pose7, const double* velocity6) {
  Slot& s = slots_.at(world);
  s.object_observed = true;
  std::copy(pose7, pose7 + 7, s.observed_pose);
  std::copy(velocity6, velocity6 + 6, s.observed_velocity);
  if (s.reference) observe(s, observations_.data() + world * obs_dim_);
}

SequenceMetrics TrackingEnv::metrics(std::size_t world) const {
  const Slot& s = slots_.at(world);
  // A finished episode is scored over its whole reference: frames it never reached count as failed.
  const std::size_t reference_frames = s.reference && s.done ? s.reference->frames() - 1 - s.start : 0;
  SequenceMetrics m = s.metrics.finish(default_thresholds(), reference_frames);
  m.episode_reward = s.episode_reward;
  if (s.reference) {
    m.name = s.reference->name;
    m.split = s.reference->split;
    m.object = s.reference->object_id;
    m.motion = s.reference->motion;
  }
  return m;
}

}  // namespace dt
