// Dynamixel Protocol 2.0 packets (ROBOTIS e-manual, "Protocol 2.0"): the framing, CRC-16 and byte
// stuffing, and the instructions a hand needs — ping, sync read and sync write — plus the status
// packets that answer them. Pure functions on bytes: the serial port and the robot plugin's
// lifecycle sit on top (issue 9), and a simulated bus in the tests speaks the same code.
//
//   instruction: FF FF FD 00 | id | length (2, LE) | instruction | parameters | CRC (2, LE)
//   status:      FF FF FD 00 | id | length (2, LE) | 0x55 | error | parameters | CRC (2, LE)
// length counts instruction (or 0x55 + error), parameters and CRC, after stuffing. Stuffing: in
// everything after the header, FF FF FD is followed by an extra FD, so no header appears inside.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace dt::dynamixel {

using Bytes = std::vector<std::uint8_t>;

constexpr std::uint8_t kBroadcastId = 0xFE;
constexpr std::uint8_t kPing = 0x01, kRead = 0x02, kWrite = 0x03, kSyncRead = 0x82, kSyncWrite = 0x83, kStatus = 0x55;
// X-series control table (e-manual, XC330/XM430, the LEAP hand's motors): the registers this plugin
// touches, by address. EEPROM (below kEepromEnd) takes writes only while torque is off.
constexpr std::uint16_t kModelNumber = 0, kFirmwareVersion = 6, kReturnDelayTime = 9, kOperatingMode = 11,
                        kTemperatureLimit = 31, kCurrentLimit = 38, kTorqueEnable = 64, kPositionDGain = 80,
                        kPositionIGain = 82, kPositionPGain = 84, kGoalCurrent = 102, kGoalPosition = 116,
                        kPresentCurrent = 126, kPresentVelocity = 128, kPresentPosition = 132,
                        kPresentTemperature = 146;  // degrees C, one byte
constexpr std::uint16_t kEepromEnd = 64, kControlTableSize = 147;
constexpr std::uint16_t kPositionBytes = 4;
// Present current, velocity and position are consecutive: one sync read of 10 bytes from 126.
constexpr std::uint16_t kPresentStateBytes = 10;
constexpr std::uint8_t kCurrentBasedPositionMode = 5;
constexpr double kTicksPerRadian = 4096.0 / (2.0 * 3.14159265358979323846);  // 0.088 deg per tick
constexpr double kVelocityUnitRpm = 0.229;                                     // Present Velocity's unit
// A register's name as the e-manual's control table gives it, with its address: "Goal Current (102)".
std::string register_name(std::uint16_t address);

// The error byte of a status packet (bit 7 is the hardware-alert flag): its number, in words.
constexpr std::uint8_t kErrorResultFail = 1, kErrorInstruction = 2, kErrorCrc = 3, kErrorDataRange = 4,
                       kErrorDataLength = 5, kErrorDataLimit = 6, kErrorAccess = 7, kErrorAlert = 0x80;
std::string status_error_name(std::uint8_t error);

class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// CRC-16/IBM as Protocol 2.0 uses it: polynomial 0x8005, not reflected, initial value 0, over every
// byte before the CRC (header included).
std::uint16_t crc16(const std::uint8_t* data, std::size_t size);

// A complete instruction packet (stuffed, with CRC).
Bytes instruction_packet(std::uint8_t id, std::uint8_t instruction, const Bytes& parameters);

Bytes ping(std::uint8_t id);
// Sync read of `size` bytes at `address` from each id (one status packet per id comes back).
Bytes sync_read(std::uint16_t address, std::uint16_t size, const std::vector<std::uint8_t>& ids);
// Read or write one motor's registers (each answered by a status packet).
Bytes read(std::uint8_t id, std::uint16_t address, std::uint16_t size);
Bytes write(std::uint8_t id, std::uint16_t address, const Bytes& data);
// Sync write of one value per id, `size` bytes each, little-endian.
Bytes sync_write(std::uint16_t address, std::uint16_t size, const std::vector<std::uint8_t>& ids,
                 const std::vector<std::int32_t>& values);

struct Packet {
  std::uint8_t id = 0;
  std::uint8_t instruction = 0;  // kStatus for a status packet
  std::uint8_t error = 0;        // status packets only
  Bytes parameters;              // unstuffed
};

// Parses one packet at the start of `data` (instruction or status); returns the bytes it used, or 0
// when `data` holds only part of a packet. Throws ProtocolError on a bad CRC or malformed length.
std::size_t parse(const std::uint8_t* data, std::size_t size, Packet& out);

// A status packet (for the simulated bus in tests).
Bytes status_packet(std::uint8_t id, std::uint8_t error, const Bytes& parameters);

// Radians of the simulated joint <-> motor ticks, with the hand's sim-to-motor angle offset
// (LEAP: motor = sim + pi) and 2048 ticks at a motor angle of pi.
std::int32_t ticks_from_radians(double sim_angle, double offset_rad);
double radians_from_ticks(std::int32_t ticks, double offset_rad);

}  // namespace dt::dynamixel
