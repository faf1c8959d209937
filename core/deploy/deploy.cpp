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
    m.add(pose_from7(world.state().object_pose), ref.object_pose(frame), world.state().hand_qpos.data(), ref.qpos(frame), D);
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

std::vector<const Reference*> select_deploy_sequences(const ReferenceSet& refs, const ExperimentConfig& config) {
  std::vector<const Reference*> out;
  if (!config.deploy.sequences.empty()) {
    for (const std::string& name : config.deploy.sequences) {
      const Reference* found = refs.find(name);
      if (!found) throw ConfigError(config.where("deploy.sequences") + ": no sequence '" + name + "' in " + config.references.path);
      out.push_back(found);
    }
    return out;
  }
  for (const Reference* r : select_splits(refs, config)) {
    if (out.size() >= config.deploy.count) break;
    out.push_back(r);
  }
  return out;
}

DeployResult deploy(const Experiment& e, const ReferenceSet& refs, const std::vector<const Reference*>& sequences,
                    Controller& controller, const PluginHost& host, const std::string& run_dir,
                    const DeployOptions& opt) {
  const DeployConfig& c = e.config.deploy;
  const std::size_t D = e.scene.dof_count();
  const double cycle_s = 1.0 / c.rate_hz, control_dt = e.scene.timestep_s * e.scene.substeps;
  if (std::abs(cycle_s - control_dt) > 1e-9)
    log::write(log::Level::warning, "deploy",
               "deploy.rate_hz gives a " + std::to_string(cycle_s) + " s cycle, the controller was trained at " +
                   std::to_string(control_dt) + " s: it sees another time step than in training");

  // --- the plugins (and, in a dry run, what stands in for the hardware) ---
  std::string perception_plugin = c.perception.plugin;
  std::map<std::string, std::string> perception_options = c.perception.options;
  if (opt.dry_run && !host.get(perception_plugin, DT_KIND_PERCEPTION)->has(DT_PERCEPTION_CAP_NEEDS_TRUTH))
    perception_plugin = c.dry_run_perception, perception_options = {};
  for (const auto& [k, v] : opt.perception_options) perception_options[k] = v;
  Perception perception(host.get(perception_plugin, DT_KIND_PERCEPTION), perception_options, c.seed);
  if (perception.needs_truth() && !opt.dry_run)
    throw ConfigError(e.config.where("deploy.perception") + ": " + perception_plugin +
                      " needs the true object pose, which only a dry run has (--dry-run)");
  // The hand (and the arm); in a dry run, the robot plugin's stand-in for its device.
  const bool dry = opt.dry_run;
  Plant plant(e, host, dry);
  const bool wrist_fixed = plant.wrist_fixed();

  TrackingEnv filter(e, refs, 1);  // the sim-in-the-loop hand, with the training settings
  StandIn stand_in(e, refs);
  CommandLimits limits{e.scene.dof_lower(), e.scene.dof_upper(), std::vector<double>(D)};
  for (std::size_t d = 0; d < D; ++d)
    limits.max_step[d] = cycle_s * (d < 3 ? c.wrist_max_speed : d < 6 ? c.wrist_max_angular_speed : c.finger_max_velocity);
  CommandLimiter limiter(limits);
  const CommandLimits& L = limiter.limits();

  std::vector<double> hand(D), action(D), want(D), cmd(D), plant_targets(D);
  plant.start(hand.data());

  DeployResult result;
  result.bring_up = plant.bring_up_report();
  result.eval.controller = "deploy" + std::string(opt.dry_run ? " (dry run) " : " ") + controller.name();
  const auto started = std::chrono::steady_clock::now();
  std::size_t cycle = 0;
  const auto clock_s = [&] {
    return c.realtime ? std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()
                      : static_cast<double>(cycle) * cycle_s;
  };
  const auto pace = [&] {
    ++cycle;
    if (c.realtime) std::this_thread::sleep_until(started + std::chrono::duration<double>(static_cast<double>(cycle) * cycle_s));
  };
  long total_frames = 0;
  for (const Reference* r : sequences) total_frames += static_cast<long>(r->frames() - 1);
  Progress progress(std::string("deploy") + (opt.dry_run ? " (dry run)" : ""), total_frames, "frames");
  long frames_done = 0;
  fs::create_directories(fs::path(run_dir) / "cycles");
  const double* initial_wrist = nullptr;  // a fixed wrist stays at the first reference's

  for (const Reference* ref : sequences) {
    DeployedSequence out;
    if (plant.robot().state() != RobotState::active) break;
    const std::size_t T = ref->frames();
    if (!initial_wrist) initial_wrist = ref->qpos(0);
    // --- move to the first frame at the rate limits ---
    if (dry) plant.follow_goals(true);
    limiter.reset(hand.data());
    bool reached = false;
    for (std::size_t k = 0; k < static_cast<std::size_t>(c.approach_s * c.rate_hz) + 1 && !reached; ++k) {
      std::copy(ref->qpos(0), ref->qpos(0) + D, want.begin());
      if (wrist_fixed) std::copy(hand.begin(), hand.begin() + 6, want.begin());
      limiter.limit(want.data(), cmd.data());
      if (!plant.write(cmd.data()) || !plant.read(hand.data())) break;
      reached = true;
      for (std::size_t d = 0; d < D; ++d) reached = reached && std::abs(cmd[d] - want[d]) < 1e-9;
      pace();
    }
    if (!plant.active()) {
      out.stopped = "robot in its safe state while approaching: " + plant.fault();
      out.fault_cycle = static_cast<long>(cycle);
      result.sequences.push_back(out);
      break;
    }
    if (!reached) log::write(log::Level::warning, "deploy", ref->name + ": the first frame was not reached in deploy.approach_s");

    // --- the sequence ---
    if (dry) {
      stand_in.reset(*ref);
      if (wrist_fixed) {  // the stand-in hand is mounted at the first reference's wrist
        std::vector<double> q(ref->qpos(0), ref->qpos(0) + D);
        std::copy(initial_wrist, initial_wrist + 6, q.begin());
        stand_in.step(q.data());
      }
      plant.follow_goals(false);
      plant.set_present(stand_in.state());
    }
    filter.reset(0, *ref);
    ObjectTracker tracker;
    double object0[7];
    pose_to7(ref->object_pose(0), object0);
    tracker.reset(object0, clock_s());
    limiter.reset(filter.state(0).hand_qpos.data());
    if (dry) plant.goals_as_sent(filter.state(0).hand_qpos.data(), plant_targets.data());
    else std::copy(filter.state(0).hand_qpos.begin(), filter.state(0).hand_qpos.end(), plant_targets.begin());
    if (wrist_fixed) std::copy(initial_wrist, initial_wrist + 6, plant_targets.begin());
    const std::size_t columns = 13 + 2 * D;
    std::vector<double> log_rows, logged_targets;
    std::vector<char> advanced;
    log_rows.reserve((T + 64) * columns);
    logged_targets.reserve((T + 64) * D);
    Trajectory trajectory;
    trajectory.object.reserve(7 * T);  // nothing in the loop allocates
    trajectory.qpos.reserve(D * T);
    trajectory.contacts.reserve(T);
    MetricsAccumulator metrics = MetricsAccumulator::for_table(e.config.scene.table.enabled, e.config.scene.table.height);
    std::vector<double> previous_cmd(cmd);
    double cycle_ms_sum = 0;
    std::size_t t = 0;
    while (t + 1 < T) {
      const auto cycle_start = std::chrono::steady_clock::now();
      const double now = clock_s();
      if (opt.before_cycle) opt.before_cycle(out.cycles, plant.robot());
      if (!plant.read(hand.data())) {
        out.stopped = "robot in its safe state: " + plant.fault();
        out.fault_cycle = static_cast<long>(out.cycles);
        break;
      }
      const WorldState& truth = stand_in.state();
      dt_pose_estimate estimate{};
      try {
        if (perception.needs_truth()) perception.feed_truth(now, truth.object_pose);
        estimate = perception.poll(now);
      } catch (const std::exception& error) {
        plant.safe_stop(std::string("perception failed: ") + error.what());
        out.stopped = plant.fault();
        out.fault_cycle = static_cast<long>(out.cycles);
        break;
      }
      tracker.update(estimate);
      const double age = tracker.age(now);
      if (age > c.abort_after_s) {
        std::ostringstream why;
        why << "no object pose for " << std::fixed << std::setprecision(2) << age << " s (deploy.abort_after_s)";
        out.stopped = why.str();
        break;
      }
      const bool hold = age > c.hold_after_s;
      if (!hold) {
        try {
          filter.observe_object(0, tracker.pose(), tracker.velocity());
          controller.act(filter.observations(), 1, filter.observation_dim(), action.data(), D);
          for (double a : action)
            if (!std::isfinite(a)) throw Error("a non-finite action");
          filter.step(action.data());
        } catch (const std::exception& error) {  // a diverged simulation, a failing learner
          plant.safe_stop(std::string("the controller failed: ") + error.what());
          out.stopped = plant.fault();
          out.fault_cycle = static_cast<long>(out.cycles);
          break;
        }
        const double* wanted = c.target == "sim_state" ? filter.state(0).hand_qpos.data() : filter.targets(0);
        std::copy(wanted, wanted + D, want.begin());
        if (wrist_fixed) std::copy(limiter.last().begin(), limiter.last().begin() + 6, want.begin());
        if (!limiter.limit(want.data(), cmd.data())) {
          plant.safe_stop("the controller produced a non-finite command");
          out.stopped = plant.fault();
          out.fault_cycle = static_cast<long>(out.cycles);
          break;
        }
        if (!plant.write(cmd.data())) {
          out.stopped = "robot in its safe state: " + plant.fault();
          out.fault_cycle = static_cast<long>(out.cycles);
          break;
        }
        for (std::size_t d = 0; d < D; ++d) {
          if (d >= 6) out.max_finger_step = std::max(out.max_finger_step, std::abs(cmd[d] - previous_cmd[d]));
          out.max_command_excess = std::max({out.max_command_excess, L.lower[d] - cmd[d], cmd[d] - L.upper[d]});
        }
        previous_cmd = cmd;
        if (dry) plant.goals_as_sent(cmd.data(), plant_targets.data());
        else std::copy(cmd.begin(), cmd.end(), plant_targets.begin());
        if (wrist_fixed) std::copy(initial_wrist, initial_wrist + 6, plant_targets.begin());
      } else {
        ++out.held_cycles;
      }
      // The world the hand acts on: the stand-in in a dry run, perception's view on hardware.
      const double* object_now = tracker.pose();
      const double* hand_now = hand.data();
      if (dry) {
        stand_in.step(plant_targets.data());
        plant.set_present(stand_in.state());
        object_now = stand_in.state().object_pose;
        hand_now = stand_in.state().hand_qpos.data();
      }
      logged_targets.insert(logged_targets.end(), plant_targets.begin(), plant_targets.end());
      advanced.push_back(!hold);
      if (!hold) {
        ++t;
        metrics.add(pose_from7(object_now), ref->object_pose(t), hand_now, ref->qpos(t), D);
        trajectory.object.insert(trajectory.object.end(), object_now, object_now + 7);
        trajectory.qpos.insert(trajectory.qpos.end(), hand_now, hand_now + D);
        trajectory.contacts.push_back(dry ? stand_in.object_contacts() : 0);
        if (opt.show_progress) progress.update(++frames_done);
      }
      // The object fell off the table (or the simulation diverged): as in eval, the sequence ends
      // here, a failure whose missing frames count with the errors of its last one.
      const bool lost = !hold && metrics.lost();
      const double cycle_ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - cycle_start).count();
      const double row[13] = {static_cast<double>(cycle), now, static_cast<double>(t), hold ? 1.0 : 0.0,
                              static_cast<double>(estimate.valid), age, tracker.pose()[0], tracker.pose()[1],
                              tracker.pose()[2], truth.object_pose[0], truth.object_pose[1], truth.object_pose[2], cycle_ms};
      log_rows.insert(log_rows.end(), row, row + 13);
      log_rows.insert(log_rows.end(), cmd.begin(), cmd.end());
      log_rows.insert(log_rows.end(), hand.begin(), hand.end());
      ++out.cycles;
      cycle_ms_sum += cycle_ms;
      out.max_cycle_ms = std::max(out.max_cycle_ms, cycle_ms);
      if (cycle_ms > 1e3 * cycle_s) ++out.overruns;
      if (cycle_ms > 1e3 * c.watchdog_s) {
        std::ostringstream why;
        why << "watchdog: a cycle took " << std::fixed << std::setprecision(1) << cycle_ms << " ms (deploy.watchdog_s "
            << 1e3 * c.watchdog_s << " ms)";
        plant.safe_stop(why.str());
        out.stopped = why.str();
        out.fault_cycle = static_cast<long>(out.cycles - 1);
        break;
      }
      if (lost) break;
      pace();
    }
    frames_done += static_cast<long>(T - 1 - t);  // the frames a sequence that ended early did not reach
    if (opt.show_progress) progress.update(frames_done);
    out.writes = plant.writes();
    out.mean_cycle_ms = out.cycles ? cycle_ms_sum / static_cast<double>(out.cycles) : 0.0;
    out.metrics = metrics.finish(default_thresholds(), T - 1);
    out.metrics.name = ref->name;
    out.metrics.split = ref->split;
    out.metrics.object = ref->object_id;
    out.metrics.motion = ref->motion;
    if (dry) out.replayed = replay_commands(e, refs, *ref, logged_targets, advanced);

    out.csv = (fs::path(run_dir) / "cycles" / (ref->name + ".csv")).string();
    write_cycle_log(out.csv, log_rows, D);
    result.eval.sequences.push_back(out.metrics);
    result.eval.trajectories[ref->name] = std::move(trajectory);
    result.sequences.push_back(std::move(out));
    if (!result.sequences.back().stopped.empty() && plant.robot().state() != RobotState::active) break;
  }
  if (opt.show_progress) progress.finish();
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
