#include "core/deploy/plant.hpp"

#include <algorithm>

#include "core/common/error.hpp"
#include "core/common/log.hpp"

namespace dt {
namespace {

Robot open_robot(const Experiment& e, const PluginHost& host, bool dry) {
  const DeployConfig& c = e.config.deploy;
  const auto plugin = host.get(c.robot.plugin, DT_KIND_ROBOT);
  if (dry && !plugin->has(DT_ROBOT_CAP_STAND_IN))
    throw ConfigError(e.config.where("deploy.robot") + ": " + c.robot.plugin +
                      " cannot stand in for its hardware in a dry run (capability stand_in)");
  return Robot(plugin, e.hand, c.robot.options, dry);
}

}  // namespace

Plant::Plant(const Experiment& e, const PluginHost& host, bool dry_run)
    : experiment_(e),
      dry_(dry_run),
      wrist_fixed_(e.config.deploy.wrist == "fixed"),
      dofs_(e.scene.dof_count()),
      fingers_(dofs_ - 6),
      robot_(open_robot(e, host, dry_run)),
      robot_io_(robot_.size()),
      arm_io_(6),
      stand_in_io_(robot_.size()) {
  const DeployConfig& c = e.config.deploy;
  if (!wrist_fixed_ && robot_.wrist_dof() == 0) {
    std::string arm_plugin = c.arm.plugin;
    if (arm_plugin.empty())
      throw ConfigError(e.config.where("deploy.wrist") + ": 'arm', but " + robot_.name() +
                        " has no wrist DoF and deploy.arm.plugin is '' (set deploy.arm.plugin, e.g. " + c.dry_run_arm +
                        ", or deploy.wrist: fixed to drop the controller's wrist targets)");
    if (dry_) arm_plugin = c.dry_run_arm;  // a dry run moves no real arm
    arm_ = std::make_unique<Robot>(host.get(arm_plugin, DT_KIND_ROBOT), e.hand,
                                   dry_ && c.arm.plugin != c.dry_run_arm ? std::map<std::string, std::string>{} : c.arm.options);
    if (arm_->wrist_dof() != 6 || arm_->joint_count() != 0)
      throw ConfigError(e.config.where("deploy.arm") + ": " + arm_plugin + " must drive the 6 wrist DoF and no finger joint");
  }
  if (wrist_fixed_)
    log::write(log::Level::warning, "deploy",
               "deploy.wrist is fixed: the controller's wrist targets are dropped (the hand stays where it is mounted)");
}

void Plant::start(double* hand) {
  const auto note = [&](const Robot& r) {
    const std::string said = r.report();
    if (!said.empty()) bring_up_report_ += r.name() + ": " + said + (said.back() == '\n' ? "" : "\n");
  };
  robot_.configure();
  note(robot_);
  if (arm_) arm_->configure(), note(*arm_);
  if (!read(hand)) throw PluginError(DT_ERROR_GENERIC, robot_.name() + ": first read failed: " + robot_.fault());
  robot_.activate();
  note(robot_);
  if (arm_) arm_->activate(), note(*arm_);
}

void Plant::stop() {
  if (robot_.state() == RobotState::active) {
    robot_.deactivate();
    if (arm_) arm_->deactivate();
  }
}

bool Plant::active() const {
  return robot_.state() == RobotState::active && (!arm_ || arm_->state() == RobotState::active);
}

bool Plant::read(double* hand) {
  const long F = static_cast<long>(fingers_);
  if (!robot_.read(robot_io_.data())) return false;
  std::copy(robot_io_.begin(), robot_io_.begin() + F, hand + 6);
  if (robot_.wrist_dof() == 6) std::copy(robot_io_.begin() + F, robot_io_.end(), hand);
  if (arm_) {
    if (!arm_->read(arm_io_.data())) return false;
    std::copy(arm_io_.begin(), arm_io_.end(), hand);
  }
  return true;
}

bool Plant::write(const double* command) {
  std::copy(command + 6, command + dofs_, robot_io_.begin());
  if (robot_.wrist_dof() == 6) std::copy(command, command + 6, robot_io_.begin() + static_cast<long>(fingers_));
  if (!robot_.write(robot_io_.data())) return false;
  return !arm_ || arm_->write(command);
}

void Plant::safe_stop(const std::string& why) {
  robot_.safe_stop(why);
  if (arm_) arm_->safe_stop(why);
}

std::string Plant::fault() const { return !robot_.fault().empty() ? robot_.fault() : arm_ ? arm_->fault() : ""; }

void Plant::set_present(const WorldState& s) {
  std::copy(s.hand_qpos.begin() + 6, s.hand_qpos.end(), stand_in_io_.begin());
  if (robot_.wrist_dof() == 6)
    std::copy(s.hand_qpos.begin(), s.hand_qpos.begin() + 6, stand_in_io_.begin() + static_cast<long>(fingers_));
  robot_.stand_in_set_present(stand_in_io_.data());
}

void Plant::goals_as_sent(const double* command, double* out) {
  std::copy(command, command + dofs_, out);
  robot_.stand_in_goals(stand_in_io_.data());
  std::copy(stand_in_io_.begin(), stand_in_io_.begin() + static_cast<long>(fingers_), out + 6);
  if (robot_.wrist_dof() == 6) std::copy(stand_in_io_.begin() + static_cast<long>(fingers_), stand_in_io_.end(), out);
}

}  // namespace dt
