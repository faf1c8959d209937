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
  const std::vector<std::int32_t> read = bus.read_state().position;  // ideal motors: at their goals
  CHECK(read == goals);
  CHECK(sim.torque(15));
  // What went over the wire: 16 pings, the torque and goal sync writes, the sync read of present
  // current, velocity and position (10 bytes from address 126), byte for byte.
  const std::vector<dx::Bytes> wire = sim.written();
  REQUIRE(wire.size() == 16 + 3);
  CHECK(wire[0] == dx::ping(0));
  CHECK(wire[16] == dx::sync_write(dx::kTorqueEnable, 1, leap_ids(), std::vector<std::int32_t>(16, 1)));
  CHECK(wire[17] == dx::sync_write(dx::kGoalPosition, 4, leap_ids(), goals));
  CHECK(wire[18] == dx::sync_read(dx::kPresentCurrent, 10, leap_ids()));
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
  bus.read_state();
  sim.inject(dx::SimulatedBus::Fault::silent);
  const auto start = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(bus.read_state(), Catch::Contains("no answer within 30 ms"));
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::milliseconds(500));
  sim.inject(dx::SimulatedBus::Fault::corrupt);
  CHECK_THROWS_WITH(bus.read_state(), Catch::Contains("CRC mismatch"));
  sim.inject(dx::SimulatedBus::Fault::none);
  CHECK(bus.read_state().position.size() == 16);  // recovers once the line is clean
  sim.vanish();
  CHECK_THROWS_WITH(bus.read_state(), Catch::Contains("the device is gone"));
  CHECK_THROWS_AS(dx::MotorBus("/nonexistent/ttyUSB9", 4000000, leap_ids(), timeout), dx::BusError);
}

// --- bring-up: the LEAP API's motor settings, the adapter's timing -------------------------------

#include <filesystem>
#include <fstream>

TEST_CASE("Dynamixel configure: the LEAP API's settings, byte for byte, then read back", "[dynamixel]") {
  dx::SimulatedBus sim({0, 1});  // factory motors: torque off, position control, 500 us return delay
  dx::MotorBus bus(sim.path(), 4000000, {0, 1}, std::chrono::milliseconds(100));
  const std::vector<std::string> done = bus.configure(dx::MotorSettings{});
  const std::vector<dx::Bytes> wire = sim.written();
  // Worked out by hand from the e-manual: sync read = FE, length, 82, address (2), size (2), ids;
  // sync write = FE, length, 83, address (2), size (2), then id + value per motor (little-endian).
  const std::vector<dx::Bytes> expected = {
      // what is there: Torque Enable (64), Return Delay Time (9), Operating Mode (11)
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x40, 0x00, 0x01, 0x00, 0x00, 0x01}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x09, 0x00, 0x01, 0x00, 0x00, 0x01}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x0B, 0x00, 0x01, 0x00, 0x00, 0x01}),
      // EEPROM (they differ, torque is off): return delay 0, operating mode 5
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0B, 0x00, 0x83, 0x09, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0B, 0x00, 0x83, 0x0B, 0x00, 0x01, 0x00, 0x00, 0x05, 0x01, 0x05}),
      // P (84): motor 0 is a side joint, 0.75 x 600 = 450 = 0x01C2; motor 1 600 = 0x0258
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0D, 0x00, 0x83, 0x54, 0x00, 0x02, 0x00, 0x00, 0xC2, 0x01, 0x01, 0x58, 0x02}),
      // I (82): 0
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0D, 0x00, 0x83, 0x52, 0x00, 0x02, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00}),
      // D (80): 0.75 x 200 = 150 = 0x96; 200 = 0xC8
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0D, 0x00, 0x83, 0x50, 0x00, 0x02, 0x00, 0x00, 0x96, 0x00, 0x01, 0xC8, 0x00}),
      // Goal Current (102 = 0x66): 350 = 0x015E
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0D, 0x00, 0x83, 0x66, 0x00, 0x02, 0x00, 0x00, 0x5E, 0x01, 0x01, 0x5E, 0x01}),
      // read back: 9, 11, 84, 82, 80, 102
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x09, 0x00, 0x01, 0x00, 0x00, 0x01}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x0B, 0x00, 0x01, 0x00, 0x00, 0x01}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x54, 0x00, 0x02, 0x00, 0x00, 0x01}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x52, 0x00, 0x02, 0x00, 0x00, 0x01}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x50, 0x00, 0x02, 0x00, 0x00, 0x01}),
      with_crc({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x66, 0x00, 0x02, 0x00, 0x00, 0x01}),
  };
  REQUIRE(wire.size() == expected.size());
  for (std::size_t i = 0; i < wire.size(); ++i) {
    INFO("packet " << i);
    CHECK(wire[i] == expected[i]);
  }
  CHECK(sim.get_register(1, dx::kOperatingMode, 1) == 5);
  CHECK(sim.get_register(0, dx::kPositionPGain, 2) == 450);
  CHECK(sim.get_register(1, dx::kGoalCurrent, 2) == 350);
  CHECK(sim.get_register(1, dx::kReturnDelayTime, 1) == 0);
  CHECK(done.front() == "operating mode 5, return delay 0 us: written");

  // Again with torque on and the EEPROM already right: only the RAM registers are written, and
  // torque stays on (the fingers do not go limp).
  bus.torque(true);
  // The torque write is unanswered: a read's round trip makes sure the simulated bus has taken it
  // before counting (the count raced the bus's thread otherwise).
  (void)bus.read_state();
  const std::size_t before = sim.written().size();
  CHECK(bus.configure(dx::MotorSettings{}).front() == "operating mode 5, return delay 0 us: already set");
  CHECK(sim.written().size() - before == 3 + 4 + 6);
  CHECK(sim.torque(0));
  // A new mode while torque is on: torque goes off first, then the EEPROM is written.
  dx::MotorSettings position_mode;
  position_mode.operating_mode = 3;
  const std::vector<std::string> redone = bus.configure(position_mode);
  CHECK(redone.front() == "torque was on: turned off to write EEPROM");
  CHECK(sim.get_register(0, dx::kOperatingMode, 1) == 3);
  CHECK_FALSE(sim.torque(0));
}

TEST_CASE("Dynamixel configure: a motor that does not take a setting is refused by motor and register", "[dynamixel]") {
  {
    dx::SimulatedBus sim({0, 1, 2});
    sim.refuse_writes(2, dx::kPositionPGain);
    dx::MotorBus bus(sim.path(), 4000000, {0, 1, 2}, std::chrono::milliseconds(100));
    CHECK_THROWS_WITH(bus.configure(dx::MotorSettings{}),
                      "motor 2: Position P Gain (address 84) reads 400 after 600 was written: the motor did not take it");
  }
  {
    dx::SimulatedBus sim({0, 1});
    sim.set_register(1, dx::kCurrentLimit, 2, 300);  // set lower on this motor, e.g. with Dynamixel Wizard
    sim.set_register(1, dx::kGoalCurrent, 2, 300);
    dx::MotorBus bus(sim.path(), 4000000, {0, 1}, std::chrono::milliseconds(100));
    CHECK_THROWS_WITH(bus.configure(dx::MotorSettings{}),
                      Catch::Contains("motor 1: Goal Current (address 102) reads 300 after 350 was written") &&
                          Catch::Contains("Current Limit (address 38) is 300"));
  }
  // The simulated motors refuse EEPROM writes while torque is on, with an access error, as the
  // e-manual says real ones do.
  dx::SimulatedBus sim({3});
  dx::SerialPort port(sim.path(), 4000000);
  port.write(dx::sync_write(dx::kTorqueEnable, 1, {3}, {1}));
  port.write(dx::write(3, dx::kOperatingMode, {5}));
  dx::Packet status = port.read_packet(std::chrono::milliseconds(200));
  CHECK(status.error == dx::kErrorAccess);
  CHECK(sim.get_register(3, dx::kOperatingMode, 1) == 3);
  port.write(dx::write(3, dx::kPositionPGain, {0x58, 0x02}));  // RAM: taken
  status = port.read_packet(std::chrono::milliseconds(200));
  CHECK(status.error == 0);
  CHECK(sim.get_register(3, dx::kPositionPGain, 2) == 600);
  port.write(dx::read(3, dx::kPositionPGain, 2));
  status = port.read_packet(std::chrono::milliseconds(200));
  CHECK(status.parameters == dx::Bytes{0x58, 0x02});
}

TEST_CASE("Dynamixel timing: the adapter's latency and the motors' return delay show in the round trip", "[dynamixel]") {
  dx::SimulatedBus sim(leap_ids());
  dx::MotorBus bus(sim.path(), 4000000, leap_ids(), std::chrono::milliseconds(100));
  // Factory Return Delay Time 250 (500 us) on each of 16 motors: 8 ms a sync read.
  CHECK(bus.measure_round_trip(3).median_ms >= 8.0);
  bus.configure(dx::MotorSettings{});
  sim.set_latency(std::chrono::milliseconds(16), std::chrono::milliseconds(2));  // an FTDI adapter left at 16 ms
  const dx::RoundTrip slow = bus.measure_round_trip(4);
  CHECK(slow.median_ms >= 16.0);
  CHECK(slow.max_ms >= slow.median_ms);
  // The loop's own timeout (100 ms here) is not at stake; 10 ms would be.
  dx::MotorBus tight(sim.path(), 4000000, leap_ids(), std::chrono::milliseconds(10));
  CHECK_THROWS_WITH(tight.read_state(), Catch::Contains("no answer within 10 ms"));
  sim.set_latency(std::chrono::milliseconds(1), std::chrono::microseconds(0));
  CHECK(bus.measure_round_trip(4).median_ms >= 1.0);
}

TEST_CASE("Dynamixel adapter: the USB-serial latency timer is read through /dev/serial/by-id, set or refused", "[dynamixel]") {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / "dt_latency_timer_test";
  fs::remove_all(root);
  fs::create_directories(root / "dev" / "serial" / "by-id");
  fs::create_directories(root / "sys" / "bus" / "usb-serial" / "devices" / "ttyUSB3");
  std::ofstream(root / "dev" / "ttyUSB3") << "";
  fs::create_symlink("../../ttyUSB3", root / "dev" / "serial" / "by-id" / "usb-FTDI_USB__-__Serial_Converter_FT3M9-if00-port0");
  const fs::path timer = root / "sys" / "bus" / "usb-serial" / "devices" / "ttyUSB3" / "latency_timer";
  std::ofstream(timer) << "16\n";
  const std::string port = (root / "dev" / "serial" / "by-id" / "usb-FTDI_USB__-__Serial_Converter_FT3M9-if00-port0").string();
  const std::string sys = (root / "sys").string();
  CHECK_THROWS_WITH(dx::check_latency_timer(port, 1, false, sys),
                    Catch::Contains("latency timer is 16 ms") && Catch::Contains("echo 1 | sudo tee " + timer.string()));
  CHECK(dx::check_latency_timer(port, 1, true, sys) == "latency timer: was 16 ms, set to 1 ms (" + timer.string() + ")");
  std::ifstream in(timer);
  int now = 0;
  in >> now;
  CHECK(now == 1);
  CHECK(dx::check_latency_timer(port, 1, false, sys) == "latency timer: 1 ms (" + timer.string() + ")");
  CHECK_THAT(dx::check_latency_timer("/dev/pts/0", 1, true, sys), Catch::Contains("not checked"));
  fs::remove_all(root);
}
