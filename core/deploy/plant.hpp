// What the deploy loop drives: the robot plugin's hand and, unless the wrist is fixed, the arm
// that carries it, read and written as one hand vector (6 wrist DoF, then the fingers). In a dry
// run the robot plugin stands in for its own device (capability stand_in) and deploy.dry_run_arm
// for the arm.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/adapters/physics.hpp"
#include "core/adapters/robot.hpp"
#include "core/host/plugin_host.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

class Plant {
 public:
  // Creates the robot (and the arm); ConfigError naming the key when a plugin cannot do its part.
  Plant(const Experiment& experiment, const PluginHost& host, bool dry_run);

  Robot& robot() { return robot_; }
  const Robot& robot() const { return robot_; }
  bool wrist_fixed() const { return wrist_fixed_; }
  bool dry_run() const { return dry_; }

  // configure, the first read into `hand`, activate (PluginError when the first read fails).
  void start(double* hand);
  void stop();  // deactivate what is still active
  bool active() const;
  // The present positions into `hand` (dofs; a fixed wrist keeps what `hand` held); false: a
  // device failed and is in its safe state.
  bool read(double* hand);
  bool write(const double* command);  // dofs, already limited; false as read()
  void safe_stop(const std::string& why);
  std::string fault() const;  // the robot's, else the arm's; "" when none
  // What the robot (and the arm) said they checked and measured while start() brought them up.
  const std::string& bring_up_report() const { return bring_up_report_; }
  std::size_t writes() const { return robot_.writes(); }

  // The stand-in (dry run): ideal actuators or the simulated hand's joints; what they were given.
  void follow_goals(bool on) { robot_.stand_in_follow(on); }
  void set_present(const WorldState& simulated);
  // `command` with the goals the stand-in's device received over its wire (whole motor ticks) in
  // place of the robot's joints: what the simulated hand is driven to.
  void goals_as_sent(const double* command, double* out);

 private:
  const Experiment& experiment_;
  bool dry_, wrist_fixed_;
  std::size_t dofs_, fingers_;
  Robot robot_;
  std::unique_ptr<Robot> arm_;
  std::vector<double> robot_io_, arm_io_, stand_in_io_;
  std::string bring_up_report_;
};

}  // namespace dt
