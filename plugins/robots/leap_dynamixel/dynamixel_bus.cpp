#include "dynamixel_bus.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <cstdlib>

namespace dt::dynamixel {
namespace fs = std::filesystem;
namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 57600: return B57600;
    case 115200: return B115200;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    case 4000000: return B4000000;
    default: throw BusError("baud rate " + std::to_string(baud) + " is not one of 57600, 115200, 1M, 2M, 3M, 4M");
  }
}

void make_raw(int fd, speed_t speed) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return;  // not a terminal (tests may hand a pipe): nothing to set
  cfmakeraw(&t);
  cfsetispeed(&t, speed);
  cfsetospeed(&t, speed);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  tcsetattr(fd, TCSANOW, &t);
}

std::int32_t le32(const Bytes& b, std::size_t at) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
                                   (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24));
}

}  // namespace

// --- the serial port ------------------------------------------------------------------------------

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  const speed_t speed = baud_constant(baud);
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (fd_ < 0) throw BusError(path + ": cannot open (" + std::strerror(errno) + ")");
  make_raw(fd_, speed);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::write(const Bytes& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EAGAIN) {
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, 100) <= 0) throw BusError(path_ + ": write timed out");
      continue;
    }
    if (n <= 0) throw BusError(path_ + ": the device is gone (" + std::strerror(errno) + ")");
    done += static_cast<std::size_t>(n);
  }
}

void SerialPort::discard_input(std::chrono::milliseconds quiet) {
  // Late answers to an earlier, failed request may still be arriving: drop bytes until the line has
  // been quiet for `quiet`, so they cannot pass for answers to the next one.
  pending_.clear();
  for (;;) {
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(quiet.count()));
    if (ready <= 0 || (p.revents & (POLLHUP | POLLERR | POLLNVAL))) return;
    std::uint8_t buffer[512];
    if (::read(fd_, buffer, sizeof(buffer)) <= 0) return;
  }
}

Packet SerialPort::read_packet(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    // Resynchronise on the header: drop anything before FF FF FD 00.
    static const std::uint8_t header[4] = {0xFF, 0xFF, 0xFD, 0x00};
    const auto at = std::search(pending_.begin(), pending_.end(), header, header + 4);
    pending_.erase(pending_.begin(), at);
    Packet p;
    std::size_t used = 0;
    try {
      used = parse(pending_.data(), pending_.size(), p);
    } catch (const ProtocolError& e) {
      pending_.clear();
      throw BusError(path_ + ": " + e.what());
    }
    if (used > 0) {
      pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(used));
      return p;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) throw BusError(path_ + ": no answer within " + std::to_string(timeout.count()) + " ms");
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno != EINTR) throw BusError(path_ + ": " + std::strerror(errno));
    if (ready > 0) {
      if (pfd.revents & (POLLHUP | POLLERR | POLLNVAL)) throw BusError(path_ + ": the device is gone");
      std::uint8_t buffer[512];
      const ssize_t n = ::read(fd_, buffer, sizeof(buffer));
      if (n < 0 && errno != EAGAIN) throw BusError(path_ + ": the device is gone (" + std::strerror(errno) + ")");
      if (n > 0) pending_.insert(pending_.end(), buffer, buffer + n);
    }
  }
}

// --- the motors -----------------------------------------------------------------------------------

MotorBus::MotorBus(const std::string& port, int baud, std::vector<std::uint8_t> ids, std::chrono::milliseconds timeout)
    : port_(port, baud), ids_(std::move(ids)), timeout_(timeout), answers_(ids_.size()) {
  state_.position.resize(ids_.size());
  state_.velocity.resize(ids_.size());
  state_.current.resize(ids_.size());
}

std::vector<std::uint16_t> MotorBus::ping_all() {
  std::vector<std::uint16_t> models;
  for (std::uint8_t id : ids_) {
    port_.write(ping(id));
    Packet p;
    try {
      p = port_.read_packet(kBringUpTimeout);
    } catch (const BusError& e) {
      failed_ = true;
      throw BusError("motor " + std::to_string(id) + " does not answer a ping: " + e.what());
    }
    if (p.id != id || p.instruction != kStatus)
      throw BusError("motor " + std::to_string(id) + ": unexpected answer to a ping (from id " + std::to_string(p.id) + ")");
    models.push_back(p.parameters.size() >= 2 ? static_cast<std::uint16_t>(p.parameters[0] | (p.parameters[1] << 8)) : 0);
  }
  return models;
}

const std::vector<Bytes>& MotorBus::sync_read_bytes(std::uint16_t address, std::uint16_t size, std::chrono::milliseconds timeout) {
  if (failed_) port_.discard_input(std::chrono::milliseconds(20));
  failed_ = true;  // until this transaction completes
  port_.write(sync_read(address, size, ids_));
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    Packet p = port_.read_packet(timeout);
    if (p.instruction != kStatus || p.id != ids_[i])
      throw BusError(port_.path() + ": expected the status of motor " + std::to_string(ids_[i]) + ", got id " + std::to_string(p.id));
    if (p.error != 0)
      throw BusError("motor " + std::to_string(p.id) + ": reading " + register_name(address) + ": " + status_error_name(p.error));
    if (p.parameters.size() != size)
      throw BusError("motor " + std::to_string(p.id) + ": " + std::to_string(p.parameters.size()) + " bytes from " +
                     register_name(address) + ", expected " + std::to_string(size));
    answers_[i] = std::move(p.parameters);
  }
  failed_ = false;
  return answers_;
}

std::vector<std::uint32_t> MotorBus::read_register(std::uint16_t address, std::uint16_t size, std::chrono::milliseconds timeout) {
  const std::vector<Bytes>& answers = sync_read_bytes(address, size, timeout);
  std::vector<std::uint32_t> values(ids_.size());
  for (std::size_t i = 0; i < ids_.size(); ++i)
    for (std::uint16_t b = 0; b < size; ++b) values[i] |= static_cast<std::uint32_t>(answers[i][b]) << (8 * b);
  return values;
}

void MotorBus::write_register(std::uint16_t address, std::uint16_t size, const std::vector<std::int32_t>& values) {
  port_.write(sync_write(address, size, ids_, values));
}

std::vector<std::string> MotorBus::configure(const MotorSettings& s) {
  const std::size_t n = ids_.size();
  std::vector<std::string> done;
  // EEPROM first, and only where it differs: a motor refuses EEPROM writes while its torque is on,
  // and turning torque off lets the fingers go limp.
  const std::vector<std::uint32_t> torque_on = read_register(kTorqueEnable, 1);
  const std::vector<std::uint32_t> delay = read_register(kReturnDelayTime, 1);
  const std::vector<std::uint32_t> mode = read_register(kOperatingMode, 1);
  bool eeprom_differs = false, any_torque = false;
  for (std::size_t i = 0; i < n; ++i) {
    eeprom_differs = eeprom_differs || delay[i] != s.return_delay || mode[i] != s.operating_mode;
    any_torque = any_torque || torque_on[i] != 0;
  }
  const std::string eeprom = "operating mode " + std::to_string(s.operating_mode) + ", return delay " +
                             std::to_string(2 * s.return_delay) + " us";
  if (eeprom_differs) {
    if (any_torque) {
      torque(false);
      done.push_back("torque was on: turned off to write EEPROM");
    }
    write_register(kReturnDelayTime, 1, std::vector<std::int32_t>(n, s.return_delay));
    write_register(kOperatingMode, 1, std::vector<std::int32_t>(n, s.operating_mode));
    done.push_back(eeprom + ": written");
  } else {
    done.push_back(eeprom + ": already set");
  }
  // RAM: the position gains (the side-to-side joints softer) and the current cap.
  std::vector<std::int32_t> p(n, s.position_p), i_gain(n, s.position_i), d(n, s.position_d), current(n, s.goal_current);
  for (std::size_t k = 0; k < n; ++k)
    if (std::find(s.side_motors.begin(), s.side_motors.end(), ids_[k]) != s.side_motors.end()) {
      p[k] = static_cast<std::int32_t>(std::lround(s.side_gain_scale * s.position_p));
      i_gain[k] = static_cast<std::int32_t>(std::lround(s.side_gain_scale * s.position_i));
      d[k] = static_cast<std::int32_t>(std::lround(s.side_gain_scale * s.position_d));
    }
  write_register(kPositionPGain, 2, p);
  write_register(kPositionIGain, 2, i_gain);
  write_register(kPositionDGain, 2, d);
  write_register(kGoalCurrent, 2, current);
  // Sync writes are not answered: read every setting back.
  const auto verify = [&](std::uint16_t address, std::uint16_t size, const std::vector<std::int32_t>& wanted) {
    const std::vector<std::uint32_t> got = read_register(address, size);
    for (std::size_t k = 0; k < n; ++k) {
      if (got[k] == static_cast<std::uint32_t>(wanted[k])) continue;
      std::string why = "motor " + std::to_string(ids_[k]) + ": " + register_name(address) + " reads " + std::to_string(got[k]) +
                        " after " + std::to_string(wanted[k]) + " was written: the motor did not take it";
      if (address == kGoalCurrent) {
        const std::uint32_t limit = read_register(kCurrentLimit, 2)[k];
        why += " (" + register_name(kCurrentLimit) + " is " + std::to_string(limit) +
               ", and Goal Current cannot exceed it: lower current_limit_ma or raise the motor's limit)";
      }
      throw BusError(why);
    }
  };
  verify(kReturnDelayTime, 1, std::vector<std::int32_t>(n, s.return_delay));
  verify(kOperatingMode, 1, std::vector<std::int32_t>(n, s.operating_mode));
  verify(kPositionPGain, 2, p);
  verify(kPositionIGain, 2, i_gain);
  verify(kPositionDGain, 2, d);
  verify(kGoalCurrent, 2, current);
  std::string side;
  for (std::uint8_t id : s.side_motors) side += (side.empty() ? "" : ", ") + std::to_string(id);
  done.push_back("position P/I/D " + std::to_string(s.position_p) + "/" + std::to_string(s.position_i) + "/" +
                 std::to_string(s.position_d) + (side.empty() ? "" : " (motors " + side + " at " + std::to_string(s.side_gain_scale).substr(0, 4) + " of that)") +
                 ", goal current " + std::to_string(s.goal_current) + ": written");
  done.push_back("every setting read back from " + std::to_string(n) + " motors");
  return done;
}

RoundTrip MotorBus::measure_round_trip(int reads) {
  std::vector<double> ms;
  for (int k = 0; k < reads; ++k) {
    const auto start = std::chrono::steady_clock::now();
    sync_read_bytes(kPresentCurrent, kPresentStateBytes, kBringUpTimeout);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  RoundTrip r;
  r.reads = reads;
  if (ms.empty()) return r;
  std::sort(ms.begin(), ms.end());
  r.median_ms = ms.size() % 2 ? ms[ms.size() / 2] : 0.5 * (ms[ms.size() / 2 - 1] + ms[ms.size() / 2]);
  r.max_ms = ms.back();
  return r;
}

void MotorBus::torque(bool on) {
  write_register(kTorqueEnable, 1, std::vector<std::int32_t>(ids_.size(), on ? 1 : 0));
}

const MotorState& MotorBus::read_state() {
  const std::vector<Bytes>& answers = sync_read_bytes(kPresentCurrent, kPresentStateBytes, timeout_);
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    const Bytes& b = answers[i];
    state_.current[i] = static_cast<std::int16_t>(static_cast<std::uint16_t>(b[0] | (b[1] << 8)));
    state_.velocity[i] = le32(b, 2);
    state_.position[i] = le32(b, 6);
  }
  return state_;
}

void MotorBus::write_goals(const std::vector<std::int32_t>& ticks) { write_register(kGoalPosition, kPositionBytes, ticks); }

// --- the adapter ----------------------------------------------------------------------------------

std::string check_latency_timer(const std::string& port, int max_ms, bool set, const std::string& sysfs_root) {
  std::error_code ec;
  const fs::path device = fs::canonical(port, ec);  // follows /dev/serial/by-id/... to /dev/ttyUSB0
  const std::string name = (ec ? fs::path(port) : device).filename().string();
  const fs::path file = fs::path(sysfs_root) / "bus" / "usb-serial" / "devices" / name / "latency_timer";
  std::ifstream in(file);
  int ms = -1;
  if (!(in >> ms)) return "latency timer: " + name + " has none in sysfs (not a USB-serial adapter with one): not checked";
  in.close();
  if (ms <= max_ms) return "latency timer: " + std::to_string(ms) + " ms (" + file.string() + ")";
  const std::string fix = "echo 1 | sudo tee " + file.string() +
                          " (or, for good, a udev rule: ACTION==\"add\", SUBSYSTEM==\"usb-serial\", DRIVER==\"ftdi_sio\", "
                          "ATTR{latency_timer}=\"1\")";
  if (set) {
    std::ofstream out(file);
    out << "1\n";
    out.close();
    std::ifstream again(file);
    int now = -1;
    if (out && (again >> now) && now <= max_ms)
      return "latency timer: was " + std::to_string(ms) + " ms, set to " + std::to_string(now) + " ms (" + file.string() + ")";
  }
  throw BusError("the USB-serial adapter's latency timer is " + std::to_string(ms) + " ms (" + file.string() +
                 "), above latency_timer_max_ms " + std::to_string(max_ms) + ": every answer would wait that long. " +
                 (set ? "It is not writable here; set it to 1 ms: " : "Set it to 1 ms: ") + fix);
}

// --- the simulated bus ----------------------------------------------------------------------------

namespace {

void put(std::array<std::uint8_t, kControlTableSize>& t, std::uint16_t address, std::uint16_t size, std::uint32_t v) {
  for (std::uint16_t b = 0; b < size; ++b) t[address + b] = static_cast<std::uint8_t>(v >> (8 * b));
}

std::uint32_t get(const std::array<std::uint8_t, kControlTableSize>& t, std::uint16_t address, std::uint16_t size) {
  std::uint32_t v = 0;
  for (std::uint16_t b = 0; b < size; ++b) v |= static_cast<std::uint32_t>(t[address + b]) << (8 * b);
  return v;
}

std::int32_t signed_of(std::uint32_t v, std::uint16_t size) {
  if (size == 2) return static_cast<std::int16_t>(static_cast<std::uint16_t>(v));
  return static_cast<std::int32_t>(v);
}

constexpr std::uint16_t kFirstReadOnly = 122;  // Moving, Moving Status, Present ...: read-only

}  // namespace

SimulatedBus::SimulatedBus(std::vector<std::uint8_t> ids, std::int32_t start_ticks) : ids_(std::move(ids)) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0)
    throw BusError(std::string("simulated bus: no pseudo-terminal (") + std::strerror(errno) + ")");
  path_ = ::ptsname(master_);
  termios t{};
  if (tcgetattr(master_, &t) == 0) {
    cfmakeraw(&t);
    tcsetattr(master_, TCSANOW, &t);
  }
  // Factory settings as the simulated motors have them: position control, 500 us return delay.
  for (std::uint8_t id : ids_) {
    Table table{};
    put(table, kModelNumber, 2, 1200);
    put(table, kFirmwareVersion, 1, 46);
    put(table, 7, 1, id);
    put(table, kReturnDelayTime, 1, 250);
    put(table, kOperatingMode, 1, 3);
    put(table, kCurrentLimit, 2, 1000);
    put(table, kPositionPGain, 2, 400);
    put(table, kGoalCurrent, 2, 1000);
    put(table, kTemperatureLimit, 1, 80);
    put(table, kPresentTemperature, 1, static_cast<std::uint32_t>(kThermalAmbientC));
    put(table, kGoalPosition, 4, static_cast<std::uint32_t>(start_ticks));
    put(table, kPresentPosition, 4, static_cast<std::uint32_t>(start_ticks));
    tables_[id] = table;
  }
  thread_ = std::thread([this] { serve(); });
}

SimulatedBus::~SimulatedBus() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  if (master_ >= 0) ::close(master_);
}

void SimulatedBus::vanish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (master_ >= 0) ::close(master_);
  master_ = -1;
}

void SimulatedBus::refuse_writes(std::uint8_t id, std::uint16_t address) {
  std::lock_guard<std::mutex> lock(mutex_);
  refused_.insert({id, address});
}

void SimulatedBus::set_latency(std::chrono::microseconds latency, std::chrono::microseconds jitter) {
  latency_us_ = static_cast<long>(latency.count());
  jitter_us_ = static_cast<long>(jitter.count());
}

std::vector<Bytes> SimulatedBus::written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

void SimulatedBus::set_present(const std::vector<std::int32_t>& ticks) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < ids_.size() && i < ticks.size(); ++i)
    put(table(ids_[i]), kPresentPosition, 4, static_cast<std::uint32_t>(ticks[i]));
}

void SimulatedBus::set_register(std::uint8_t id, std::uint16_t address, std::uint16_t size, std::uint32_t value) {
  std::lock_guard<std::mutex> lock(mutex_);
  put(table(id), address, size, value);
  if (address == kPresentTemperature) thermal_[id] = Thermal{static_cast<double>(value), std::chrono::steady_clock::now()};
}

std::uint32_t SimulatedBus::get_register(std::uint8_t id, std::uint16_t address, std::uint16_t size) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return get(tables_.at(id), address, size);
}

std::map<std::uint8_t, std::int32_t> SimulatedBus::goals() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::uint8_t, std::int32_t> out;
  for (const auto& [id, t] : tables_) out[id] = static_cast<std::int32_t>(get(t, kGoalPosition, 4));
  return out;
}

bool SimulatedBus::torque(std::uint8_t id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = tables_.find(id);
  return it != tables_.end() && it->second[kTorqueEnable] != 0;
}

void SimulatedBus::send(const Bytes& b) {
  Bytes out = b;
  if (fault_ == Fault::silent) return;
  if (fault_ == Fault::corrupt && out.size() > 8) out[8] ^= 0x40;
  std::lock_guard<std::mutex> lock(mutex_);
  if (master_ >= 0) (void)!::write(master_, out.data(), out.size());
}

void SimulatedBus::wait_return_delay(std::uint8_t id) {
  long delay_us;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    delay_us = 2L * table(id)[kReturnDelayTime];
  }
  if (delay_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
}

std::uint8_t SimulatedBus::apply_write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t size) {
  Table& t = table(id);
  if (size == 0 || address + size > kControlTableSize) return kErrorDataLength;
  if (refused_.count({id, address}) || address <= 7 || address >= kFirstReadOnly) return kErrorAccess;
  if (address < kEepromEnd && t[kTorqueEnable] != 0) return kErrorAccess;
  std::uint32_t v = 0;
  for (std::size_t b = 0; b < size && b < 4; ++b) v |= static_cast<std::uint32_t>(data[b]) << (8 * b);
  if (address == kOperatingMode && v != 0 && v != 1 && v != 3 && v != 4 && v != 5 && v != 16) return kErrorDataLimit;
  if (address == kGoalCurrent && std::abs(signed_of(v, 2)) > static_cast<std::int32_t>(get(t, kCurrentLimit, 2)))
    return kErrorDataLimit;
  std::copy(data, data + size, t.begin() + address);
  if (address == kGoalPosition && t[kTorqueEnable] && follow_goals_)  // ideal motors: there at once
    put(t, kPresentPosition, 4, v);
  return 0;
}

Bytes SimulatedBus::read_table(std::uint8_t id, std::uint16_t address, std::uint16_t size) {
  Table& t = table(id);
  // Present current, modelled at the moment it is read: current-based position control's P term
  // (K_PP = P/128 per tick), capped at Goal Current; plain position control caps at Current Limit.
  double current = 0;
  const std::uint32_t mode = t[kOperatingMode];
  if (t[kTorqueEnable] && (mode == 3 || mode == 4 || mode == 5)) {
    const double error = static_cast<double>(signed_of(get(t, kGoalPosition, 4), 4)) - signed_of(get(t, kPresentPosition, 4), 4);
    const double cap = mode == 5 ? std::abs(signed_of(get(t, kGoalCurrent, 2), 2)) : get(t, kCurrentLimit, 2);
    current = std::clamp(get(t, kPositionPGain, 2) / 128.0 * error, -cap, cap);
  }
  put(t, kPresentCurrent, 2, static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(current))));
  // The winding's temperature relaxes toward what this current would hold it at (as if the current
  // had been this one since the last read).
  Thermal& heat = thermal_[id];
  const auto now = std::chrono::steady_clock::now();
  const double dt = std::chrono::duration<double>(now - heat.at).count(), amps = current / 1000.0;
  const double toward = kThermalAmbientC + kThermalRiseCPerA2 * amps * amps;
  heat.celsius += (toward - heat.celsius) * (1.0 - std::exp(-dt / kThermalTimeConstantS));
  heat.at = now;
  put(t, kPresentTemperature, 1, static_cast<std::uint32_t>(std::clamp<long>(std::lround(heat.celsius), 0, 255)));
  return Bytes(t.begin() + address, t.begin() + address + size);
}

void SimulatedBus::answer(const Packet& p) {
  const auto known = [&](std::uint8_t id) { return tables_.count(id) > 0; };
  const bool answers = p.instruction == kSyncRead || (known(p.id) && (p.instruction == kPing || p.instruction == kRead ||
                                                                      p.instruction == kWrite));
  if (answers && latency_us_ > 0) {  // the adapter holds the answer for its latency timer
    std::uniform_int_distribution<long> jitter(0, jitter_us_);
    std::this_thread::sleep_for(std::chrono::microseconds(latency_us_ + jitter(rng_)));
  }
  const auto address_of = [&] { return static_cast<std::uint16_t>(p.parameters[0] | (p.parameters[1] << 8)); };
  if (p.instruction == kPing && known(p.id)) {
    wait_return_delay(p.id);
    send(status_packet(p.id, 0, {0xB0, 0x04, 0x2E}));  // model 1200, firmware 46
  } else if (p.instruction == kRead && known(p.id) && p.parameters.size() == 4) {
    const std::uint16_t address = address_of(), size = static_cast<std::uint16_t>(p.parameters[2] | (p.parameters[3] << 8));
    wait_return_delay(p.id);
    if (address + size > kControlTableSize) {
      send(status_packet(p.id, kErrorDataLength, {}));
      return;
    }
    Bytes data;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      data = read_table(p.id, address, size);
    }
    send(status_packet(p.id, 0, data));
  } else if (p.instruction == kWrite && known(p.id) && p.parameters.size() > 2) {
    std::uint8_t error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      error = apply_write(p.id, address_of(), p.parameters.data() + 2, p.parameters.size() - 2);
    }
    wait_return_delay(p.id);
    send(status_packet(p.id, error, {}));
  } else if (p.instruction == kSyncRead && p.parameters.size() >= 4) {
    const std::uint16_t address = address_of(), size = static_cast<std::uint16_t>(p.parameters[2] | (p.parameters[3] << 8));
    if (address + size > kControlTableSize) return;
    for (std::size_t i = 4; i < p.parameters.size(); ++i) {
      const std::uint8_t id = p.parameters[i];
      if (!known(id)) continue;
      wait_return_delay(id);
      Bytes data;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        data = read_table(id, address, size);
      }
      send(status_packet(id, 0, data));
    }
  } else if (p.instruction == kSyncWrite && p.parameters.size() >= 4) {
    const std::uint16_t address = address_of();
    const std::size_t size = static_cast<std::size_t>(p.parameters[2] | (p.parameters[3] << 8));
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t at = 4; at + 1 + size <= p.parameters.size(); at += 1 + size)
      if (known(p.parameters[at])) (void)apply_write(p.parameters[at], address, p.parameters.data() + at + 1, size);  // unanswered
  }
}

void SimulatedBus::serve() {
  Bytes pending;
  while (!stop_) {
    int fd;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fd = master_;
    }
    if (fd < 0) return;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 20) <= 0) continue;
    std::uint8_t buffer[512];
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n <= 0) continue;
    pending.insert(pending.end(), buffer, buffer + n);
    for (;;) {
      static const std::uint8_t header[4] = {0xFF, 0xFF, 0xFD, 0x00};
      pending.erase(pending.begin(), std::search(pending.begin(), pending.end(), header, header + 4));
      Packet packet;
      std::size_t used = 0;
      try {
        used = parse(pending.data(), pending.size(), packet);
      } catch (const ProtocolError&) {
        pending.clear();  // a motor ignores a corrupt instruction
        break;
      }
      if (used == 0) break;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        written_.emplace_back(pending.begin(), pending.begin() + static_cast<long>(used));
      }
      pending.erase(pending.begin(), pending.begin() + static_cast<long>(used));
      answer(packet);
    }
  }
}

}  // namespace dt::dynamixel
