// A Dynamixel bus over a serial port (termios, raw 8N1) and, for tests and dry runs, a simulated
// bus on a pseudo-terminal that answers like the LEAP hand's 16 motors. Both speak
// dynamixel_protocol.hpp; the robot plugin's lifecycle sits on top (issue 9).
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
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

// The motors of one hand on one port: ping, torque, sync read of positions, sync write of goals.
class MotorBus {
 public:
  MotorBus(const std::string& port, int baud, std::vector<std::uint8_t> ids, std::chrono::milliseconds timeout);
  void ping_all();                          // BusError naming the first motor that does not answer
  void torque(bool on);
  std::vector<std::int32_t> read_positions();   // ticks, one per id
  void write_goals(const std::vector<std::int32_t>& ticks);
  const std::vector<std::uint8_t>& ids() const { return ids_; }

 private:
  SerialPort port_;
  std::vector<std::uint8_t> ids_;
  std::chrono::milliseconds timeout_;
  bool failed_ = false;  // the last read failed: drain late answers before the next
};

// A simulated bus: a pseudo-terminal whose far end a thread serves like Dynamixel X-series motors
// (ping, write, sync read of present position, sync write of goal position and torque, which moves
// the motor there at once). Faults to inject: no answer, a corrupted answer, the device vanishing.
class SimulatedBus {
 public:
  explicit SimulatedBus(std::vector<std::uint8_t> ids, std::int32_t start_ticks = 2048);
  ~SimulatedBus();
  SimulatedBus(const SimulatedBus&) = delete;
  SimulatedBus& operator=(const SimulatedBus&) = delete;
  const std::string& path() const { return path_; }  // open this as the serial port

  enum class Fault { none, silent, corrupt };
  void inject(Fault fault) { fault_ = fault; }
  void vanish();  // closes the device: the next read or write fails

  // Ideal motors (the default) are at their goal at once; a dry run's simulated hand instead sets
  // the present positions itself each cycle.
  void follow_goals(bool on) { follow_goals_ = on; }
  void set_present(const std::vector<std::int32_t>& ticks);  // one per id, in id order

  std::vector<Bytes> written() const;               // every instruction packet received, in order
  std::map<std::uint8_t, std::int32_t> goals() const;  // last goal position per id
  bool torque(std::uint8_t id) const;

 private:
  void serve();
  void answer(const Packet& p);
  void send(const Bytes& b);

  std::vector<std::uint8_t> ids_;
  std::string path_;
  int master_ = -1;
  std::atomic<bool> stop_{false};
  std::atomic<Fault> fault_{Fault::none};
  std::atomic<bool> follow_goals_{true};
  mutable std::mutex mutex_;
  std::vector<Bytes> written_;
  std::map<std::uint8_t, std::int32_t> position_, goal_;
  std::map<std::uint8_t, bool> torque_;
  std::thread thread_;
};

}  // namespace dt::dynamixel
