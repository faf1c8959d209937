#include "dynamixel_protocol.hpp"

#include <array>
#include <cmath>

namespace dt::dynamixel {
namespace {

constexpr std::uint8_t kHeader[4] = {0xFF, 0xFF, 0xFD, 0x00};

// The CRC table, computed from the polynomial (MSB first), once.
const std::array<std::uint16_t, 256>& crc_table() {
  static const std::array<std::uint16_t, 256> table = [] {
    std::array<std::uint16_t, 256> t{};
    for (unsigned i = 0; i < 256; ++i) {
      std::uint16_t c = static_cast<std::uint16_t>(i << 8);
      for (int bit = 0; bit < 8; ++bit) c = static_cast<std::uint16_t>((c & 0x8000) ? (c << 1) ^ 0x8005 : (c << 1));
      t[i] = c;
    }
    return t;
  }();
  return table;
}

void put16(Bytes& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}

// Appends `body` stuffed: after each FF FF FD, one more FD.
void put_stuffed(Bytes& out, const Bytes& body) {
  for (std::size_t i = 0; i < body.size(); ++i) {
    out.push_back(body[i]);
    const std::size_t n = out.size();
    if (body[i] == 0xFD && n >= 3 && out[n - 2] == 0xFF && out[n - 3] == 0xFF) out.push_back(0xFD);
  }
}

Bytes frame(std::uint8_t id, const Bytes& body) {  // body: instruction [+ error] + parameters
  Bytes stuffed;
  stuffed.reserve(body.size() + 4);
  // Stuffing looks back across the instruction byte, so stuff the body on its own first.
  put_stuffed(stuffed, body);
  Bytes out(kHeader, kHeader + 4);
  out.push_back(id);
  put16(out, static_cast<std::uint16_t>(stuffed.size() + 2));
  out.insert(out.end(), stuffed.begin(), stuffed.end());
  put16(out, crc16(out.data(), out.size()));
  return out;
}

}  // namespace

std::uint16_t crc16(const std::uint8_t* data, std::size_t size) {
  const auto& table = crc_table();
  std::uint16_t crc = 0;
  for (std::size_t i = 0; i < size; ++i)
    crc = static_cast<std::uint16_t>((crc << 8) ^ table[((crc >> 8) ^ data[i]) & 0xFF]);
  return crc;
}

Bytes instruction_packet(std::uint8_t id, std::uint8_t instruction, const Bytes& parameters) {
  Bytes body{instruction};
  body.insert(body.end(), parameters.begin(), parameters.end());
  return frame(id, body);
}

Bytes status_packet(std::uint8_t id, std::uint8_t error, const Bytes& parameters) {
  Bytes body{kStatus, error};
  body.insert(body.end(), parameters.begin(), parameters.end());
  return frame(id, body);
}

Bytes ping(std::uint8_t id) { return instruction_packet(id, kPing, {}); }

Bytes read(std::uint8_t id, std::uint16_t address, std::uint16_t size) {
  Bytes p;
  put16(p, address);
  put16(p, size);
  return instruction_packet(id, kRead, p);
}

Bytes write(std::uint8_t id, std::uint16_t address, const Bytes& data) {
  Bytes p;
  put16(p, address);
  p.insert(p.end(), data.begin(), data.end());
  return instruction_packet(id, kWrite, p);
}

Bytes sync_read(std::uint16_t address, std::uint16_t size, const std::vector<std::uint8_t>& ids) {
  Bytes p;
  put16(p, address);
  put16(p, size);
  p.insert(p.end(), ids.begin(), ids.end());
  return instruction_packet(kBroadcastId, kSyncRead, p);
}

Bytes sync_write(std::uint16_t address, std::uint16_t size, const std::vector<std::uint8_t>& ids,
                 const std::vector<std::int32_t>& values) {
  if (ids.size() != values.size()) throw ProtocolError("sync write: " + std::to_string(ids.size()) + " ids, " +
                                                       std::to_string(values.size()) + " values");
  if (size < 1 || size > 4) throw ProtocolError("sync write: data size must be 1 to 4 bytes");
  Bytes p;
  put16(p, address);
  put16(p, size);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    p.push_back(ids[i]);
    const std::uint32_t v = static_cast<std::uint32_t>(values[i]);
    for (std::uint16_t b = 0; b < size; ++b) p.push_back(static_cast<std::uint8_t>((v >> (8 * b)) & 0xFF));
  }
  return instruction_packet(kBroadcastId, kSyncWrite, p);
}

std::size_t parse(const std::uint8_t* data, std::size_t size, Packet& out) {
  if (size < 7) return 0;
  for (int k = 0; k < 4; ++k)
    if (data[k] != kHeader[k]) throw ProtocolError("packet does not start with FF FF FD 00");
  const std::size_t length = static_cast<std::size_t>(data[5]) | (static_cast<std::size_t>(data[6]) << 8);
  if (length < 3) throw ProtocolError("packet length " + std::to_string(length) + " is too short");
  const std::size_t total = 7 + length;
  if (size < total) return 0;
  const std::uint16_t crc = static_cast<std::uint16_t>(data[total - 2] | (data[total - 1] << 8));
  if (crc16(data, total - 2) != crc) throw ProtocolError("CRC mismatch");
  // Unstuff: drop the FD that follows FF FF FD.
  Bytes body;
  for (std::size_t i = 7; i < total - 2; ++i) {
    if (data[i] == 0xFD && body.size() >= 3 && body[body.size() - 1] == 0xFD && body[body.size() - 2] == 0xFF &&
        body[body.size() - 3] == 0xFF)
      continue;
    body.push_back(data[i]);
  }
  out.id = data[4];
  out.instruction = body.at(0);
  std::size_t first = 1;
  out.error = 0;
  if (out.instruction == kStatus) {
    if (body.size() < 2) throw ProtocolError("status packet without an error byte");
    out.error = body[1];
    first = 2;
  }
  out.parameters.assign(body.begin() + static_cast<long>(first), body.end());
  return total;
}

std::string register_name(std::uint16_t address) {
  const char* name = "register";
  switch (address) {
    case kModelNumber: name = "Model Number"; break;
    case kFirmwareVersion: name = "Firmware Version"; break;
    case kReturnDelayTime: name = "Return Delay Time"; break;
    case kOperatingMode: name = "Operating Mode"; break;
    case kTemperatureLimit: name = "Temperature Limit"; break;
    case kCurrentLimit: name = "Current Limit"; break;
    case kTorqueEnable: name = "Torque Enable"; break;
    case kPositionDGain: name = "Position D Gain"; break;
    case kPositionIGain: name = "Position I Gain"; break;
    case kPositionPGain: name = "Position P Gain"; break;
    case kGoalCurrent: name = "Goal Current"; break;
    case kGoalPosition: name = "Goal Position"; break;
    case kPresentCurrent: name = "Present Current"; break;
    case kPresentVelocity: name = "Present Velocity"; break;
    case kPresentPosition: name = "Present Position"; break;
    case kPresentTemperature: name = "Present Temperature"; break;
    default: break;
  }
  return std::string(name) + " (address " + std::to_string(address) + ")";
}

std::string status_error_name(std::uint8_t error) {
  std::string out;
  switch (error & 0x7F) {
    case 0: break;
    case kErrorResultFail: out = "result fail"; break;
    case kErrorInstruction: out = "instruction error"; break;
    case kErrorCrc: out = "CRC error"; break;
    case kErrorDataRange: out = "data range error"; break;
    case kErrorDataLength: out = "data length error"; break;
    case kErrorDataLimit: out = "data limit error (value out of the register's range)"; break;
    case kErrorAccess: out = "access error (read-only, or EEPROM while torque is on)"; break;
    default: out = "error " + std::to_string(error & 0x7F); break;
  }
  if (error & kErrorAlert) out += std::string(out.empty() ? "" : ", ") + "hardware alert (see Hardware Error Status)";
  return out;
}

std::int32_t ticks_from_radians(double sim_angle, double offset_rad) {
  return static_cast<std::int32_t>(std::lround((sim_angle + offset_rad) * kTicksPerRadian));
}

double radians_from_ticks(std::int32_t ticks, double offset_rad) {
  return static_cast<double>(ticks) / kTicksPerRadian - offset_rad;
}

}  // namespace dt::dynamixel
