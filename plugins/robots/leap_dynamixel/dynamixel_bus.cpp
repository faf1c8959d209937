#include "dynamixel_bus.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cstdlib>

namespace dt::dynamixel {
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
    : port_(port, baud), ids_(std::move(ids)), timeout_(timeout) {}

void MotorBus::ping_all() {
  for (std::uint8_t id : ids_) {
    port_.write(ping(id));
    Packet p;
    try {
      p = port_.read_packet(timeout_);
    } catch (const BusError& e) {
      throw BusError("motor " + std::to_string(id) + " does not answer a ping: " + e.what());
    }
    if (p.id != id || p.instruction != kStatus)
      throw BusError("motor " + std::to_string(id) + ": unexpected answer to a ping (from id " + std::to_string(p.id) + ")");
  }
}

void MotorBus::torque(bool on) {
  port_.write(sync_write(kTorqueEnable, 1, ids_, std::vector<std::int32_t>(ids_.size(), on ? 1 : 0)));
}

std::vector<std::int32_t> MotorBus::read_positions() {
  if (failed_) port_.discard_input(std::chrono::milliseconds(20));
  failed_ = true;  // until this transaction completes
  port_.write(sync_read(kPresentPosition, kPositionBytes, ids_));
  std::vector<std::int32_t> ticks(ids_.size());
  for (std::size_t i = 0; i < ids_.size(); ++i) {
    const Packet p = port_.read_packet(timeout_);
    if (p.instruction != kStatus || p.id != ids_[i])
      throw BusError(port_.path() + ": expected the status of motor " + std::to_string(ids_[i]) + ", got id " + std::to_string(p.id));
    if (p.error != 0) throw BusError("motor " + std::to_string(p.id) + " reports error " + std::to_string(p.error));
    if (p.parameters.size() != kPositionBytes)
      throw BusError("motor " + std::to_string(p.id) + ": " + std::to_string(p.parameters.size()) + " bytes of position");
    ticks[i] = le32(p.parameters, 0);
  }
  failed_ = false;
  return ticks;
}

void MotorBus::write_goals(const std::vector<std::int32_t>& ticks) {
  port_.write(sync_write(kGoalPosition, kPositionBytes, ids_, ticks));
}

// --- the simulated bus ----------------------------------------------------------------------------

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
  for (std::uint8_t id : ids_) position_[id] = goal_[id] = start_ticks, torque_[id] = false;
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

std::vector<Bytes> SimulatedBus::written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

void SimulatedBus::set_present(const std::vector<std::int32_t>& ticks) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < ids_.size() && i < ticks.size(); ++i) position_[ids_[i]] = ticks[i];
}

std::map<std::uint8_t, std::int32_t> SimulatedBus::goals() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return goal_;
}

bool SimulatedBus::torque(std::uint8_t id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = torque_.find(id);
  return it != torque_.end() && it->second;
}

void SimulatedBus::send(const Bytes& b) {
  Bytes out = b;
  if (fault_ == Fault::silent) return;
  if (fault_ == Fault::corrupt && out.size() > 8) out[8] ^= 0x40;
  if (master_ >= 0) (void)!::write(master_, out.data(), out.size());
}

void SimulatedBus::answer(const Packet& p) {
  const auto known = [&](std::uint8_t id) { return std::find(ids_.begin(), ids_.end(), id) != ids_.end(); };
  if (p.instruction == kPing && known(p.id)) {
    send(status_packet(p.id, 0, {0xB0, 0x04, 0x2E}));  // model 1200 (XC330-class), firmware 46
  } else if (p.instruction == kSyncRead && p.parameters.size() >= 4) {
    const std::uint16_t address = static_cast<std::uint16_t>(p.parameters[0] | (p.parameters[1] << 8));
    for (std::size_t i = 4; i < p.parameters.size(); ++i) {
      const std::uint8_t id = p.parameters[i];
      if (!known(id) || address != kPresentPosition) continue;
      std::int32_t ticks;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ticks = position_[id];
      }
      const std::uint32_t v = static_cast<std::uint32_t>(ticks);
      send(status_packet(id, 0, {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                                 static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)}));
    }
  } else if (p.instruction == kSyncWrite && p.parameters.size() >= 4) {
    const std::uint16_t address = static_cast<std::uint16_t>(p.parameters[0] | (p.parameters[1] << 8));
    const std::size_t size = static_cast<std::size_t>(p.parameters[2] | (p.parameters[3] << 8));
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t at = 4; at + 1 + size <= p.parameters.size(); at += 1 + size) {
      const std::uint8_t id = p.parameters[at];
      std::uint32_t v = 0;
      for (std::size_t b = 0; b < size; ++b) v |= static_cast<std::uint32_t>(p.parameters[at + 1 + b]) << (8 * b);
      if (address == kTorqueEnable) torque_[id] = v != 0;
      if (address == kGoalPosition) {
        goal_[id] = static_cast<std::int32_t>(v);
        if (torque_[id] && follow_goals_) position_[id] = goal_[id];  // ideal motors: there at once
      }
    }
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
