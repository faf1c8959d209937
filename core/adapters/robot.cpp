#include "core/adapters/robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/common/error.hpp"
#include "core/common/log.hpp"

namespace dt {

const char* robot_state_name(RobotState s) {
  switch (s) {
    case RobotState::unconfigured: return "unconfigured";
    case RobotState::inactive: return "inactive";
    case RobotState::active: return "active";
    case RobotState::fault: return "fault";
    case RobotState::finalized: return "finalized";
  }
  return "?";
}

// --- limits ---------------------------------------------------------------------------------------

CommandLimiter::CommandLimiter(CommandLimits limits) : limits_(std::move(limits)) {
  const std::size_t n = limits_.lower.size();
  if (limits_.upper.size() != n || limits_.max_step.size() != n)
    throw Error("command limits: lower, upper and max_step differ in size");
  for (std::size_t i = 0; i < n; ++i)
    if (!(limits_.lower[i] <= limits_.upper[i]) || !(limits_.max_step[i] >= 0))
      throw Error("command limits: joint " + std::to_string(i) + " has an empty range or a negative rate");
  last_.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) last_[i] = 0.5 * (limits_.lower[i] + limits_.upper[i]);
}

void CommandLimiter::reset(const double* current) { std::copy(current, current + last_.size(), last_.begin()); }

bool CommandLimiter::limit(const double* wanted, double* out) {
  const std::size_t n = last_.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(wanted[i])) {
      std::copy(last_.begin(), last_.end(), out);
      return false;
    }
  for (std::size_t i = 0; i < n; ++i) {
    const double step = limits_.max_step[i];
    const double lo = std::max(limits_.lower[i], last_[i] - step), hi = std::min(limits_.upper[i], last_[i] + step);
    double v;
    if (lo <= hi) v = std::min(hi, std::max(lo, wanted[i]));
    else v = last_[i] < limits_.lower[i] ? last_[i] + step : last_[i] - step;  // outside: walk back in
    out[i] = v;
    last_[i] = v;
  }
  return true;
}

// --- the robot ------------------------------------------------------------------------------------

Robot::Robot(std::shared_ptr<const Plugin> plugin, const HandDescription& hand,
             const std::map<std::string, std::string>& options, bool stand_in)
    : instance_(std::move(plugin), DT_KIND_ROBOT), stand_in_(stand_in) {
  if (stand_in && !instance_.plugin().has(DT_ROBOT_CAP_STAND_IN))
    throw ConfigError(name() + " cannot stand in for its hardware in a dry run (capability stand_in)");
  const std::vector<dt_option> opts = option_pairs(options);
  dt_robot_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_ROBOT_SPEC_VERSION;
  spec.joint_count = static_cast<uint32_t>(hand.finger_joints.size());
  spec.flags = stand_in ? DT_ROBOT_STAND_IN : 0u;
  spec.motor_ids = hand.motor_ids.empty() ? nullptr : hand.motor_ids.data();
  spec.motor_angle_offset_rad = hand.motor_angle_offset_rad;
  spec.option_count = static_cast<uint32_t>(opts.size());
  spec.options = opts.data();
  instance_.create(spec);
  info_.struct_size = sizeof(info_);
  info_.struct_version = DT_ROBOT_INFO_VERSION;
  instance_.call("info", &dt_robot_vtable::info, &info_);
  if (info_.wrist_dof != 0 && info_.wrist_dof != 6)
    throw PluginError(DT_ERROR_GENERIC, name() + ": wrist_dof must be 0 or 6, not " + std::to_string(info_.wrist_dof));
  if (info_.joint_count != 0 && info_.joint_count != hand.finger_joints.size())
    throw PluginError(DT_ERROR_GENERIC, name() + ": drives " + std::to_string(info_.joint_count) + " finger joints, the hand " +
                      hand.plugin_name + " has " + std::to_string(hand.finger_joints.size()));
}

Robot::~Robot() {
  if (state_ == RobotState::active) instance_.vt().safe_stop(instance_.handle());
}

std::string Robot::last_error() const {
  const char* e = instance_.vt().last_error ? instance_.vt().last_error() : nullptr;
  return e && *e ? e : "(no message)";
}

void Robot::transition(dt_status (*const* fn)(dt_robot*), const char* what, RobotState from, RobotState to) {
  if (state_ != from)
    throw Error(name() + ": cannot " + what + " when " + robot_state_name(state_) + " (needs " + robot_state_name(from) + ")");
  if ((*fn)(instance_.handle()) != DT_OK) {
    const std::string message = last_error();
    safe_stop(std::string(what) + " failed: " + message);
    throw PluginError(DT_ERROR_GENERIC, name() + ": " + what + ": " + message);
  }
  state_ = to;
}

void Robot::configure() { transition(&instance_.vt().configure, "configure", RobotState::unconfigured, RobotState::inactive); }
void Robot::activate() { transition(&instance_.vt().activate, "activate", RobotState::inactive, RobotState::active); }
void Robot::deactivate() { transition(&instance_.vt().deactivate, "deactivate", RobotState::active, RobotState::inactive); }
void Robot::cleanup() {
  if (state_ == RobotState::fault) state_ = RobotState::inactive;  // fault -> cleanup -> unconfigured
  transition(&instance_.vt().cleanup, "cleanup", RobotState::inactive, RobotState::unconfigured);
  fault_.clear();
}
void Robot::shutdown() {
  if (state_ == RobotState::active) instance_.vt().safe_stop(instance_.handle());
  state_ = RobotState::finalized;
}

void Robot::safe_stop(const std::string& why) {
  if (state_ == RobotState::finalized) return;
  if (fault_.empty()) fault_ = why;
  if (instance_.vt().safe_stop(instance_.handle()) != DT_OK) log::write(log::Level::warning, name(), "safe stop: " + last_error());
  state_ = RobotState::fault;
}

void Robot::probe() {
  if (!can_probe()) throw ConfigError(name() + " cannot probe its device (capability probe)");
  if (state_ != RobotState::unconfigured)
    throw Error(name() + ": cannot probe when " + robot_state_name(state_) + " (needs unconfigured)");
  instance_.call("probe", &dt_robot_vtable::probe);
}

std::string Robot::report() const {
  const char* text = instance_.vt().report ? instance_.vt().report(instance_.handle()) : nullptr;
  return text ? text : "";
}

bool Robot::read(double* positions) {
  if (state_ != RobotState::inactive && state_ != RobotState::active) return false;
  if (instance_.vt().read(instance_.handle(), positions, static_cast<uint32_t>(size())) == DT_OK) return true;
  safe_stop("read failed: " + last_error());
  return false;
}

bool Robot::write(const double* targets) {
  if (state_ != RobotState::active)
    throw Error(name() + ": write when " + robot_state_name(state_) + ": commands are only sent to an active robot");
  ++writes_;
  if (instance_.vt().write(instance_.handle(), targets, static_cast<uint32_t>(size())) == DT_OK) return true;
  safe_stop("write failed: " + last_error());
  return false;
}

void Robot::require_stand_in(const char* what) const {
  if (!stand_in_) throw Error(name() + ": " + what + " on a robot that is no stand-in");
}

void Robot::stand_in_follow(bool follow) {
  require_stand_in("stand_in_follow");
  instance_.call("stand_in_follow", &dt_robot_vtable::stand_in_follow, follow ? 1 : 0);
}

void Robot::stand_in_set_present(const double* positions) {
  require_stand_in("stand_in_set_present");
  instance_.call("stand_in_set_present", &dt_robot_vtable::stand_in_set_present, positions, static_cast<uint32_t>(size()));
}

void Robot::stand_in_goals(double* goals) {
  require_stand_in("stand_in_goals");
  instance_.call("stand_in_goals", &dt_robot_vtable::stand_in_goals, goals, static_cast<uint32_t>(size()));
}

void Robot::stand_in_inject(const std::string& fault) {
  require_stand_in("stand_in_inject");
  instance_.call("stand_in_inject", &dt_robot_vtable::stand_in_inject, fault.c_str());
}

}  // namespace dt
