// The host's side of a robot plugin (dt_robot.h): the lifecycle state machine, the limits every
// command is clamped to before it reaches the plugin, and the safe state after any failure.
// The plugin is not trusted with either: write() is never called unless the robot is active, and
// what it is given is always inside the joint limits and within one cycle's rate limit.
#pragma once

#include <dextrack/dt_robot.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/adapters/plugin_instance.hpp"
#include "core/scene/hand_description.hpp"

namespace dt {

// unconfigured -> inactive -> active; fault: a call failed, safe_stop was called, nothing more is
// sent until configure again (which needs cleanup first); finalized: shut down.
enum class RobotState { unconfigured, inactive, active, fault, finalized };
const char* robot_state_name(RobotState s);

// Position and rate limits, applied in this order of priority: never move more than max_step from
// the last command; inside that, never leave [lower, upper] (when the last command was outside,
// move toward the range by max_step).
struct CommandLimits {
  std::vector<double> lower, upper, max_step;
};

class CommandLimiter {
 public:
  explicit CommandLimiter(CommandLimits limits);
  std::size_t size() const { return limits_.lower.size(); }
  void reset(const double* current);  // the position the next command is limited against
  // Limits `wanted` into `out` (may alias); false (and `out` = the last command) when a value is
  // not finite. Allocates nothing.
  bool limit(const double* wanted, double* out);
  const std::vector<double>& last() const { return last_; }
  const CommandLimits& limits() const { return limits_; }

 private:
  CommandLimits limits_;
  std::vector<double> last_;
};

class Robot {
 public:
  // Creates the plugin instance with the hand's hardware facts (motor ids, angle offset). A
  // stand-in (a dry run) simulates the plugin's own device: the plugin needs capability stand_in.
  Robot(std::shared_ptr<const Plugin> plugin, const HandDescription& hand, const std::map<std::string, std::string>& options,
        bool stand_in = false);
  ~Robot();  // safe_stop when active; the instance then destroys itself

  const std::string& name() const { return instance_.plugin().name; }
  std::size_t joint_count() const { return info_.joint_count; }
  std::size_t wrist_dof() const { return info_.wrist_dof; }
  std::size_t size() const { return info_.joint_count + info_.wrist_dof; }
  RobotState state() const { return state_; }
  const std::string& fault() const { return fault_; }  // why it went to the safe state; "" if it did not

  // Lifecycle transitions; each throws PluginError naming the plugin when refused, and leaves the
  // robot in its safe state (fault) when the plugin fails.
  void configure();
  void activate();
  void deactivate();
  void cleanup();
  void shutdown();

  // A first contact with the device that writes and moves nothing (capability probe);
  // unconfigured only. Throws PluginError when the plugin finds a fault; report() says what it saw.
  void probe();
  bool can_probe() const { return instance_.plugin().has(DT_ROBOT_CAP_PROBE); }
  // What the plugin's last configure, activate or probe checked and measured ("" if it says nothing).
  std::string report() const;

  // Present positions (size()); inactive or active. False on failure: the robot is then in its
  // safe state and fault() says why.
  bool read(double* positions);
  // Sends already limited targets (size()). Throws Error when not active — the host's contract,
  // not the plugin's. False on failure, as read().
  bool write(const double* targets);
  // Goes to the safe state now (the loop's watchdog, a perception or controller failure).
  void safe_stop(const std::string& why);
  std::size_t writes() const { return writes_; }

  // The stand-in's simulated device (dt_robot.h, DT_ROBOT_CAP_STAND_IN); each throws PluginError
  // on failure, and Error on a robot that is no stand-in.
  bool is_stand_in() const { return stand_in_; }
  void stand_in_follow(bool follow);                 // ideal actuators, at their goal at once
  void stand_in_set_present(const double* positions);  // size() values: what the device reads next
  void stand_in_goals(double* goals);                // size() values, as received over the wire
  void stand_in_inject(const std::string& fault);    // none | silent | corrupt | vanish

 private:
  void require_stand_in(const char* what) const;
  void transition(dt_status (*const* fn)(dt_robot*), const char* what, RobotState from, RobotState to);
  std::string last_error() const;

  PluginInstance<dt_robot_vtable, dt_robot> instance_;
  dt_robot_info info_{};
  RobotState state_ = RobotState::unconfigured;
  std::string fault_;
  std::size_t writes_ = 0;
  bool stand_in_ = false;
};

}  // namespace dt
