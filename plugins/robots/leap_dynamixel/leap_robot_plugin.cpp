// The LEAP hand as a robot plugin: 16 Dynamixel X-series motors on one serial port, Protocol 2.0
// (dynamixel_bus.hpp). The motor ids and the sim-to-motor angle offset come from the hand plugin's
// hardware facts through dt_robot_spec; the host owns the lifecycle, limits and watchdog, and this
// plugin re-checks the lifecycle only as a second line of defence.
//
// Options: port (required; a device such as /dev/ttyUSB0, or the path of a simulated bus),
// baud (default 4000000, the LEAP hand's), timeout_ms (answer timeout, default 8: half a 60 Hz cycle).
//
// Stand-in (DT_ROBOT_CAP_STAND_IN, a dry run): the plugin opens its own simulated bus, a
// pseudo-terminal that answers like the hand's motors, and speaks the same protocol to it; port
// is then not needed and timeout_ms defaults to 100 (the simulated motors answer from a thread
// that shares the CPU with the control loop).
#include <dextrack/dt_robot.h>
#include <dextrack/sdk.hpp>

#include <cmath>
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dynamixel_bus.hpp"

namespace {

using dt::sdk::Error;
namespace dx = dt::dynamixel;

constexpr const char* kName = "dextrack.robot.leap_dynamixel";

enum class Lifecycle { unconfigured, inactive, active, finalized };

struct Robot {
  std::string port;
  int baud = 4000000;
  int timeout_ms = 8;
  std::vector<std::uint8_t> ids;
  double offset = 0;
  Lifecycle state = Lifecycle::unconfigured;
  std::unique_ptr<dx::SimulatedBus> stand_in;  // a dry run's device; outlives the bus that talks to it
  std::unique_ptr<dx::MotorBus> bus;
  std::vector<std::int32_t> last_read;  // ticks: what safe_stop holds
  std::vector<std::int32_t> sent;       // ticks: the last goals put on the wire
};

int parse_int(const std::string& key, const std::string& value, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (end == value.c_str() || *end != '\0' || v < lo || v > hi)
    throw Error(DT_ERROR_INVALID_ARGUMENT, "option " + key + ": expected an integer in [" + std::to_string(lo) + ", " +
                                               std::to_string(hi) + "], got '" + value + "'");
  return static_cast<int>(v);
}

void require_state(const Robot& r, Lifecycle wanted, const char* what) {
  if (r.state != wanted)
    throw Error(DT_ERROR_INVALID_ARGUMENT, std::string(what) + " in the wrong lifecycle state");
}

dt_status create(const dt_robot_spec* spec_in, dt_robot** out) {
  return dt::sdk::guard([&] {
    const dt_robot_spec spec = dt::sdk::read_struct(dt::sdk::require_ptr(spec_in, "spec"));
    dt::sdk::require_ptr(out, "out");
    auto r = std::make_unique<Robot>();
    if (spec.motor_ids == nullptr || spec.joint_count == 0)
      throw Error(DT_ERROR_INVALID_ARGUMENT, "the hand has no motor ids (is the hand plugin dextrack.hand.leap?)");
    for (uint32_t i = 0; i < spec.joint_count; ++i) {
      if (spec.motor_ids[i] < 0 || spec.motor_ids[i] > 252)
        throw Error(DT_ERROR_INVALID_ARGUMENT, "motor id " + std::to_string(spec.motor_ids[i]) + " is not in 0..252");
      r->ids.push_back(static_cast<std::uint8_t>(spec.motor_ids[i]));
    }
    r->offset = spec.motor_angle_offset_rad;
    bool timeout_given = false;
    for (uint32_t i = 0; i < spec.option_count; ++i) {
      const std::string key = spec.options[i].key, value = spec.options[i].value;
      if (key == "port") r->port = value;
      else if (key == "baud") r->baud = parse_int(key, value, 9600, 4500000);
      else if (key == "timeout_ms") r->timeout_ms = parse_int(key, value, 1, 1000), timeout_given = true;
      else throw Error(DT_ERROR_INVALID_ARGUMENT, "unknown option '" + key + "' (known: port, baud, timeout_ms)");
    }
    if (spec.flags & DT_ROBOT_STAND_IN) {
      r->stand_in = std::make_unique<dx::SimulatedBus>(r->ids);
      r->port = r->stand_in->path();
      if (!timeout_given) r->timeout_ms = 100;
    }
    if (r->port.empty()) throw Error(DT_ERROR_INVALID_ARGUMENT, "option port is required (e.g. /dev/ttyUSB0)");
    *out = reinterpret_cast<dt_robot*>(r.release());
  });
}

Robot& self(dt_robot* r) { return *reinterpret_cast<Robot*>(dt::sdk::require_ptr(r, "robot")); }

void destroy(dt_robot* robot) {
  dt::sdk::guard_void([&] {
    std::unique_ptr<Robot> r(reinterpret_cast<Robot*>(robot));
    if (r && r->bus && r->state == Lifecycle::active) r->bus->write_goals(r->last_read);  // hold, then let go
  });
}

dt_status info(dt_robot* robot, dt_robot_info* out) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    dt::sdk::require_ptr(out, "out");
    dt_robot_info i = dt::sdk::init_struct<dt_robot_info>(DT_ROBOT_INFO_VERSION);
    i.joint_count = static_cast<uint32_t>(r.ids.size());
    i.wrist_dof = 0;  // the hand alone; an arm is its own robot plugin (deploy.arm)
    *out = i;
  });
}

dt_status configure(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::unconfigured, "configure");
    auto bus = std::make_unique<dx::MotorBus>(r.port, r.baud, r.ids, std::chrono::milliseconds(r.timeout_ms));
    bus->ping_all();
    r.last_read = bus->read_positions();
    r.bus = std::move(bus);
    r.state = Lifecycle::inactive;
  });
}

dt_status activate(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::inactive, "activate");
    r.last_read = r.bus->read_positions();
    r.bus->write_goals(r.last_read);  // hold where the hand is before the motors take force
    r.sent = r.last_read;
    r.bus->torque(true);
    r.state = Lifecycle::active;
  });
}

dt_status deactivate(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::active, "deactivate");
    r.state = Lifecycle::inactive;  // torque stays on: the hand holds its last goal
  });
}

dt_status cleanup(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::inactive, "cleanup");
    r.bus->torque(false);
    r.bus.reset();
    r.state = Lifecycle::unconfigured;
  });
}

dt_status safe_stop(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    const bool was_active = r.state == Lifecycle::active;
    r.state = r.bus ? Lifecycle::inactive : Lifecycle::unconfigured;
    // Hold the last position that was read: a hand that lets go drops what it holds.
    if (was_active && r.bus) r.bus->write_goals(r.last_read), r.sent = r.last_read;
  });
}

dt_status read(dt_robot* robot, double* positions, uint32_t count) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    if (r.state != Lifecycle::inactive && r.state != Lifecycle::active)
      throw Error(DT_ERROR_INVALID_ARGUMENT, "read before configure");
    if (count != r.ids.size() || positions == nullptr)
      throw Error(DT_ERROR_INVALID_ARGUMENT, "read: expected " + std::to_string(r.ids.size()) + " positions");
    r.last_read = r.bus->read_positions();
    for (std::size_t i = 0; i < r.ids.size(); ++i) positions[i] = dx::radians_from_ticks(r.last_read[i], r.offset);
  });
}

dt_status write(dt_robot* robot, const double* targets, uint32_t count) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::active, "write");
    if (count != r.ids.size() || targets == nullptr)
      throw Error(DT_ERROR_INVALID_ARGUMENT, "write: expected " + std::to_string(r.ids.size()) + " targets");
    std::vector<std::int32_t> ticks(r.ids.size());
    for (std::size_t i = 0; i < r.ids.size(); ++i) {
      if (!std::isfinite(targets[i])) throw Error(DT_ERROR_INVALID_ARGUMENT, "write: target " + std::to_string(i) + " is not finite");
      ticks[i] = dx::ticks_from_radians(targets[i], r.offset);
    }
    r.bus->write_goals(ticks);
    r.sent = std::move(ticks);
  });
}

// --- the stand-in ---------------------------------------------------------------------------------

dx::SimulatedBus& stand_in(dt_robot* robot) {
  Robot& r = self(robot);
  if (!r.stand_in) throw Error(DT_ERROR_INVALID_ARGUMENT, "not created as a stand-in (DT_ROBOT_STAND_IN)");
  return *r.stand_in;
}

void require_count(const Robot& r, uint32_t count, const void* values, const char* what) {
  if (count != r.ids.size() || values == nullptr)
    throw Error(DT_ERROR_INVALID_ARGUMENT, std::string(what) + ": expected " + std::to_string(r.ids.size()) + " values");
}

dt_status stand_in_follow(dt_robot* robot, int32_t follow) {
  return dt::sdk::guard([&] { stand_in(robot).follow_goals(follow != 0); });
}

dt_status stand_in_set_present(dt_robot* robot, const double* positions, uint32_t count) {
  return dt::sdk::guard([&] {
    dx::SimulatedBus& bus = stand_in(robot);
    const Robot& r = self(robot);
    require_count(r, count, positions, "stand_in_set_present");
    std::vector<std::int32_t> ticks(count);
    for (uint32_t i = 0; i < count; ++i) ticks[i] = dx::ticks_from_radians(positions[i], r.offset);
    bus.set_present(ticks);
  });
}

dt_status stand_in_goals(dt_robot* robot, double* goals, uint32_t count) {
  return dt::sdk::guard([&] {
    stand_in(robot);
    const Robot& r = self(robot);
    require_count(r, count, goals, "stand_in_goals");
    // What was put on the wire, not what the simulated motors' thread has taken in so far: the
    // same answer on every run.
    if (r.sent.empty()) throw Error(DT_ERROR_GENERIC, "no goal was sent yet (before activate)");
    for (uint32_t i = 0; i < count; ++i) goals[i] = dx::radians_from_ticks(r.sent[i], r.offset);
  });
}

dt_status stand_in_inject(dt_robot* robot, const char* fault_in) {
  return dt::sdk::guard([&] {
    dx::SimulatedBus& bus = stand_in(robot);
    const std::string fault = dt::sdk::require_ptr(fault_in, "fault");
    if (fault == "none") bus.inject(dx::SimulatedBus::Fault::none);
    else if (fault == "silent") bus.inject(dx::SimulatedBus::Fault::silent);
    else if (fault == "corrupt") bus.inject(dx::SimulatedBus::Fault::corrupt);
    else if (fault == "vanish") bus.vanish();
    else throw Error(DT_ERROR_INVALID_ARGUMENT, "fault '" + fault + "': expected none, silent, corrupt or vanish");
  });
}

dt_robot_vtable make_vtable() {
  dt_robot_vtable v{};
  v.struct_size = sizeof(v);
  v.struct_version = DT_ROBOT_VTABLE_VERSION;
  v.last_error = dt::sdk::last_error;
  v.create = create;
  v.destroy = destroy;
  v.info = info;
  v.configure = configure;
  v.activate = activate;
  v.deactivate = deactivate;
  v.cleanup = cleanup;
  v.safe_stop = safe_stop;
  v.read = read;
  v.write = write;
  v.stand_in_follow = stand_in_follow;
  v.stand_in_set_present = stand_in_set_present;
  v.stand_in_goals = stand_in_goals;
  v.stand_in_inject = stand_in_inject;
  return v;
}

const dt_robot_vtable kVtable = make_vtable();
const dt_plugin_descriptor kDescriptor =
    dt::sdk::descriptor(DT_KIND_ROBOT, kName, "1.1.0", "LEAP hand: 16 Dynamixel motors, Protocol 2.0 over a serial port",
                        DT_ROBOT_CAP_STAND_IN, &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)
