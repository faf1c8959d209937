// The `deploy` stage: the control loop on a real hand (DexTrack appendix C), as plugins.
//
// Every cycle (deploy.rate_hz, 60 Hz): read the robot (and the arm) -> poll perception, keep the
// newest valid object pose, velocities by finite differences -> the observation, with the object
// from perception and the hand from the sim-in-the-loop hand (a simulated hand and object with
// the training settings, one TrackingEnv world) -> the controller -> one step of that simulated
// hand -> its state (deploy.target: sim_state) or the controller's PD targets (command) -> the
// host's joint and rate limits -> the robot (fingers) and the arm (wrist; dropped when
// deploy.wrist is fixed). Safety, enforced here and not trusted to plugins: nothing is written
// unless the robot is active; any read or write failure, a non-finite command or a cycle longer
// than deploy.watchdog_s sends the robot to its safe state at once and the loop stops commanding;
// no valid object pose for deploy.hold_after_s holds the hand (no new commands, the reference's
// clock stops), for deploy.abort_after_s gives up the sequence.
//
// A dry run (--dry-run) runs the same loop against the robot plugin's stand-in for its own device
// (capability stand_in: the LEAP plugin's is a simulated Dynamixel bus on a pseudo-terminal that
// it speaks its protocol to), deploy.dry_run_arm and deploy.dry_run_perception; a simulated world
// stands in for the real hand and object: its hand is driven to the goals the device received,
// its joints are the device's present positions, its object is what perception sees. Every cycle is logged; the logged commands are replayed in
// a fresh simulation and scored with the paper's metrics.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/adapters/robot.hpp"
#include "core/data/reference.hpp"
#include "core/host/plugin_host.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

struct DeployOptions {
  bool dry_run = false;
  std::map<std::string, std::string> perception_options;  // override deploy.perception.options
  bool show_progress = true;
  // Called before every cycle of a sequence with its index and the robot (a fault drill injects a
  // stand-in fault here; tests read what the stand-in was given).
  std::function<void(std::size_t cycle, Robot& robot)> before_cycle;
};

struct DeployedSequence {
  SequenceMetrics metrics;   // of the logged trajectory: the stand-in world (dry run) or perception
  SequenceMetrics replayed;  // the logged commands replayed in a fresh simulation (dry run)
  std::size_t cycles = 0, held_cycles = 0, overruns = 0, writes = 0;
  double mean_cycle_ms = 0, max_cycle_ms = 0;
  double max_finger_step = 0, max_command_excess = 0;  // rad per cycle; beyond the joint limits (rad or m)
  std::string stopped;  // '' = completed; otherwise why the loop stopped (a fault, perception lost)
  long fault_cycle = -1;  // the cycle at which the robot went to its safe state
  std::string csv;      // the per-cycle log written
};

struct DeployResult {
  std::vector<DeployedSequence> sequences;
  EvalResult eval;  // the deployment as an evaluation (metrics per split, the recorded trajectories)
  std::string robot_fault;  // why the robot went to its safe state, if it did
  std::string bring_up;     // what the robot plugins checked and measured at configure and activate
};

// Runs the loop on each sequence, logging to <run_dir>/cycles/<sequence>.csv.
DeployResult deploy(const Experiment& experiment, const ReferenceSet& references,
                    const std::vector<const Reference*>& sequences, Controller& controller, const PluginHost& host,
                    const std::string& run_dir, const DeployOptions& options);

// deploy.sequences by name, or the first deploy.count of eval.splits' sequences.
std::vector<const Reference*> select_deploy_sequences(const ReferenceSet& references, const DeployConfig& deploy,
                                                      const EvalConfig& eval, const ConfigSource& source);

}  // namespace dt
