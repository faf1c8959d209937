// A Dynamixel bus over a serial port (termios, raw 8N1) and, for tests and dry runs, a simulated
// bus on a pseudo-terminal that answers like the LEAP hand's 16 motors. Both speak
// dynamixel_protocol.hpp; the robot plugin's lifecycle sits on top (issue 9).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dynamixel_protocol.hpp"

namespace dt::dynamixel {

// Thrown when the bus fails: a timeout, a corrupt answer, a motor's error byte, a vanished device.
class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SerialPort {
 public:
  SerialPort(const std::string& path, int baud);  // baud: 57600 .. 4000000
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  void write(const Bytes& bytes);
  // One packet, or BusError after `timeout`.
  Packet read_packet(std::chrono::milliseconds timeout);
  void discard_input(std::chrono::milliseconds quiet);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  Bytes pending_;
};

// What a hand's motors are told before torque goes on. The defaults are the LEAP hand's own API
// (LEAP_Hand_API, Python): current-based position control, position P/I/D 600/0/200 (its ROS launch
// file uses 800/0/200), the side-to-side joints (motors 0, 4, 8) at 0.75 of those gains, a current
// cap of 350 (lite hand; 550 for the full-power motors), and no return delay.
struct MotorSettings {
  std::uint8_t operating_mode = kCurrentBasedPositionMode;
  std::uint16_t position_p = 600, position_i = 0, position_d = 200;
  std::vector<std::uint8_t> side_motors{0, 4, 8};
  double side_gain_scale = 0.75;
  std::uint16_t goal_current = 350;  // register units (XC330: 1 mA; XM430: 2.69 mA)
  std::uint8_t return_delay = 0;     // register units of 2 us
};

// One sync read of present current, velocity and position, in register units, one per motor.
struct MotorState {
  std::vector<std::int32_t> position;  // ticks
  std::vector<std::int32_t> velocity;  // units of 0.229 rpm
  std::vector<std::int16_t> current;   // register units
};

struct RoundTrip {
  double median_ms = 0, max_ms = 0;
  int reads = 0;
};

// The motors of one hand on one port. `timeout` bounds every answer in the control loop; the
// bring-up calls (ping, configure, the round-trip measurement) wait up to kBringUpTimeout, so that
// a slow adapter is measured and named rather than timed out.
class MotorBus {
 public:
  static constexpr std::chrono::milliseconds kBringUpTimeout{250};

  MotorBus(const std::string& port, int baud, std::vector<std::uint8_t> ids, std::chrono::milliseconds timeout);
  // BusError naming the first motor that does not answer; the model number of each.
  std::vector<std::uint16_t> ping_all();
  // Writes `settings` with sync writes and reads every one back: BusError naming the motor and the
  // register that did not take its value. EEPROM registers are written only where they differ,
  // after torque is turned off (a motor refuses EEPROM writes while torque is on). Returns what it
  // did, one line per step, for the user.
  std::vector<std::string> configure(const MotorSettings& settings);
  RoundTrip measure_round_trip(int reads);  // sync reads of the present state
  void torque(bool on);
  const MotorState& read_state();  // one sync read; BusError on a timeout or a bad answer
  void write_goals(const std::vector<std::int32_t>& ticks);
  // Each motor's unsigned value of `size` (1, 2 or 4) bytes at `address`, in id order.
  std::vector<std::uint32_t> read_register(std::uint16_t address, std::uint16_t size,
                                           std::chrono::milliseconds timeout = kBringUpTimeout);
  const std::vector<std::uint8_t>& ids() const { return ids_; }
  const std::string& port() const { return port_.path(); }

 private:
  // The parameters of one status packet per motor, each `size` bytes, in id order.
  const std::vector<Bytes>& sync_read_bytes(std::uint16_t address, std::uint16_t size, std::chrono::milliseconds timeout);
  void write_register(std::uint16_t address, std::uint16_t size, const std::vector<std::int32_t>& values);

  SerialPort port_;
  std::vector<std::uint8_t> ids_;
  std::chrono::milliseconds timeout_;
  bool failed_ = false;  // the last read failed: drain late answers before the next
  std::vector<Bytes> answers_;
  MotorState state_;
};

// The USB-serial adapter's latency timer (FTDI, Linux sysfs): how long the adapter holds bytes
// before it passes them on. The FTDI default is 16 ms; a Dynamixel bus wants 1. `port` may be a
// /dev/serial/by-id link. When it is above `max_ms`: set to 1 where `set` and the file is
// writable, else BusError with the command that fixes it. A port without the file (a pseudo-
// terminal, a CDC-ACM adapter) is not checked. Returns one line for the user.
std::string check_latency_timer(const std::string& port, int max_ms, bool set, const std::string& sysfs_root = "/sys");

// A simulated bus: a pseudo-terminal whose far end a thread serves like Dynamixel X-series motors,
// each with the control-table registers the plugin touches (mode, gains, current limit, return
// delay, torque; EEPROM writes refused while torque is on, Goal Current capped by Current Limit).
// It answers ping, read, write, sync read and sync write; after each instruction it waits the
// configured latency (plus uniform jitter), and before each motor's status that motor's Return
// Delay Time — as an adapter with that latency timer and motors with those settings would.
// Present current follows a first-order model of current-based position control: the P term
// (K_PP = P/128 per tick of position error), capped at Goal Current. Present temperature follows
// a first-order thermal model of that current (kThermal*: the stand-in's assumption, not a motor's
// datasheet): from 25 C toward 25 + 120 C/A^2 * I^2 (40 C at a 350 mA hold) with a 180 s time
// constant. Faults to inject: no answer, a corrupted answer, the device vanishing, a register a
// motor will not take, a hot motor (set_register of Present Temperature).
class SimulatedBus {
 public:
  static constexpr double kThermalAmbientC = 25, kThermalRiseCPerA2 = 120, kThermalTimeConstantS = 180;

  explicit SimulatedBus(std::vector<std::uint8_t> ids, std::int32_t start_ticks = 2048);
  ~SimulatedBus();
  SimulatedBus(const SimulatedBus&) = delete;
  SimulatedBus& operator=(const SimulatedBus&) = delete;
  const std::string& path() const { return path_; }  // open this as the serial port

  enum class Fault { none, silent, corrupt };
  void inject(Fault fault) { fault_ = fault; }
  void vanish();  // closes the device: the next read or write fails
  void refuse_writes(std::uint8_t id, std::uint16_t address);  // that motor answers an access error
  void set_latency(std::chrono::microseconds latency, std::chrono::microseconds jitter);

  // Ideal motors (the default) are at their goal at once; a dry run's simulated hand instead sets
  // the present positions itself each cycle.
  void follow_goals(bool on) { follow_goals_ = on; }
  void set_present(const std::vector<std::int32_t>& ticks);  // one per id, in id order
  // Present Temperature set here is where the thermal model goes on from.
  void set_register(std::uint8_t id, std::uint16_t address, std::uint16_t size, std::uint32_t value);
  std::uint32_t get_register(std::uint8_t id, std::uint16_t address, std::uint16_t size) const;

  std::vector<Bytes> written() const;               // every instruction packet received, in order
  std::map<std::uint8_t, std::int32_t> goals() const;  // last goal position per id
  bool torque(std::uint8_t id) const;

 private:
  using Table = std::array<std::uint8_t, kControlTableSize>;
  void serve();
  void answer(const Packet& p);
  void send(const Bytes& b);
  void wait_return_delay(std::uint8_t id);
  // Applies a write to one motor's table (mutex held); 0 or the status error number.
  std::uint8_t apply_write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t size);
  Bytes read_table(std::uint8_t id, std::uint16_t address, std::uint16_t size);  // mutex held
  Table& table(std::uint8_t id) { return tables_.at(id); }

  std::vector<std::uint8_t> ids_;
  std::string path_;
  int master_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<Fault> fault_{Fault::none};
  std::atomic<bool> follow_goals_{true};
  std::atomic<long> latency_us_{0}, jitter_us_{0};
  mutable std::mutex mutex_;
  std::vector<Bytes> written_;
  std::map<std::uint8_t, Table> tables_;
  struct Thermal {
    double celsius = kThermalAmbientC;
    std::chrono::steady_clock::time_point at = std::chrono::steady_clock::now();
  };
  std::map<std::uint8_t, Thermal> thermal_;
  std::set<std::pair<std::uint8_t, std::uint16_t>> refused_;
  std::mt19937 rng_{7};  // the latency's jitter; the serving thread's alone
  std::thread thread_;
};

}  // namespace dt::dynamixel
