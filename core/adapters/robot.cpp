#include "core/adapters/robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/adapters/plugin_vtable.hpp"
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
    : plugin_(std::move(plugin)), stand_in_(stand_in) {
  vt_ = plugin_vtable<dt_robot_vtable>(plugin_.get(), DT_KIND_ROBOT);
  if (stand_in && !plugin_->has(DT_ROBOT_CAP_STAND_IN))
    throw ConfigError(plugin_->name + " cannot stand in for its hardware in a dry run (capability stand_in)");
  std::vector<dt_option> opts;
  for (const auto& [k, v] : options) opts.push_back({k.c_str(), v.c_str()});
  dt_robot_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_ROBOT_SPEC_VERSION;
  spec.joint_count = static_cast<uint32_t>(hand.finger_joints.size());
  spec.flags = stand_in ? DT_ROBOT_STAND_IN : 0u;
  spec.motor_ids = hand.motor_ids.empty() ? nullptr : hand.motor_ids.data();
  spec.motor_angle_offset_rad = hand.motor_angle_offset_rad;
  spec.option_count = static_cast<uint32_t>(opts.size());
  spec.options = opts.data();
  check_status(vt_.create(&spec, &handle_), *plugin_, "create", vt_.last_error);
  info_.struct_size = sizeof(info_);
  info_.struct_version = DT_ROBOT_INFO_VERSION;
  check_status(vt_.info(handle_, &info_), *plugin_, "info", vt_.last_error);
  if (info_.wrist_dof != 0 && info_.wrist_dof != 6)
    throw PluginError(DT_ERROR_GENERIC, plugin_->name + ": wrist_dof must be 0 or 6, not " + std::to_string(info_.wrist_dof));
  if (info_.joint_count != 0 && info_.joint_count != hand.finger_joints.size())
    throw PluginError(DT_ERROR_GENERIC, plugin_->name + ": drives " + std::to_string(info_.joint_count) + " finger joints, the hand " +
                      hand.plugin_name + " has " + std::to_string(hand.finger_joints.size()));
}

Robot::~Robot() {
  if (handle_ == nullptr) return;
  if (state_ == RobotState::active) vt_.safe_stop(handle_);
  vt_.destroy(handle_);
}

std::string Robot::last_error() const {
  const char* e = vt_.last_error ? vt_.last_error() : nullptr;
  return e && *e ? e : "(no message)";
}

void Robot::transition(dt_status (*const* fn)(dt_robot*), const char* what, RobotState from, RobotState to) {
  if (state_ != from)
    throw Error(name() + ": cannot " + what + " when " + robot_state_name(state_) + " (needs " + robot_state_name(from) + ")");
  if ((*fn)(handle_) != DT_OK) {
    const std::string message = last_error();
    safe_stop(std::string(what) + " failed: " + message);
    throw PluginError(DT_ERROR_GENERIC, name() + ": " + what + ": " + message);
  }
  state_ = to;
}

void Robot::configure() { transition(&vt_.configure, "configure", RobotState::unconfigured, RobotState::inactive); }
void Robot::activate() { transition(&vt_.activate, "activate", RobotState::inactive, RobotState::active); }
void Robot::deactivate() { transition(&vt_.deactivate, "deactivate", RobotState::active, RobotState::inactive); }
void Robot::cleanup() {
  if (state_ == RobotState::fault) state_ = RobotState::inactive;  // fault -> cleanup -> unconfigured
  transition(&vt_.cleanup, "cleanup", RobotState::inactive, RobotState::unconfigured);
  fault_.clear();
}
void Robot::shutdown() {
  if (state_ == RobotState::active) vt_.safe_stop(handle_);
  state_ = RobotState::finalized;
}

void Robot::safe_stop(const std::string& why) {
  if (state_ == RobotState::finalized) return;
  if (fault_.empty()) fault_ = why;
  if (vt_.safe_stop(handle_) != DT_OK) log::write(log::Level::warning, name(), "safe stop: " + last_error());
  state_ = RobotState::fault;
}

void Robot::probe() {
  if (!can_probe()) throw ConfigError(name() + " cannot probe its device (capability probe)");
  if (state_ != RobotState::unconfigured)
    throw Error(name() + ": cannot probe when " + robot_state_name(state_) + " (needs unconfigured)");
  check_status(vt_.probe(handle_), *plugin_, "probe", vt_.last_error);
}

std::string Robot::report() const {
  const char* text = vt_.report ? vt_.report(handle_) : nullptr;
  return text ? text : "";
}

bool Robot::read(double* positions) {
  if (state_ != RobotState::inactive && state_ != RobotState::active) return false;
  if (vt_.read(handle_, positions, static_cast<uint32_t>(size())) == DT_OK) return true;
  safe_stop("read failed: " + last_error());
  return false;
}

bool Robot::write(const double* targets) {
  if (state_ != RobotState::active)
    throw Error(name() + ": write when " + robot_state_name(state_) + ": commands are only sent to an active robot");
  ++writes_;
  if (vt_.write(handle_, targets, static_cast<uint32_t>(size())) == DT_OK) return true;
  safe_stop("write failed: " + last_error());
  return false;
}

void Robot::require_stand_in(const char* what) const {
  if (!stand_in_) throw Error(name() + ": " + what + " on a robot that is no stand-in");
}

void Robot::stand_in_follow(bool follow) {
  require_stand_in("stand_in_follow");
  check_status(vt_.stand_in_follow(handle_, follow ? 1 : 0), *plugin_, "stand_in_follow", vt_.last_error);
}

void Robot::stand_in_set_present(const double* positions) {
  require_stand_in("stand_in_set_present");
  check_status(vt_.stand_in_set_present(handle_, positions, static_cast<uint32_t>(size())), *plugin_, "stand_in_set_present",
               vt_.last_error);
}

void Robot::stand_in_goals(double* goals) {
  require_stand_in("stand_in_goals");
  check_status(vt_.stand_in_goals(handle_, goals, static_cast<uint32_t>(size())), *plugin_, "stand_in_goals", vt_.last_error);
}

void Robot::stand_in_inject(const std::string& fault) {
  require_stand_in("stand_in_inject");
  check_status(vt_.stand_in_inject(handle_, fault.c_str()), *plugin_, "stand_in_inject", vt_.last_error);
}

}  // namespace dt
