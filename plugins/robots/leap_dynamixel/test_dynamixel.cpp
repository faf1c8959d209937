// Dynamixel Protocol 2.0 packets against bytes worked out by hand from the e-manual's layout, with
// the CRC from an independent bit-by-bit implementation (the code under test uses a table).
#include <catch2/catch.hpp>

#include <random>

#include "dynamixel_protocol.hpp"

namespace dx = dt::dynamixel;

namespace {

// CRC-16 (polynomial 0x8005, MSB first, initial 0), one bit at a time.
std::uint16_t reference_crc(const dx::Bytes& data) {
  std::uint16_t crc = 0;
  for (std::uint8_t byte : data)
    for (int bit = 7; bit >= 0; --bit) {
      const bool in = (byte >> bit) & 1, top = (crc >> 15) & 1;
      crc = static_cast<std::uint16_t>(crc << 1);
      if (in != top) crc ^= 0x8005;
    }
  return crc;
}

dx::Bytes with_crc(dx::Bytes packet) {
  const std::uint16_t crc = reference_crc(packet);
  packet.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  packet.push_back(static_cast<std::uint8_t>(crc >> 8));
  return packet;
}

}  // namespace

TEST_CASE("Dynamixel 2.0: CRC, ping, sync read and sync write match hand-built bytes", "[dynamixel]") {
  // The e-manual's ping example for ID 1, CRC included.
  CHECK(dx::ping(1) == dx::Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E});
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    dx::Bytes data(1 + rng() % 40);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng());
    REQUIRE(dx::crc16(data.data(), data.size()) == reference_crc(data));
  }
  // Goal positions 2048 and 1024 for motors 0 and 1: address 116 = 0x74, 4 bytes each;
  // length = instruction 1 + address/size 4 + 2 x (id + 4 data) + CRC 2 = 17.
  CHECK(dx::sync_write(dx::kGoalPosition, 4, {0, 1}, {2048, 1024}) ==
        with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x11, 0x00, 0x83, 0x74, 0x00, 0x04, 0x00, 0x00, 0x00, 0x08, 0x00, 0x00,
                  0x01, 0x00, 0x04, 0x00, 0x00}));
  // Present positions of motors 0-2: address 132 = 0x84; length = 1 + 4 + 3 + 2 = 10.
  CHECK(dx::sync_read(dx::kPresentPosition, 4, {0, 1, 2}) ==
        with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0A, 0x00, 0x82, 0x84, 0x00, 0x04, 0x00, 0x00, 0x01, 0x02}));
  CHECK_THROWS_AS(dx::sync_write(dx::kGoalPosition, 4, {0, 1}, {1}), dx::ProtocolError);
}

TEST_CASE("Dynamixel 2.0: byte stuffing, status packets, refusals", "[dynamixel]") {
  // FF FF FD inside the parameters gets an extra FD, counted in the length; parsing removes it.
  const dx::Bytes p = dx::instruction_packet(3, dx::kWrite, {0xFF, 0xFF, 0xFD, 0x10});
  CHECK(p == with_crc({0xFF, 0xFF, 0xFD, 0x00, 0x03, 0x08, 0x00, 0x03, 0xFF, 0xFF, 0xFD, 0xFD, 0x10}));
  dx::Packet parsed;
  REQUIRE(dx::parse(p.data(), p.size(), parsed) == p.size());
  CHECK(parsed.id == 3);
  CHECK(parsed.instruction == dx::kWrite);
  CHECK(parsed.parameters == dx::Bytes{0xFF, 0xFF, 0xFD, 0x10});
  // A status packet: present position 2048 from motor 5, no error.
  const dx::Bytes s = dx::status_packet(5, 0, {0x00, 0x08, 0x00, 0x00});
  CHECK(s == with_crc({0xFF, 0xFF, 0xFD, 0x00, 0x05, 0x08, 0x00, 0x55, 0x00, 0x00, 0x08, 0x00, 0x00}));
  REQUIRE(dx::parse(s.data(), s.size(), parsed) == s.size());
  CHECK(parsed.instruction == dx::kStatus);
  CHECK(parsed.error == 0);
  CHECK(parsed.parameters == dx::Bytes{0x00, 0x08, 0x00, 0x00});
  // Half a packet: wait for more; a flipped bit: CRC error; garbage: no header.
  CHECK(dx::parse(s.data(), s.size() - 1, parsed) == 0);
  dx::Bytes bad = s;
  bad[9] ^= 0x01;
  CHECK_THROWS_WITH(dx::parse(bad.data(), bad.size(), parsed), "CRC mismatch");
  const dx::Bytes junk{0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77};
  CHECK_THROWS_AS(dx::parse(junk.data(), junk.size(), parsed), dx::ProtocolError);
}

TEST_CASE("Dynamixel ticks: the LEAP hand's sim-to-motor offset puts sim 0 at 2048", "[dynamixel]") {
  const double pi = 3.14159265358979323846;
  CHECK(dx::ticks_from_radians(0.0, pi) == 2048);
  CHECK(dx::ticks_from_radians(pi / 2, pi) == 3072);
  CHECK(dx::radians_from_ticks(1024, pi) == Approx(-pi / 2));
  for (double a : {-1.0, 0.3, 1.9}) CHECK(dx::radians_from_ticks(dx::ticks_from_radians(a, pi), pi) == Approx(a).margin(1e-3));
}

// --- a hand's motors on a simulated bus (a pseudo-terminal served like the LEAP hand's 16 motors) --

#include "dynamixel_bus.hpp"

namespace {

std::vector<std::uint8_t> leap_ids() {
  std::vector<std::uint8_t> ids;
  for (std::uint8_t i = 0; i < 16; ++i) ids.push_back(i);
  return ids;
}

}  // namespace

TEST_CASE("Dynamixel bus: ping, torque, goals and positions through a pseudo-terminal", "[dynamixel]") {
  dx::SimulatedBus sim(leap_ids());
  dx::MotorBus bus(sim.path(), 4000000, leap_ids(), std::chrono::milliseconds(100));
  bus.ping_all();
  bus.torque(true);
  std::vector<std::int32_t> goals;
  for (int i = 0; i < 16; ++i) goals.push_back(2048 + 10 * i);
  bus.write_goals(goals);
  const std::vector<std::int32_t> read = bus.read_positions();  // ideal motors: at their goals
  CHECK(read == goals);
  CHECK(sim.torque(15));
  // What went over the wire: 16 pings, the torque and goal sync writes, the sync read, byte for byte.
  const std::vector<dx::Bytes> wire = sim.written();
  REQUIRE(wire.size() == 16 + 3);
  CHECK(wire[0] == dx::ping(0));
  CHECK(wire[16] == dx::sync_write(dx::kTorqueEnable, 1, leap_ids(), std::vector<std::int32_t>(16, 1)));
  CHECK(wire[17] == dx::sync_write(dx::kGoalPosition, 4, leap_ids(), goals));
  CHECK(wire[18] == dx::sync_read(dx::kPresentPosition, 4, leap_ids()));
}

TEST_CASE("Dynamixel bus: a missing motor, a timeout, a corrupt answer and a vanished device are errors", "[dynamixel]") {
  const auto timeout = std::chrono::milliseconds(30);
  {
    dx::SimulatedBus sim({0, 1, 2});
    dx::MotorBus bus(sim.path(), 4000000, {0, 1, 7}, timeout);
    CHECK_THROWS_WITH(bus.ping_all(), Catch::Contains("motor 7 does not answer a ping"));
  }
  dx::SimulatedBus sim(leap_ids());
  dx::MotorBus bus(sim.path(), 4000000, leap_ids(), timeout);
  bus.read_positions();
  sim.inject(dx::SimulatedBus::Fault::silent);
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(bus.read_positions(), Catch::Contains("no answer within 30 ms"));
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::milliseconds(500));
  sim.inject(dx::SimulatedBus::Fault::corrupt);
  CHECK_THROWS_WITH(bus.read_positions(), Catch::Contains("CRC mismatch"));
  sim.inject(dx::SimulatedBus::Fault::none);
  CHECK(bus.read_positions().size() == 16);  // recovers once the line is clean
  sim.vanish();
  CHECK_THROWS_WITH(bus.read_positions(), Catch::Contains("the device is gone"));
  CHECK_THROWS_AS(dx::MotorBus("/nonexistent/ttyUSB9", 4000000, leap_ids(), timeout), dx::BusError);
}
