#include "core/deploy/deploy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <thread>

#include "core/adapters/perception.hpp"
#include "core/adapters/physics.hpp"
#include "core/adapters/robot.hpp"
#include "core/common/atomic_file.hpp"
#include "core/common/error.hpp"
#include "core/common/log.hpp"
#include "core/common/progress.hpp"
#include "core/deploy/plant.hpp"
#include "core/env/tracking_env.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/setup/experiment_references.hpp"

namespace dt {
namespace fs = std::filesystem;

namespace {

// The dry run's stand-in for the real hand and object: one simulated world per object, its hand
// driven to the goals the robot received.
class StandIn {
 public:
  StandIn(const Experiment& e, const ReferenceSet& refs) : e_(e), refs_(refs), state_(e.scene.dof_count(), e.scene.bodies.size()) {}

  void reset(const Reference& ref) {
    if (!world_ || object_ != ref.object_id) {
      auto it = models_.find(ref.object_id);
      if (it == models_.end()) {
        const Scene scene = build_scene(e_.hand, e_.config.scene, refs_.object(ref.object_id), Pose{});
        it = models_.emplace(ref.object_id, PhysicsModel::compile(e_.physics, scene)).first;
      }
      world_.reset();
      world_ = it->second->create_world();
      object_ = ref.object_id;
    }
    qpos_.assign(ref.qpos(0), ref.qpos(0) + ref.dofs);
    double object[7];
    pose_to7(ref.object_pose(0), object);
    world_->reset(qpos_, object);
    world_->read(state_, true);
  }
  void step(const double* targets) {
    world_->set_targets(targets, state_.hand_qpos.size());
    world_->step(e_.scene.substeps);
    world_->read(state_, true);
  }
  const WorldState& state() const { return state_; }
  int object_contacts() const {
    int n = 0;
    const std::size_t held = std::min(state_.contact_count, state_.contacts.size());
    for (std::size_t c = 0; c < held; ++c) n += state_.contacts[c].other_body == e_.scene.object_body;
    return n;
  }

 private:
  const Experiment& e_;
  const ReferenceSet& refs_;
  std::map<std::string, std::shared_ptr<PhysicsModel>> models_;
  std::unique_ptr<World> world_;
  std::string object_;
  std::vector<double> qpos_;
  WorldState state_;
};

// Replays logged PD targets (cycles x dofs) in a fresh world from the reference's first frame;
// `advanced[k]`: cycle k moved the reference one frame on (it was not a hold).
SequenceMetrics replay_commands(const Experiment& e, const ReferenceSet& refs, const Reference& ref,
                                const std::vector<double>& targets, const std::vector<char>& advanced) {
  StandIn world(e, refs);
  world.reset(ref);
  const std::size_t D = ref.dofs;
  MetricsAccumulator m = MetricsAccumulator::for_table(e.config.scene.table.enabled, e.config.scene.table.height);
  std::size_t frame = 0;
  for (std::size_t k = 0; k < advanced.size(); ++k) {
    world.step(targets.data() + k * D);
    if (!advanced[k]) continue;
    ++frame;
    m.add(pose_from7(world.state().object_pose), ref.object_pose(frame), ref.object_symmetry, world.state().hand_qpos.data(),
          ref.qpos(frame), D);
    if (m.lost()) break;
  }
  SequenceMetrics out = m.finish(default_thresholds(), ref.frames() - 1);
  out.name = ref.name;
  out.split = ref.split;
  out.object = ref.object_id;
  out.motion = ref.motion;
  return out;
}

// The per-cycle log: 13 columns of the cycle, then the command and the read positions (dofs each).
void write_cycle_log(const std::string& path, const std::vector<double>& rows, std::size_t D) {
  const std::size_t columns = 13 + 2 * D;
  std::ostringstream csv;
  csv << "cycle,time_s,frame,hold,perception_valid,perception_age_s,object_x,object_y,object_z,truth_x,truth_y,truth_z,"
         "cycle_ms";
  for (std::size_t d = 0; d < D; ++d) csv << ",command_" << d;
  for (std::size_t d = 0; d < D; ++d) csv << ",read_" << d;
  csv << "\n" << std::setprecision(9);
  for (std::size_t row = 0; row * columns < rows.size(); ++row) {
    for (std::size_t k = 0; k < columns; ++k) csv << (k ? "," : "") << rows[row * columns + k];
    csv << "\n";
  }
  write_file_atomic(path, csv.str());
}

}  // namespace

std::vector<const Reference*> select_deploy_sequences(const ReferenceSet& refs, const DeployConfig& deploy,
                                                      const EvalConfig& eval, const ConfigSource& source) {
  std::vector<const Reference*> out = sequences_named(refs, deploy.sequences, source.where("deploy.sequences"));
  if (!out.empty()) return out;
  for (const Reference* r : select_splits(refs, eval, source)) {
    if (out.size() >= deploy.count) break;
    out.push_back(r);
  }
  return out;
}

namespace {

// One deployment: the plugins, the sim-in-the-loop hand, the command limits, the clock; runs its
// sequences one after another (approach, then the control cycles).
class DeployLoop {
 public:
  DeployLoop(const Experiment& e, const ReferenceSet& refs, Controller& controller, const PluginHost& host,
             const DeployOptions& opt, long total_frames)
      : e_(e),
        refs_(refs),
        c_(e.config.deploy),
        opt_(opt),
        controller_(controller),
        D_(e.scene.dof_count()),
        cycle_s_(1.0 / c_.rate_hz),
        perception_(make_perception(e, host, opt)),
        plant_(e, host, opt.dry_run),
        filter_(e, refs, 1),
        stand_in_(e, refs),
        limiter_(command_limits(e, cycle_s_)),
        hand_(D_), action_(D_), want_(D_), cmd_(D_), plant_targets_(D_),
        progress_(std::string("deploy") + (opt.dry_run ? " (dry run)" : ""), total_frames, "frames") {
    plant_.start(hand_.data());
    started_ = std::chrono::steady_clock::now();
  }

  Plant& plant() { return plant_; }

  // One sequence, its cycles logged to `csv`; its trajectory (what the hand and object did) into
  // `trajectory`.
  DeployedSequence run(const Reference& ref, const std::string& csv, Trajectory& trajectory) {
    DeployedSequence out;
    if (!initial_wrist_) initial_wrist_ = ref.qpos(0);
    if (!approach(ref)) {
      out.stopped = "robot in its safe state while approaching: " + plant_.fault();
      out.fault_cycle = static_cast<long>(cycle_);
      return out;
    }
    begin(ref);
    Sequence s(e_, ref, cmd_);
    double object0[7];
    pose_to7(ref.object_pose(0), object0);
    s.tracker.reset(object0, clock_s());
    trajectory.object.reserve(7 * s.T);  // nothing in the loop allocates
    trajectory.qpos.reserve(D_ * s.T);
    trajectory.contacts.reserve(s.T);
    while (s.t + 1 < s.T && cycle(ref, s, out, trajectory)) pace();
    frames_done_ += static_cast<long>(s.T - 1 - s.t);  // the frames a sequence that ended early did not reach
    if (opt_.show_progress) progress_.update(frames_done_);
    out.writes = plant_.writes();
    out.mean_cycle_ms = out.cycles ? s.cycle_ms_sum / static_cast<double>(out.cycles) : 0.0;
    out.metrics = s.metrics.finish(default_thresholds(), s.T - 1);
    out.metrics.name = ref.name;
    out.metrics.split = ref.split;
    out.metrics.object = ref.object_id;
    out.metrics.motion = ref.motion;
    if (plant_.dry_run()) out.replayed = replay_commands(e_, refs_, ref, s.logged_targets, s.advanced);
    out.csv = csv;
    write_cycle_log(out.csv, s.log_rows, D_);
    return out;
  }

  void finish() {
    if (opt_.show_progress) progress_.finish();
  }

 private:
  // What one sequence's cycles accumulate.
  struct Sequence {
    Sequence(const Experiment& e, const Reference& ref, const std::vector<double>& cmd)
        : T(ref.frames()),
          metrics(MetricsAccumulator::for_table(e.config.scene.table.enabled, e.config.scene.table.height)),
          previous_cmd(cmd) {
      const std::size_t D = ref.dofs;
      log_rows.reserve((T + 64) * (13 + 2 * D));
      logged_targets.reserve((T + 64) * D);
    }
    std::size_t T, t = 0;
    ObjectTracker tracker;
    std::vector<double> log_rows, logged_targets;
    std::vector<char> advanced;
    MetricsAccumulator metrics;
    std::vector<double> previous_cmd;
    double cycle_ms_sum = 0;
  };

  static std::unique_ptr<Perception> make_perception(const Experiment& e, const PluginHost& host, const DeployOptions& opt) {
    const DeployConfig& c = e.config.deploy;
    std::string plugin = c.perception.plugin;
    std::map<std::string, std::string> options = c.perception.options;
    if (opt.dry_run && !host.get(plugin, DT_KIND_PERCEPTION)->has(DT_PERCEPTION_CAP_NEEDS_TRUTH))
      plugin = c.dry_run_perception, options = {};
    for (const auto& [k, v] : opt.perception_options) options[k] = v;
    auto perception = std::make_unique<Perception>(host.get(plugin, DT_KIND_PERCEPTION), options, c.seed);
    if (perception->needs_truth() && !opt.dry_run)  // refused before the robot is touched
      throw ConfigError(e.config.where("deploy.perception") + ": " + plugin +
                        " needs the true object pose, which only a dry run has (--dry-run)");
    return perception;
  }

  static CommandLimits command_limits(const Experiment& e, double cycle_s) {
    const DeployConfig& c = e.config.deploy;
    const std::size_t D = e.scene.dof_count();
    CommandLimits limits{e.scene.dof_lower(), e.scene.dof_upper(), std::vector<double>(D)};
    for (std::size_t d = 0; d < D; ++d)
      limits.max_step[d] = cycle_s * (d < 3 ? c.wrist_max_speed : d < 6 ? c.wrist_max_angular_speed : c.finger_max_velocity);
    return limits;
  }

  double clock_s() const {
    return c_.realtime ? std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count()
                       : static_cast<double>(cycle_) * cycle_s_;
  }
  void pace() {
    ++cycle_;
    if (c_.realtime) std::this_thread::sleep_until(started_ + std::chrono::duration<double>(static_cast<double>(cycle_) * cycle_s_));
  }

  // Moves to the first frame at the rate limits; false when the robot went to its safe state.
  bool approach(const Reference& ref) {
    if (plant_.dry_run()) plant_.follow_goals(true);
    limiter_.reset(hand_.data());
    bool reached = false;
    for (std::size_t k = 0; k < static_cast<std::size_t>(c_.approach_s * c_.rate_hz) + 1 && !reached; ++k) {
      std::copy(ref.qpos(0), ref.qpos(0) + D_, want_.begin());
      if (plant_.wrist_fixed()) std::copy(hand_.begin(), hand_.begin() + 6, want_.begin());
      limiter_.limit(want_.data(), cmd_.data());
      if (!plant_.write(cmd_.data()) || !plant_.read(hand_.data())) break;
      reached = true;
      for (std::size_t d = 0; d < D_; ++d) reached = reached && std::abs(cmd_[d] - want_[d]) < 1e-9;
      pace();
    }
    if (!plant_.active()) return false;
    if (!reached) log::write(log::Level::warning, "deploy", ref.name + ": the first frame was not reached in deploy.approach_s");
    return true;
  }

  // The stand-in world, the simulated hand and the first targets at the reference's first frame.
  void begin(const Reference& ref) {
    const bool dry = plant_.dry_run(), wrist_fixed = plant_.wrist_fixed();
    if (dry) {
      stand_in_.reset(ref);
      if (wrist_fixed) {  // the stand-in hand is mounted at the first reference's wrist
        std::vector<double> q(ref.qpos(0), ref.qpos(0) + D_);
        std::copy(initial_wrist_, initial_wrist_ + 6, q.begin());
        stand_in_.step(q.data());
      }
      plant_.follow_goals(false);
      plant_.set_present(stand_in_.state());
    }
    filter_.reset(0, ref);
    limiter_.reset(filter_.state(0).hand_qpos.data());
    set_plant_targets(filter_.state(0).hand_qpos.data());
  }

  // What the hand is driven to for `command`: the goals as its device received them in a dry run.
  void set_plant_targets(const double* command) {
    if (plant_.dry_run()) plant_.goals_as_sent(command, plant_targets_.data());
    else std::copy(command, command + D_, plant_targets_.begin());
    if (plant_.wrist_fixed()) std::copy(initial_wrist_, initial_wrist_ + 6, plant_targets_.begin());
  }

  // Sends the robot to its safe state (when `why` is new) and ends the sequence.
  bool stop(DeployedSequence& out, const std::string& why, bool safe_stop, long fault_cycle) {
    if (safe_stop) plant_.safe_stop(why);
    out.stopped = safe_stop ? plant_.fault() : why;
    out.fault_cycle = fault_cycle;
    return false;
  }

  // One control cycle: read, perceive, act (or hold), command, log; false when the sequence ends.
  bool cycle(const Reference& ref, Sequence& s, DeployedSequence& out, Trajectory& trajectory) {
    const bool dry = plant_.dry_run();
    const auto cycle_start = std::chrono::steady_clock::now();
    const double now = clock_s();
    const long this_cycle = static_cast<long>(out.cycles);
    if (opt_.before_cycle) opt_.before_cycle(out.cycles, plant_.robot());
    if (!plant_.read(hand_.data())) return stop(out, "robot in its safe state: " + plant_.fault(), false, this_cycle);
    const WorldState& truth = stand_in_.state();
    dt_pose_estimate estimate{};
    try {
      if (perception_->needs_truth()) perception_->feed_truth(now, truth.object_pose);
      estimate = perception_->poll(now);
    } catch (const std::exception& error) {
      return stop(out, std::string("perception failed: ") + error.what(), true, this_cycle);
    }
    s.tracker.update(estimate);
    const double age = s.tracker.age(now);
    if (age > c_.abort_after_s) {
      std::ostringstream why;
      why << "no object pose for " << std::fixed << std::setprecision(2) << age << " s (deploy.abort_after_s)";
      out.stopped = why.str();
      return false;
    }
    const bool hold = age > c_.hold_after_s;
    if (!hold) {
      try {
        filter_.observe_object(0, s.tracker.pose(), s.tracker.velocity());
        controller_.act(filter_.observations(), 1, filter_.observation_dim(), action_.data(), D_);
        for (double a : action_)
          if (!std::isfinite(a)) throw Error("a non-finite action");
        filter_.step(action_.data());
      } catch (const std::exception& error) {  // a diverged simulation, a failing learner
        return stop(out, std::string("the controller failed: ") + error.what(), true, this_cycle);
      }
      const double* wanted = c_.target == "sim_state" ? filter_.state(0).hand_qpos.data() : filter_.targets(0);
      std::copy(wanted, wanted + D_, want_.begin());
      if (plant_.wrist_fixed()) std::copy(limiter_.last().begin(), limiter_.last().begin() + 6, want_.begin());
      if (!limiter_.limit(want_.data(), cmd_.data()))
        return stop(out, "the controller produced a non-finite command", true, this_cycle);
      if (!plant_.write(cmd_.data())) return stop(out, "robot in its safe state: " + plant_.fault(), false, this_cycle);
      const CommandLimits& L = limiter_.limits();
      for (std::size_t d = 0; d < D_; ++d) {
        if (d >= 6) out.max_finger_step = std::max(out.max_finger_step, std::abs(cmd_[d] - s.previous_cmd[d]));
        out.max_command_excess = std::max({out.max_command_excess, L.lower[d] - cmd_[d], cmd_[d] - L.upper[d]});
      }
      s.previous_cmd = cmd_;
      set_plant_targets(cmd_.data());
    } else {
      ++out.held_cycles;
    }
    // The world the hand acts on: the stand-in in a dry run, perception's view on hardware.
    const double* object_now = s.tracker.pose();
    const double* hand_now = hand_.data();
    if (dry) {
      stand_in_.step(plant_targets_.data());
      plant_.set_present(stand_in_.state());
      object_now = stand_in_.state().object_pose;
      hand_now = stand_in_.state().hand_qpos.data();
    }
    s.logged_targets.insert(s.logged_targets.end(), plant_targets_.begin(), plant_targets_.end());
    s.advanced.push_back(!hold);
    if (!hold) {
      ++s.t;
      s.metrics.add(pose_from7(object_now), ref.object_pose(s.t), ref.object_symmetry, hand_now, ref.qpos(s.t), D_);
      trajectory.object.insert(trajectory.object.end(), object_now, object_now + 7);
      trajectory.qpos.insert(trajectory.qpos.end(), hand_now, hand_now + D_);
      trajectory.contacts.push_back(dry ? stand_in_.object_contacts() : 0);
      if (opt_.show_progress) progress_.update(++frames_done_);
    }
    // The object fell off the table (or the simulation diverged): as in eval, the sequence ends
    // here, a failure whose missing frames count with the errors of its last one.
    const bool lost = !hold && s.metrics.lost();
    const double cycle_ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - cycle_start).count();
    const double row[13] = {static_cast<double>(cycle_), now, static_cast<double>(s.t), hold ? 1.0 : 0.0,
                            static_cast<double>(estimate.valid), age, s.tracker.pose()[0], s.tracker.pose()[1],
                            s.tracker.pose()[2], truth.object_pose[0], truth.object_pose[1], truth.object_pose[2], cycle_ms};
    s.log_rows.insert(s.log_rows.end(), row, row + 13);
    s.log_rows.insert(s.log_rows.end(), cmd_.begin(), cmd_.end());
    s.log_rows.insert(s.log_rows.end(), hand_.begin(), hand_.end());
    ++out.cycles;
    s.cycle_ms_sum += cycle_ms;
    out.max_cycle_ms = std::max(out.max_cycle_ms, cycle_ms);
    if (cycle_ms > 1e3 * cycle_s_) ++out.overruns;
    if (cycle_ms > 1e3 * c_.watchdog_s) {
      std::ostringstream why;
      why << "watchdog: a cycle took " << std::fixed << std::setprecision(1) << cycle_ms << " ms (deploy.watchdog_s "
          << 1e3 * c_.watchdog_s << " ms)";
      plant_.safe_stop(why.str());
      out.stopped = why.str();
      out.fault_cycle = static_cast<long>(out.cycles - 1);
      return false;
    }
    return !lost;
  }

  const Experiment& e_;
  const ReferenceSet& refs_;
  const DeployConfig& c_;
  const DeployOptions& opt_;
  Controller& controller_;
  const std::size_t D_;
  const double cycle_s_;
  std::unique_ptr<Perception> perception_;
  Plant plant_;
  TrackingEnv filter_;  // the sim-in-the-loop hand, with the training settings
  StandIn stand_in_;
  CommandLimiter limiter_;
  std::vector<double> hand_, action_, want_, cmd_, plant_targets_;
  Progress progress_;
  std::chrono::steady_clock::time_point started_;
  std::size_t cycle_ = 0;
  long frames_done_ = 0;
  const double* initial_wrist_ = nullptr;  // a fixed wrist stays at the first reference's
};

}  // namespace

DeployResult deploy(const Experiment& e, const ReferenceSet& refs, const std::vector<const Reference*>& sequences,
                    Controller& controller, const PluginHost& host, const std::string& run_dir,
                    const DeployOptions& opt) {
  const double cycle_s = 1.0 / e.config.deploy.rate_hz, control_dt = e.scene.timestep_s * e.scene.substeps;
  if (std::abs(cycle_s - control_dt) > 1e-9)
    log::write(log::Level::warning, "deploy",
               "deploy.rate_hz gives a " + std::to_string(cycle_s) + " s cycle, the controller was trained at " +
                   std::to_string(control_dt) + " s: it sees another time step than in training");
  long total_frames = 0;
  for (const Reference* r : sequences) total_frames += static_cast<long>(r->frames() - 1);
  DeployLoop loop(e, refs, controller, host, opt, total_frames);
  Plant& plant = loop.plant();

  DeployResult result;
  result.bring_up = plant.bring_up_report();
  result.eval.controller = "deploy" + std::string(opt.dry_run ? " (dry run) " : " ") + controller.name();
  fs::create_directories(fs::path(run_dir) / "cycles");
  for (const Reference* ref : sequences) {
    if (plant.robot().state() != RobotState::active) break;
    Trajectory trajectory;
    DeployedSequence out = loop.run(*ref, (fs::path(run_dir) / "cycles" / (ref->name + ".csv")).string(), trajectory);
    if (out.csv.empty()) {  // it never got past the approach
      result.sequences.push_back(std::move(out));
      break;
    }
    result.eval.sequences.push_back(out.metrics);
    result.eval.trajectories[ref->name] = std::move(trajectory);
    result.sequences.push_back(std::move(out));
    if (!result.sequences.back().stopped.empty() && plant.robot().state() != RobotState::active) break;
  }
  loop.finish();
  result.robot_fault = plant.fault();
  plant.stop();
  std::vector<const Reference*> ran;  // a fault can stop the loop before every sequence
  for (const Reference* r : sequences)
    for (const SequenceMetrics& m : result.eval.sequences)
      if (m.name == r->name) ran.push_back(r);
  result.eval.splits = summarise_splits(ran, result.eval.sequences);
  result.eval.floor = static_object_floor(ran).splits;
  return result;
}

}  // namespace dt
