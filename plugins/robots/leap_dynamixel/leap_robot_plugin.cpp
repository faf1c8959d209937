// The LEAP hand as a robot plugin: 16 Dynamixel X-series motors on one serial port, Protocol 2.0
// (dynamixel_bus.hpp). The motor ids and the sim-to-motor angle offset come from the hand plugin's
// hardware facts through dt_robot_spec; the host owns the lifecycle, limits and watchdog, and this
// plugin re-checks the lifecycle only as a second line of defence.
//
// configure: checks the adapter's latency timer, pings every motor, writes the LEAP API's motor
// settings (MotorSettings) and reads them back, then measures a sync read's round trip and refuses
// a bus too slow for the control loop — all before torque. activate: holds where the hand is, then
// torque on. Every read is one sync read of present current, velocity and position; every
// temperature_every_s one more reads the motors' temperatures, and a motor at max_temperature_c
// fails the read (the host then holds the hand where it is). Current-based position control caps
// each motor's current at Goal Current, so a finger that squeezes an object (a pinch holds at the
// cap for as long as it holds) or meets an obstacle pushes with bounded force; what a long push
// can do is heat the motor, which the temperature shows. The LEAP API itself stops at the cap. A
// time limit at the cap (overcurrent_s, off by default) cannot tell a grasp from a stall. probe:
// the same checks, changing and moving nothing. The options and their defaults are in kOptionHelp.
//
// Stand-in (DT_ROBOT_CAP_STAND_IN, a dry run): the plugin opens its own simulated bus, a
// pseudo-terminal that answers like the hand's motors (with their registers, and the configured
// latency and jitter of a USB adapter), and speaks the same protocol to it; port is then not
// needed and timeout_ms defaults to 100 (the simulated motors answer from a thread that shares the
// CPU with the control loop).
#include <dextrack/dt_robot.h>
#include <dextrack/sdk.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "dynamixel_bus.hpp"

namespace {

using dt::sdk::Error;
namespace dx = dt::dynamixel;

constexpr const char* kName = "dextrack.robot.leap_dynamixel";

enum class Lifecycle { unconfigured, inactive, active, finalized };

constexpr const char* kOptionHelp =
    "port, baud (4000000), timeout_ms (8; 100 for a stand-in), operating_mode (5: current-based position), "
    "position_p (600), position_i (0), position_d (200), side_motors ('0,4,8'), side_gain_scale (0.75), "
    "current_limit_ma (350: lite hand; 550: full), current_unit_ma (1: XC330; 2.69: XM430), return_delay_us (0), "
    "latency_timer_max_ms (1), set_latency_timer (true), max_round_trip_ms (5; 10 for a stand-in), "
    "max_temperature_c (70; the motors shut down at their Temperature Limit, 80 by default; 0: off), "
    "temperature_every_s (1), overcurrent_ma (0.9 of current_limit_ma), overcurrent_s (0: off), "
    "stand_in_latency_ms (1), stand_in_jitter_ms (0)";

struct Robot {
  std::string port;
  int baud = 4000000;
  int timeout_ms = 8;
  dx::MotorSettings settings;
  double current_limit_ma = 350, current_unit_ma = 1.0;
  int latency_timer_max_ms = 1;
  bool set_latency_timer = true;
  double max_round_trip_ms = 5;
  double overcurrent_ma = -1, overcurrent_s = 0;  // -1: 0.9 of current_limit_ma; 0 s: no time limit
  double max_temperature_c = 70, temperature_every_s = 1;
  std::vector<std::uint8_t> ids;
  double offset = 0;
  Lifecycle state = Lifecycle::unconfigured;
  std::unique_ptr<dx::SimulatedBus> stand_in;  // a dry run's device; outlives the bus that talks to it
  std::unique_ptr<dx::MotorBus> bus;
  std::vector<std::int32_t> last_read;  // ticks: what safe_stop holds
  std::vector<std::int32_t> sent;       // ticks: the last goals put on the wire
  using Clock = std::chrono::steady_clock;
  std::vector<std::optional<Clock::time_point>> over_since;  // when each motor's current went over
  Clock::time_point temperatures_at;                          // the last read of the temperatures
  std::string report;                                          // of the last configure, activate or probe
};

int parse_int(const std::string& key, const std::string& value, int lo, int hi) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (end == value.c_str() || *end != '\0' || v < lo || v > hi)
    throw Error(DT_ERROR_INVALID_ARGUMENT, "option " + key + ": expected an integer in [" + std::to_string(lo) + ", " +
                                               std::to_string(hi) + "], got '" + value + "'");
  return static_cast<int>(v);
}

double parse_double(const std::string& key, const std::string& value, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0' || !(v >= lo && v <= hi)) {
    std::ostringstream why;
    why << "option " << key << ": expected a number in [" << lo << ", " << hi << "], got '" << value << "'";
    throw Error(DT_ERROR_INVALID_ARGUMENT, why.str());
  }
  return v;
}

bool parse_bool(const std::string& key, const std::string& value) {
  if (value == "true" || value == "1") return true;
  if (value == "false" || value == "0") return false;
  throw Error(DT_ERROR_INVALID_ARGUMENT, "option " + key + ": expected true or false, got '" + value + "'");
}

std::vector<std::uint8_t> parse_ids(const std::string& key, const std::string& value) {
  std::vector<std::uint8_t> ids;
  std::stringstream list(value);
  std::string item;
  while (std::getline(list, item, ','))
    if (!item.empty()) ids.push_back(static_cast<std::uint8_t>(parse_int(key, item, 0, 252)));
  return ids;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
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
    bool timeout_given = false, round_trip_given = false;
    double stand_in_latency_ms = 1, stand_in_jitter_ms = 0;
    std::vector<std::string> stand_in_only;
    for (uint32_t i = 0; i < spec.option_count; ++i) {
      const std::string key = spec.options[i].key, value = spec.options[i].value;
      dx::MotorSettings& m = r->settings;
      if (key == "port") r->port = value;
      else if (key == "baud") r->baud = parse_int(key, value, 9600, 4500000);
      else if (key == "timeout_ms") r->timeout_ms = parse_int(key, value, 1, 1000), timeout_given = true;
      else if (key == "operating_mode") {
        m.operating_mode = static_cast<std::uint8_t>(parse_int(key, value, 3, 5));
        if (m.operating_mode == 4) throw Error(DT_ERROR_INVALID_ARGUMENT, "option operating_mode: 3 (position) or 5 (current-based position), not 4 (multi-turn)");
      } else if (key == "position_p") m.position_p = static_cast<std::uint16_t>(parse_int(key, value, 0, 16383));
      else if (key == "position_i") m.position_i = static_cast<std::uint16_t>(parse_int(key, value, 0, 16383));
      else if (key == "position_d") m.position_d = static_cast<std::uint16_t>(parse_int(key, value, 0, 16383));
      else if (key == "side_motors") m.side_motors = parse_ids(key, value);
      else if (key == "side_gain_scale") m.side_gain_scale = parse_double(key, value, 0, 1);
      else if (key == "current_limit_ma") r->current_limit_ma = parse_double(key, value, 1, 5000);
      else if (key == "current_unit_ma") r->current_unit_ma = parse_double(key, value, 0.1, 10);
      else if (key == "return_delay_us") {
        const int us = parse_int(key, value, 0, 508);
        if (us % 2) throw Error(DT_ERROR_INVALID_ARGUMENT, "option return_delay_us: the register counts 2 us steps; got " + value);
        m.return_delay = static_cast<std::uint8_t>(us / 2);
      } else if (key == "latency_timer_max_ms") r->latency_timer_max_ms = parse_int(key, value, 1, 255);
      else if (key == "set_latency_timer") r->set_latency_timer = parse_bool(key, value);
      else if (key == "max_round_trip_ms") r->max_round_trip_ms = parse_double(key, value, 0.1, 1000), round_trip_given = true;
      else if (key == "overcurrent_ma") r->overcurrent_ma = parse_double(key, value, 1, 10000);
      else if (key == "overcurrent_s") r->overcurrent_s = parse_double(key, value, 0, 3600);
      else if (key == "max_temperature_c") r->max_temperature_c = parse_double(key, value, 0, 100);
      else if (key == "temperature_every_s") r->temperature_every_s = parse_double(key, value, 0.01, 60);
      else if (key == "stand_in_latency_ms") stand_in_latency_ms = parse_double(key, value, 0, 1000), stand_in_only.push_back(key);
      else if (key == "stand_in_jitter_ms") stand_in_jitter_ms = parse_double(key, value, 0, 1000), stand_in_only.push_back(key);
      else throw Error(DT_ERROR_INVALID_ARGUMENT, "unknown option '" + key + "' (known: " + kOptionHelp + ")");
    }
    r->settings.goal_current = static_cast<std::uint16_t>(std::lround(r->current_limit_ma / r->current_unit_ma));
    if (r->overcurrent_ma < 0) r->overcurrent_ma = 0.9 * r->current_limit_ma;
    const bool stand_in = (spec.flags & DT_ROBOT_STAND_IN) != 0;
    if (!stand_in && !stand_in_only.empty())
      throw Error(DT_ERROR_INVALID_ARGUMENT, "option " + stand_in_only[0] + " applies to a dry run's stand-in only");
    if (stand_in) {
      r->stand_in = std::make_unique<dx::SimulatedBus>(r->ids);
      r->stand_in->set_latency(std::chrono::microseconds(std::lround(1e3 * stand_in_latency_ms)),
                               std::chrono::microseconds(std::lround(1e3 * stand_in_jitter_ms)));
      r->port = r->stand_in->path();
      if (!timeout_given) r->timeout_ms = 100;
      if (!round_trip_given) r->max_round_trip_ms = 10;
    }
    if (r->max_round_trip_ms >= r->timeout_ms)
      throw Error(DT_ERROR_INVALID_ARGUMENT, "option max_round_trip_ms (" + fixed(r->max_round_trip_ms, 1) +
                                                 ") must be below timeout_ms (" + std::to_string(r->timeout_ms) + ")");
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

// The bring-up both configure and probe start with: the adapter and every motor's answer.
std::unique_ptr<dx::MotorBus> open_bus(Robot& r, std::vector<std::string>& report, bool may_set_latency) {
  auto bus = std::make_unique<dx::MotorBus>(r.port, r.baud, r.ids, std::chrono::milliseconds(r.timeout_ms));
  report.push_back("port " + r.port + " at " + std::to_string(r.baud) + " baud");
  if (!r.stand_in) report.push_back(dx::check_latency_timer(r.port, r.latency_timer_max_ms, may_set_latency && r.set_latency_timer));
  return bus;
}

std::string join(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

std::string describe_ids(const std::vector<std::uint8_t>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? "," : "") + std::to_string(ids[i]);
  return out;
}

// The round trip of the loop's one read, against what the loop can afford.
std::string check_round_trip(Robot& r, dx::MotorBus& bus, bool refuse) {
  const dx::RoundTrip t = bus.measure_round_trip(8);
  const std::string line = "sync read of " + std::to_string(r.ids.size()) + " motors (current, velocity, position): round trip " +
                           fixed(t.median_ms, 2) + " ms median, " + fixed(t.max_ms, 2) + " ms max over " +
                           std::to_string(t.reads) + " reads";
  if (refuse && t.median_ms > r.max_round_trip_ms)
    throw dx::BusError(line + ", above max_round_trip_ms " + fixed(r.max_round_trip_ms, 1) + " (timeout_ms " +
                       std::to_string(r.timeout_ms) +
                       "). The usual cause is the USB-serial adapter's latency timer at the FTDI default of 16 ms: "
                       "set it to 1 ms (echo 1 | sudo tee /sys/bus/usb-serial/devices/ttyUSB0/latency_timer, with your "
                       "device's name), and the motors' Return Delay Time to 0");
  return line;
}

// The motors' temperatures against max_temperature_c (a hot one: BusError, where `refuse`), and
// their own shutdown temperature.
std::string check_temperatures(Robot& r, dx::MotorBus& bus, bool refuse) {
  const std::vector<std::uint32_t> now = bus.read_register(dx::kPresentTemperature, 1),
                                   limit = bus.read_register(dx::kTemperatureLimit, 1);
  const auto [lo, hi] = std::minmax_element(now.begin(), now.end());
  std::string line = "motor temperatures " + std::to_string(*lo) + "-" + std::to_string(*hi) + " C (they shut down at " +
                     std::to_string(*std::min_element(limit.begin(), limit.end())) + " C; ";
  line += r.max_temperature_c > 0 ? "the loop stops at " + fixed(r.max_temperature_c, 0) + " C)" : "max_temperature_c 0: not watched)";
  const std::size_t hot = static_cast<std::size_t>(hi - now.begin());
  if (refuse && r.max_temperature_c > 0 && *hi >= r.max_temperature_c)
    throw dx::BusError("motor " + std::to_string(r.ids[hot]) + " is at " + std::to_string(*hi) +
                       " C, at or above max_temperature_c " + fixed(r.max_temperature_c, 0) + ": let it cool before torque");
  return line;
}

dt_status configure(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::unconfigured, "configure");
    std::vector<std::string> report;
    r.report.clear();
    auto bus = open_bus(r, report, true);
    bus->ping_all();
    report.push_back(std::to_string(r.ids.size()) + " motors answer (ids " + describe_ids(r.ids) + ")");
    for (const std::string& line : bus->configure(r.settings)) report.push_back(line);
    report.push_back(check_round_trip(r, *bus, true));
    report.push_back(check_temperatures(r, *bus, true));
    r.last_read = bus->read_state().position;
    r.over_since.assign(r.ids.size(), std::nullopt);
    r.bus = std::move(bus);
    r.state = Lifecycle::inactive;
    r.report = join(report);
  });
}

dt_status activate(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::inactive, "activate");
    r.last_read = r.bus->read_state().position;
    r.bus->write_goals(r.last_read);  // hold where the hand is before the motors take force
    r.sent = r.last_read;
    r.bus->torque(true);
    r.temperatures_at = Robot::Clock::now();
    r.state = Lifecycle::active;
    r.report = "torque on, holding where the hand is\n";
  });
}

dt_status probe(dt_robot* robot) {
  return dt::sdk::guard([&] {
    Robot& r = self(robot);
    require_state(r, Lifecycle::unconfigured, "probe");
    std::vector<std::string> report;
    r.report.clear();
    try {
      auto bus = open_bus(r, report, false);
      std::vector<std::uint8_t> missing;
      for (std::uint8_t id : r.ids) {
        dx::MotorBus one(r.port, r.baud, {id}, std::chrono::milliseconds(r.timeout_ms));
        try {
          one.ping_all();
        } catch (const dx::BusError&) {
          missing.push_back(id);
        }
      }
      if (!missing.empty()) throw dx::BusError("motors " + describe_ids(missing) + " do not answer a ping (of ids " + describe_ids(r.ids) + ")");
      const std::vector<std::uint16_t> models = bus->ping_all();
      report.push_back(std::to_string(r.ids.size()) + " motors answer (ids " + describe_ids(r.ids) + ", model " +
                       std::to_string(models.at(0)) + ")");
      report.push_back(check_round_trip(r, *bus, false));
      const auto torque = bus->read_register(dx::kTorqueEnable, 1), mode = bus->read_register(dx::kOperatingMode, 1),
                 delay = bus->read_register(dx::kReturnDelayTime, 1), p = bus->read_register(dx::kPositionPGain, 2),
                 limit = bus->read_register(dx::kCurrentLimit, 2), goal = bus->read_register(dx::kGoalCurrent, 2),
                 celsius = bus->read_register(dx::kPresentTemperature, 1);
      if (std::any_of(delay.begin(), delay.end(), [&](std::uint32_t d) { return d != r.settings.return_delay; }))
        report.back() += " (before configure sets the return delay)";
      const dx::MotorState& now = bus->read_state();
      std::ostringstream table;
      table << "motor  torque  mode  return_delay_us  P_gain  current_limit  goal_current  position_rad  current_mA  temperature_C";
      for (std::size_t i = 0; i < r.ids.size(); ++i)
        table << "\n" << std::setw(5) << int(r.ids[i]) << std::setw(8) << (torque[i] ? "on" : "off") << std::setw(6) << mode[i]
              << std::setw(17) << 2 * delay[i] << std::setw(8) << p[i] << std::setw(15) << limit[i] << std::setw(14) << goal[i]
              << std::setw(14) << fixed(dx::radians_from_ticks(now.position[i], r.offset), 3) << std::setw(12)
              << fixed(now.current[i] * r.current_unit_ma, 0) << std::setw(15) << celsius[i];
      report.push_back(table.str());
      report.push_back(check_temperatures(r, *bus, false));
      report.push_back("probe wrote nothing to the motors; configure would set operating mode " +
                       std::to_string(r.settings.operating_mode) + ", P/I/D " + std::to_string(r.settings.position_p) + "/" +
                       std::to_string(r.settings.position_i) + "/" + std::to_string(r.settings.position_d) + ", goal current " +
                       std::to_string(r.settings.goal_current) + ", return delay " + std::to_string(2 * r.settings.return_delay) + " us");
    } catch (...) {
      r.report = join(report);
      throw;
    }
    r.report = join(report);
  });
}

const char* report(dt_robot* robot) {
  Robot* r = reinterpret_cast<Robot*>(robot);
  return r ? r->report.c_str() : "";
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
    const dx::MotorState& s = r.bus->read_state();
    std::copy(s.position.begin(), s.position.end(), r.last_read.begin());
    for (std::size_t i = 0; i < r.ids.size(); ++i) positions[i] = dx::radians_from_ticks(s.position[i], r.offset);
    const auto now = Robot::Clock::now();
    if (r.state == Lifecycle::active && r.max_temperature_c > 0 &&
        std::chrono::duration<double>(now - r.temperatures_at).count() >= r.temperature_every_s) {
      r.temperatures_at = now;
      const std::vector<std::uint32_t> celsius =
          r.bus->read_register(dx::kPresentTemperature, 1, std::chrono::milliseconds(r.timeout_ms));
      for (std::size_t i = 0; i < r.ids.size(); ++i)
        if (celsius[i] >= r.max_temperature_c)
          throw Error(DT_ERROR_GENERIC, "motor " + std::to_string(r.ids[i]) + " is at " + std::to_string(celsius[i]) +
                                            " C, at or above max_temperature_c " + fixed(r.max_temperature_c, 0) + ": a hot motor");
    }
    // With overcurrent_s: a motor held at its current cap that long counts as a stalled finger.
    for (std::size_t i = 0; r.overcurrent_s > 0 && i < r.ids.size(); ++i) {
      const double ma = std::abs(s.current[i] * r.current_unit_ma);
      if (ma < r.overcurrent_ma) {
        r.over_since[i].reset();
        continue;
      }
      if (!r.over_since[i]) r.over_since[i] = now;
      const double held = std::chrono::duration<double>(now - *r.over_since[i]).count();
      if (held >= r.overcurrent_s)
        throw Error(DT_ERROR_GENERIC, "motor " + std::to_string(r.ids[i]) + " has drawn " + fixed(ma, 0) + " mA for " +
                                          fixed(held, 2) + " s, at or above overcurrent_ma " + fixed(r.overcurrent_ma, 0) +
                                          " for overcurrent_s " + fixed(r.overcurrent_s, 2) + ": a stalled finger");
    }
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
    else if (fault.rfind("refuse:", 0) == 0) {  // refuse:<motor>:<address>: that register takes no write
      const std::size_t colon = fault.find(':', 7);
      if (colon == std::string::npos) throw Error(DT_ERROR_INVALID_ARGUMENT, "fault '" + fault + "': expected refuse:<motor>:<address>");
      bus.refuse_writes(static_cast<std::uint8_t>(parse_int("refuse motor", fault.substr(7, colon - 7), 0, 252)),
                        static_cast<std::uint16_t>(parse_int("refuse address", fault.substr(colon + 1), 0, dx::kControlTableSize - 1)));
    } else if (fault.rfind("heat:", 0) == 0) {  // heat:<motor>:<celsius>: that motor's winding is this hot
      const std::size_t colon = fault.find(':', 5);
      if (colon == std::string::npos) throw Error(DT_ERROR_INVALID_ARGUMENT, "fault '" + fault + "': expected heat:<motor>:<celsius>");
      bus.set_register(static_cast<std::uint8_t>(parse_int("heat motor", fault.substr(5, colon - 5), 0, 252)),
                       dx::kPresentTemperature, 1, static_cast<std::uint32_t>(parse_int("heat celsius", fault.substr(colon + 1), 0, 255)));
    } else
      throw Error(DT_ERROR_INVALID_ARGUMENT,
                  "fault '" + fault + "': expected none, silent, corrupt, vanish, refuse:<motor>:<address> or heat:<motor>:<celsius>");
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
  v.probe = probe;
  v.report = report;
  return v;
}

const dt_robot_vtable kVtable = make_vtable();
const dt_plugin_descriptor kDescriptor =
    dt::sdk::descriptor(DT_KIND_ROBOT, kName, "1.3.0", "LEAP hand: 16 Dynamixel motors, Protocol 2.0 over a serial port",
                        DT_ROBOT_CAP_STAND_IN | DT_ROBOT_CAP_PROBE, &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)
