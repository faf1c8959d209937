// Deployment: the host-enforced limits and lifecycle, the LEAP robot plugin through its stand-in
// (its own simulated Dynamixel bus, with fault drills), the perception sources, and the deploy
// loop's safety behaviour. The plugin's wire-level tests live beside it
// (plugins/robots/leap_dynamixel/test_dynamixel.cpp).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "core/adapters/perception.hpp"
#include "core/adapters/robot.hpp"
#include "core/common/error.hpp"
#include "core/deploy/deploy.hpp"
#include "core/references/reference_generator.hpp"
#include "test_support.hpp"

using Catch::Contains;
namespace fs = std::filesystem;

namespace {

std::string temp(const std::string& name) { return (fs::temp_directory_path() / name).string(); }

dt::Experiment leap_experiment(const std::string& deploy = "", bool with_arm = true) {
  const dt::ExperimentConfig c = dt::parse_config(
      "experiment: deploy_test\n"
      "plugins: {hand: dextrack.hand.leap}\n"
      "generate: {seed: 5, train: 0, s0: 2, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1,"
      " frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}\n"
      "env: {worlds: 1, threads: 1}\n"
      // Generous timeouts: the simulated bus answers from a thread of a possibly busy test machine.
      "deploy: {realtime: false, count: 1" + std::string(deploy.find("watchdog_s") == std::string::npos ? ", watchdog_s: 2.0" : "") + ","
      " robot: {plugin: dextrack.robot.leap_dynamixel, options: {timeout_ms: '200', stand_in_latency_ms: '1'}}" + std::string(with_arm ? ", arm: {plugin: dextrack.robot.simulated_arm}" : "") +
          (deploy.empty() ? "" : ", " + deploy) + "}\n",
      temp("deploy_test.yaml"));
  return dt::prepare_experiment(c, dt::test::host());
}

const dt::ReferenceSet& leap_references() {
  static const dt::ReferenceSet set = dt::generate_benchmark(leap_experiment());
  return set;
}

// One motor tick of the LEAP hand's Dynamixel motors (4096 per turn), in radians.
constexpr double kTick = 2 * M_PI / 4096;

dt::Robot leap_stand_in(const dt::Experiment& e, std::map<std::string, std::string> options = {{"timeout_ms", "20"}}) {
  return dt::Robot(dt::test::host().get("dextrack.robot.leap_dynamixel", DT_KIND_ROBOT), e.hand, options, true);
}

std::vector<double> goals(dt::Robot& robot) {
  std::vector<double> g(robot.size());
  robot.stand_in_goals(g.data());
  return g;
}

// Reads at ~100 Hz for `duration`; every read must succeed.
void read_ok_for(dt::Robot& robot, std::chrono::milliseconds duration) {
  std::vector<double> q(robot.size());
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < duration) {
    REQUIRE(robot.read(q.data()));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// Reads at ~100 Hz until one fails (at most `limit`); the seconds that took.
double seconds_until_a_read_fails(dt::Robot& robot, std::chrono::seconds limit) {
  std::vector<double> q(robot.size());
  const auto start = std::chrono::steady_clock::now();
  while (robot.read(q.data())) {
    REQUIRE(std::chrono::steady_clock::now() - start < limit);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A controller that throws the hand around: full-scale random actions, then NaN from `nan_from`.
class WildController : public dt::Controller {
 public:
  explicit WildController(long nan_from = -1) : nan_from_(nan_from) {}
  std::string name() const override { return "wild"; }
  void act(const double*, std::size_t worlds, std::size_t, double* actions, std::size_t dofs) override {
    std::uniform_int_distribution<int> sign(0, 1);
    for (std::size_t i = 0; i < worlds * dofs; ++i)
      actions[i] = (nan_from_ >= 0 && calls_ >= nan_from_) ? std::nan("") : (sign(rng_) ? 1.0 : -1.0);
    ++calls_;
  }

 private:
  std::mt19937 rng_{4};
  long nan_from_, calls_ = 0;
};

std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("command limits: every command stays inside the joint limits and the rate limit, NaN holds", "[deploy]") {
  dt::CommandLimiter limiter({{-1, 0, -0.5}, {1, 2, 0.5}, {0.1, 0.05, 0.2}});
  const double start[3] = {0, 1, 0};
  limiter.reset(start);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> wild(-100, 100);
  std::vector<double> previous(start, start + 3), out(3);
  for (int k = 0; k < 2000; ++k) {
    const double wanted[3] = {wild(rng), wild(rng), k % 7 == 0 ? 1e300 : wild(rng)};
    REQUIRE(limiter.limit(wanted, out.data()));
    for (std::size_t i = 0; i < 3; ++i) {
      REQUIRE(out[i] >= limiter.limits().lower[i]);
      REQUIRE(out[i] <= limiter.limits().upper[i]);
      REQUIRE(std::abs(out[i] - previous[i]) <= limiter.limits().max_step[i] + 1e-12);
    }
    previous = out;
  }
  const double bad[3] = {0, std::nan(""), 0};
  CHECK_FALSE(limiter.limit(bad, out.data()));
  CHECK(out == previous);  // hold the last command
  // Starting outside the limits, it walks back in at the rate limit rather than jumping.
  const double outside[3] = {1.5, 1, 0};
  limiter.reset(outside);
  const double zero[3] = {0, 1, 0};
  limiter.limit(zero, out.data());
  CHECK(out[0] == Approx(1.4));
}

TEST_CASE("robot lifecycle: no goal reaches the device before activate, the host refuses writes when inactive",
          "[deploy][dynamixel]") {
  const dt::Experiment e = leap_experiment();
  dt::Robot robot = leap_stand_in(e);
  CHECK(robot.joint_count() == 16);
  CHECK(robot.wrist_dof() == 0);
  std::vector<double> q(16, 0.0);
  CHECK_FALSE(robot.read(q.data()));  // unconfigured: nothing to read from
  CHECK_THROWS_WITH(robot.write(q.data()), Contains("only sent to an active robot"));
  CHECK_THROWS_WITH(robot.activate(), Contains("cannot activate when unconfigured"));
  robot.configure();
  REQUIRE(robot.read(q.data()));
  for (double v : q) CHECK(v == Approx(0.0).margin(1e-5));  // 2048 ticks = sim 0 (offset 3.14159, not quite pi)
  CHECK_THROWS_WITH(robot.write(q.data()), Contains("write when inactive"));
  CHECK_THROWS_WITH(goals(robot), Contains("no goal was sent yet"));
  robot.activate();
  CHECK(goals(robot) == q);  // activate holds where the hand is
  q[1] = 0.5;
  REQUIRE(robot.write(q.data()));
  // Motor 1 at 2048 + round(0.5 * 4096 / 2pi) = 2374 ticks: the goal in whole ticks.
  const std::vector<double> g = goals(robot);
  CHECK(g[1] == Approx(0.5).margin(kTick / 2));
  CHECK(g[1] != 0.5);
  CHECK(g[0] == Approx(0.0).margin(1e-5));
  robot.stand_in_follow(true);  // ideal motors: the next read is the goal
  std::vector<double> read(16);
  REQUIRE(robot.read(read.data()));
  CHECK(read == g);
  robot.deactivate();
  CHECK_THROWS(robot.write(q.data()));
  CHECK(robot.writes() == 1);
}

TEST_CASE("robot faults: a timeout, a CRC error or a vanished device send it to its safe state at once",
          "[deploy][dynamixel]") {
  const dt::Experiment e = leap_experiment();
  for (const std::string fault : {"silent", "corrupt"}) {
    dt::Robot robot = leap_stand_in(e);
    robot.configure();
    robot.activate();
    std::vector<double> q(16, 0.1);
    REQUIRE(robot.write(q.data()));
    std::vector<double> read(16);
    REQUIRE(robot.read(read.data()));
    robot.stand_in_inject(fault);
    CHECK_FALSE(robot.read(read.data()));
    CHECK(robot.state() == dt::RobotState::fault);
    CHECK_THAT(robot.fault(), Contains(fault == "silent" ? "no answer" : "CRC mismatch"));
    // The safe state holds the last position read, then nothing more is sent.
    for (double g : goals(robot)) CHECK(g == Approx(0.1).margin(kTick));
    CHECK_THROWS(robot.write(q.data()));
    CHECK(robot.writes() == 1);
  }
  dt::Robot robot = leap_stand_in(e);
  robot.configure();
  robot.activate();
  robot.stand_in_inject("vanish");
  std::vector<double> q(16, 0.0);
  CHECK_FALSE(robot.read(q.data()));  // every cycle starts with a read: the loss shows there
  CHECK(robot.state() == dt::RobotState::fault);
  CHECK_THAT(robot.fault(), Contains("the device is gone"));
  CHECK_THROWS(robot.write(q.data()));
  CHECK_THROWS_WITH(robot.stand_in_inject("flood"), Contains("expected none, silent, corrupt, vanish, refuse:<motor>:<address> or heat:<motor>:<celsius>"));
  // Only a stand-in takes stand-in calls, and only a plugin with the capability can be one.
  dt::Robot real(dt::test::host().get("dextrack.robot.leap_dynamixel", DT_KIND_ROBOT), e.hand, {{"port", "/dev/null"}});
  CHECK_THROWS_WITH(goals(real), Contains("no stand-in"));
  CHECK_THROWS_WITH(dt::Robot(dt::test::host().get("dextrack.robot.simulated_arm", DT_KIND_ROBOT), e.hand, {}, true),
                    Contains("capability stand_in"));
  // Wrong options are refused by name before any hardware is touched.
  CHECK_THROWS_WITH(dt::Robot(dt::test::host().get("dextrack.robot.leap_dynamixel", DT_KIND_ROBOT), e.hand,
                              {{"port", "/dev/null"}, {"speed", "1"}}),
                    Contains("unknown option 'speed'"));
  CHECK_THROWS_WITH(dt::Robot(dt::test::host().get("dextrack.robot.leap_dynamixel", DT_KIND_ROBOT), e.hand, {}),
                    Contains("option port is required"));
}

TEST_CASE("LEAP bring-up: the motors are set up and checked before torque, a slow adapter is refused naming its latency timer",
          "[deploy][dynamixel]") {
  const dt::Experiment e = leap_experiment();
  {
    dt::Robot robot = leap_stand_in(e, {{"stand_in_latency_ms", "1"}});
    robot.configure();
    const std::string said = robot.report();
    CHECK_THAT(said, Contains("16 motors answer"));
    CHECK_THAT(said, Contains("operating mode 5, return delay 0 us: written"));
    CHECK_THAT(said, Contains("position P/I/D 600/0/200 (motors 0, 4, 8 at 0.75 of that), goal current 350: written"));
    CHECK_THAT(said, Contains("every setting read back from 16 motors"));
    CHECK_THAT(said, Contains("round trip"));
  }
  // An FTDI adapter left at its 16 ms default: configure measures the round trip and refuses, so
  // the motors never get torque.
  dt::Robot slow = leap_stand_in(e, {{"stand_in_latency_ms", "16"}});
  CHECK_THROWS_WITH(slow.configure(), Contains("round trip") && Contains("above max_round_trip_ms 10.0") &&
                                          Contains("latency timer") && Contains("set it to 1 ms"));
  CHECK(slow.state() == dt::RobotState::fault);
  CHECK_THROWS(slow.activate());
  // A setting a motor does not take: named by motor and register.
  dt::Robot too_much = leap_stand_in(e, {{"current_limit_ma", "1200"}});
  CHECK_THROWS_WITH(too_much.configure(), Contains("motor 0: Goal Current (address 102) reads") &&
                                              Contains("Current Limit (address 38) is 1000"));
  dt::Robot deaf = leap_stand_in(e);
  deaf.stand_in_inject("refuse:5:80");
  CHECK_THROWS_WITH(deaf.configure(), Contains("motor 5: Position D Gain (address 80) reads 0 after 200 was written"));
  // Options are checked at create, by name.
  CHECK_THROWS_WITH(leap_stand_in(e, {{"return_delay_us", "3"}}), Contains("2 us steps"));
  CHECK_THROWS_WITH(leap_stand_in(e, {{"max_round_trip_ms", "30"}, {"timeout_ms", "20"}}), Contains("must be below timeout_ms"));
  CHECK_THROWS_WITH(dt::Robot(dt::test::host().get("dextrack.robot.leap_dynamixel", DT_KIND_ROBOT), e.hand,
                              {{"port", "/dev/null"}, {"stand_in_latency_ms", "16"}}),
                    Contains("applies to a dry run's stand-in only"));
}

TEST_CASE("LEAP probe: every motor answers and how it is set up, with nothing written", "[deploy][dynamixel]") {
  const dt::Experiment e = leap_experiment();
  dt::Robot robot = leap_stand_in(e);
  REQUIRE(robot.can_probe());
  robot.probe();
  const std::string said = robot.report();
  CHECK_THAT(said, Contains("16 motors answer (ids 0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15, model 1200)"));
  CHECK_THAT(said, Contains("motor  torque  mode  return_delay_us  P_gain"));
  CHECK_THAT(said, Contains("    0     off     3              500     400"));  // factory settings: nothing written
  CHECK_THAT(said, Contains("probe wrote nothing"));
  CHECK(robot.state() == dt::RobotState::unconfigured);
  robot.configure();  // and the robot is still fresh for its bring-up
  CHECK_THROWS_WITH(robot.probe(), Contains("cannot probe when inactive"));
  dt::Robot arm(dt::test::host().get("dextrack.robot.simulated_arm", DT_KIND_ROBOT), e.hand, {});
  CHECK_THROWS_WITH(arm.probe(), Contains("cannot probe its device (capability probe)"));
}

TEST_CASE("LEAP over-current: with overcurrent_s, a finger held at its current cap goes to the safe state in that time",
          "[deploy][dynamixel]") {
  const dt::Experiment e = leap_experiment();
  dt::Robot robot = leap_stand_in(e, {{"overcurrent_s", "0.3"}, {"timeout_ms", "100"}});
  robot.configure();
  robot.activate();
  robot.stand_in_follow(false);  // the simulated motors stay where the host puts them
  std::vector<double> q(16, 0.0);
  // A small position error: about 30 mA, far below the 315 mA threshold (0.9 of 350): no trip.
  q[3] = 0.01;
  REQUIRE(robot.write(q.data()));
  read_ok_for(robot, std::chrono::milliseconds(450));
  // Finger 3 blocked 0.5 rad short of its goal: the P term asks for far more than the cap, the
  // motor sits at 350 mA.
  q[3] = 0.5;
  REQUIRE(robot.write(q.data()));
  const double after_s = seconds_until_a_read_fails(robot, std::chrono::seconds(2));
  CHECK(after_s >= 0.3);
  CHECK(after_s < 0.3 + 0.25);  // a few reads late at most, on a busy machine
  CHECK(robot.state() == dt::RobotState::fault);
  CHECK_THAT(robot.fault(), Contains("motor 3 has drawn 350 mA") && Contains("overcurrent_ma 315") && Contains("a stalled finger"));
  // The safe state holds where the finger is, so the motor stops pushing.
  CHECK(goals(robot)[3] == Approx(0.0).margin(kTick));
}

TEST_CASE("LEAP temperature: a finger held at its current cap keeps its grip, a hot motor sends the hand to its safe state",
          "[deploy][dynamixel]") {
  const dt::Experiment e = leap_experiment();
  {  // a hot motor gets no torque
    dt::Robot hot = leap_stand_in(e);
    hot.stand_in_inject("heat:2:75");
    CHECK_THROWS_WITH(hot.configure(), Contains("motor 2 is at 75 C, at or above max_temperature_c 70: let it cool before torque"));
    CHECK(hot.state() == dt::RobotState::fault);
  }
  dt::Robot robot = leap_stand_in(e, {{"temperature_every_s", "0.05"}, {"timeout_ms", "100"}});
  robot.configure();
  CHECK_THAT(robot.report(), Contains("motor temperatures 25-25 C (they shut down at 80 C; the loop stops at 70 C)"));
  robot.activate();
  robot.stand_in_follow(false);  // the simulated motors stay where the host puts them
  // Finger 3 squeezes 0.5 rad short of its goal, at its 350 mA cap, as a pinch holds: no time limit
  // by default, so the grip stays.
  std::vector<double> q(16, 0.0);
  q[3] = 0.5;
  REQUIRE(robot.write(q.data()));
  read_ok_for(robot, std::chrono::milliseconds(500));
  // Motor 5 overheats: within a temperature read or two the loop holds the hand where it is.
  robot.stand_in_inject("heat:5:72");
  seconds_until_a_read_fails(robot, std::chrono::seconds(1));
  CHECK(robot.state() == dt::RobotState::fault);
  CHECK_THAT(robot.fault(), Contains("motor 5 is at 72 C, at or above max_temperature_c 70: a hot motor"));
  CHECK(goals(robot)[3] == Approx(0.0).margin(kTick));  // held where finger 3 is, no longer squeezing
  CHECK_THROWS_WITH(leap_stand_in(e, {{"max_temperature_c", "120"}}), Contains("option max_temperature_c: expected a number in [0, 100]"));
}

TEST_CASE("simulated perception: latency, noise, dropouts, outliers and blackout as configured", "[deploy][perception]") {
  const auto plugin = dt::test::host().get("dextrack.perception.simulated", DT_KIND_PERCEPTION);
  const auto run = [&](const std::map<std::string, std::string>& options, int cycles,
                       const std::function<void(double now, const double* truth, const dt_pose_estimate&)>& check) {
    dt::Perception p(plugin, options, 7);
    REQUIRE(p.needs_truth());
    for (int k = 0; k < cycles; ++k) {
      const double now = k / 60.0;
      const double truth[7] = {now, 0, 0.1, 1, 0, 0, 0};  // moves 1 m/s along x
      p.feed_truth(now, truth);
      check(now, truth, p.poll(now));
    }
  };
  int valid = 0;
  run({{"latency", "0.05"}}, 60, [&](double now, const double*, const dt_pose_estimate& e) {
    if (!e.valid) return;
    ++valid;
    CHECK(e.stamp_s == Approx(std::floor((now - 0.05) * 60 + 1e-6) / 60).margin(1e-9));  // 3 cycles old
    CHECK(e.pose[0] == Approx(e.stamp_s).margin(1e-12));
  });
  CHECK(valid == 57);  // nothing in the first 3 cycles
  double sum = 0, sum2 = 0;
  int n = 0, outliers = 0;
  run({{"position_noise", "0.01"}, {"outliers", "0.1"}, {"outlier_distance", "0.2"}}, 3000,
      [&](double, const double* truth, const dt_pose_estimate& e) {
        REQUIRE(e.valid);
        const double dy = e.pose[1] - truth[1];
        if (std::abs(e.pose[0] - truth[0]) > 0.1 || std::abs(dy) > 0.1 || std::abs(e.pose[2] - truth[2]) > 0.1) {
          ++outliers;
          return;
        }
        sum += dy, sum2 += dy * dy, ++n;
      });
  CHECK(std::sqrt(sum2 / n) == Approx(0.01).epsilon(0.1));
  CHECK(outliers == Approx(300).margin(60));
  int dropped = 0;
  run({{"dropout", "0.3"}}, 3000, [&](double, const double*, const dt_pose_estimate& e) { dropped += !e.valid; });
  CHECK(dropped == Approx(900).margin(100));
  run({{"blackout_after", "0.5"}}, 60, [&](double now, const double*, const dt_pose_estimate& e) {
    CHECK(e.valid == (now < 0.5));
  });
  CHECK_THROWS_WITH(dt::Perception(plugin, {{"noise", "1"}}, 1), Contains("unknown option 'noise'"));
  CHECK_THROWS_WITH(dt::Perception(plugin, {{"dropout", "2"}}, 1), Contains("option dropout: expected a number in [0"));
}

TEST_CASE("UDP pose stream: datagrams in the documented format, the newest wins, malformed and stale are dropped",
          "[deploy][perception]") {
  // A free port: bind to 0, read it back, close, hand it to the plugin.
  int probe = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(probe, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0);
  socklen_t len = sizeof(a);
  ::getsockname(probe, reinterpret_cast<sockaddr*>(&a), &len);
  const int port_number = ntohs(a.sin_port);
  ::close(probe);
  dt::Perception p(dt::test::host().get("dextrack.perception.udp", DT_KIND_PERCEPTION),
                   {{"port", std::to_string(port_number)}}, 1);
  CHECK_FALSE(p.needs_truth());
  int sender = ::socket(AF_INET, SOCK_DGRAM, 0);
  const auto send = [&](std::uint64_t sequence, double x, double age, std::uint16_t flags = 1, std::size_t size = 88,
                        const char* magic = "DTPO") {
    unsigned char d[96] = {};
    std::memcpy(d, magic, 4);
    const std::uint16_t version = 1;
    std::memcpy(d + 4, &version, 2);
    std::memcpy(d + 6, &flags, 2);
    std::memcpy(d + 8, &sequence, 8);
    const double values[9] = {age, x, 0.2, 0.3, 0, 0, 0, 2, 0.9};  // quaternion (0,0,0,2): normalised
    std::memcpy(d + 16, values, sizeof(values));
    REQUIRE(::sendto(sender, d, size, 0, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == static_cast<ssize_t>(size));
  };
  CHECK_FALSE(p.poll(0.0).valid);
  send(1, 0.10, 0.03);
  send(2, 0.11, 0.03);
  send(9, 0.5, 0.0, 1, 80);            // too short
  send(9, 0.5, 0.0, 1, 88, "XXXX");    // wrong magic
  usleep(20000);
  dt_pose_estimate e = p.poll(1.0);
  REQUIRE(e.valid);
  CHECK(e.sequence == 2);
  CHECK(e.pose[0] == 0.11);
  CHECK(e.stamp_s == Approx(0.97));
  CHECK(e.pose[3] == 0.0);
  CHECK(e.pose[6] == 1.0);
  CHECK(e.confidence == 0.9);
  send(1, 0.3, 0.0);  // older than what was seen: ignored
  send(3, 0.4, 0.0, 0);  // the estimator lost the object
  usleep(20000);
  e = p.poll(1.1);
  CHECK(e.sequence == 3);
  CHECK_FALSE(e.valid);
  ::close(sender);
  // tools/send_poses.py speaks the same format.
  const std::string command = "/usr/bin/python3 " DEXTRACK_SOURCE_DIR "/tools/send_poses.py --port " +
                              std::to_string(port_number) + " --pose 0.1,0.2,0.3,0,0,0,1 --rate 0 --first-sequence 10"
                              " --age 0.05 > /dev/null";
  REQUIRE(std::system(command.c_str()) == 0);
  usleep(20000);
  e = p.poll(2.0);
  REQUIRE(e.valid);
  CHECK(e.sequence == 10);
  CHECK(e.pose[2] == 0.3);
  CHECK(e.pose[6] == 1.0);
  CHECK(e.stamp_s == Approx(1.95));

  // Velocities by finite differences between successive valid estimates.
  dt::ObjectTracker tracker;
  const double start[7] = {0, 0, 0, 1, 0, 0, 0};
  tracker.reset(start, 0.0);
  dt_pose_estimate m{};
  m.valid = 1;
  m.sequence = 1;
  m.stamp_s = 0.1;
  const double half = std::sqrt(0.5);
  const double moved[7] = {0.02, 0, 0, half, 0, 0, half};  // 2 cm and 90 degrees about z in 0.1 s
  std::copy(moved, moved + 7, m.pose);
  REQUIRE(tracker.update(m));
  CHECK(tracker.velocity()[0] == Approx(0.2));
  CHECK(tracker.velocity()[5] == Approx(M_PI / 2 / 0.1));
  CHECK_FALSE(tracker.update(m));  // a repeat
  m.sequence = 2;
  m.stamp_s = 0.05;
  CHECK_FALSE(tracker.update(m));  // newer in sequence, older in time: stale
  CHECK(tracker.age(0.35) == Approx(0.25));
}

TEST_CASE("deploy dry run: bus commands stay within joint and rate limits, even for a wild controller",
          "[deploy]") {
  const dt::Experiment e = leap_experiment("target: command, finger_max_velocity: 3.0");
  const auto& refs = leap_references();
  WildController wild;
  dt::DeployOptions o;
  o.dry_run = true;
  o.show_progress = false;
  std::vector<std::vector<double>> sent;  // the goals on the wire before each cycle of the sequence
  o.before_cycle = [&](std::size_t, dt::Robot& robot) { sent.push_back(goals(robot)); };
  const dt::DeployResult r =
      dt::deploy(e, refs, dt::select_deploy_sequences(refs, e.config.deploy, e.config.eval, e.config.source), wild, dt::test::host(), temp("deploy_wild"), o);
  REQUIRE(r.sequences.size() == 1);
  const dt::DeployedSequence& s = r.sequences[0];
  CHECK(s.stopped.empty());
  CHECK(r.robot_fault.empty());
  // To its last frame, or (as eval) until the thrown-about object fell off the table.
  CHECK((s.cycles == refs.sequences[0].frames() - 1 || s.metrics.outcome == dt::Outcome::fell));
  REQUIRE(sent.size() > 20);
  const auto lower = e.scene.dof_lower(), upper = e.scene.dof_upper();
  const double step = 3.0 / 60.0;
  double max_step = 0;
  for (std::size_t k = 0; k < sent.size(); ++k)
    for (std::size_t j = 0; j < 16; ++j) {
      const double q = sent[k][j];
      REQUIRE(q >= lower[6 + j] - kTick);
      REQUIRE(q <= upper[6 + j] + kTick);
      if (k > 0) {
        const double dq = std::abs(q - sent[k - 1][j]);
        max_step = std::max(max_step, dq);
        REQUIRE(dq <= step + 2 * kTick);
      }
    }
  CHECK(max_step > 0.5 * step);  // the controller did push against the limit
  CHECK(s.max_command_excess <= 0.0);
}

TEST_CASE("deploy dry run: a bus fault mid-sequence stops commanding within the cycle and is reported", "[deploy]") {
  const dt::Experiment e = leap_experiment();
  const auto& refs = leap_references();
  dt::ReplayController replay;
  for (const std::string fault : {"silent", "corrupt"}) {
    dt::DeployOptions o;
    o.dry_run = true;
    o.show_progress = false;
    std::size_t writes_at_fault = 0;
    o.before_cycle = [&](std::size_t cycle, dt::Robot& robot) {
      if (cycle == 20) {
        robot.stand_in_inject(fault);
        writes_at_fault = robot.writes();
      }
    };
    const dt::DeployResult r =
        dt::deploy(e, refs, dt::select_deploy_sequences(refs, e.config.deploy, e.config.eval, e.config.source), replay, dt::test::host(), temp("deploy_fault"), o);
    REQUIRE(r.sequences.size() == 1);
    CHECK(r.sequences[0].fault_cycle == 20);
    CHECK_THAT(r.sequences[0].stopped, Contains("safe state"));
    CHECK_THAT(r.robot_fault, Contains(fault == "silent" ? "no answer" : "CRC mismatch"));
    CHECK(r.sequences[0].writes == writes_at_fault);  // the cycle's read failed: nothing more was commanded
  }
  // A controller that produces NaN: the safe state too, before anything non-finite is sent.
  WildController nan_from_10(10);
  dt::DeployOptions o;
  o.dry_run = true;
  o.show_progress = false;
  const dt::DeployResult r = dt::deploy(e, refs, dt::select_deploy_sequences(refs, e.config.deploy, e.config.eval, e.config.source), nan_from_10,
                                        dt::test::host(), temp("deploy_nan"), o);
  CHECK(r.sequences[0].fault_cycle == 10);
  CHECK_THAT(r.robot_fault, Contains("the controller"));
}

TEST_CASE("deploy dry run: a cycle longer than the watchdog sends the robot to its safe state", "[deploy]") {
  const dt::Experiment e = leap_experiment("watchdog_s: 0.1");
  const auto& refs = leap_references();
  // A controller that stalls once for 0.3 s, as a hung estimator or learner would.
  class Stalling : public dt::ReplayController {
   public:
    void act(const double* o, std::size_t w, std::size_t n, double* a, std::size_t d) override {
      if (++calls_ == 15) usleep(300000);
      dt::ReplayController::act(o, w, n, a, d);
    }
    int calls_ = 0;
  } stalling;
  dt::DeployOptions o;
  o.dry_run = true;
  o.show_progress = false;
  const dt::DeployResult r =
      dt::deploy(e, refs, dt::select_deploy_sequences(refs, e.config.deploy, e.config.eval, e.config.source), stalling, dt::test::host(), temp("deploy_dog"), o);
  CHECK(r.sequences.at(0).fault_cycle == 14);
  CHECK_THAT(r.robot_fault, Contains("watchdog: a cycle took"));
  CHECK(r.sequences.at(0).cycles == 15);  // no cycle after the one that overran
}

TEST_CASE("deploy dry run: losing perception holds the hand, then gives the sequence up", "[deploy]") {
  const dt::Experiment e = leap_experiment("hold_after_s: 0.1, abort_after_s: 0.4");
  const auto& refs = leap_references();
  dt::ReplayController replay;
  dt::DeployOptions o;
  o.dry_run = true;
  o.show_progress = false;
  o.perception_options = {{"blackout_after", "0.5"}};  // seconds of the loop's clock, approach included
  const dt::DeployResult r =
      dt::deploy(e, refs, dt::select_deploy_sequences(refs, e.config.deploy, e.config.eval, e.config.source), replay, dt::test::host(), temp("deploy_lost"), o);
  const dt::DeployedSequence& s = r.sequences.at(0);
  CHECK_THAT(s.stopped, Contains("no object pose for"));
  CHECK(r.robot_fault.empty());  // holding is not a fault
  CHECK(s.held_cycles >= 17);     // 0.1 s .. 0.4 s of lost perception at 60 Hz
  CHECK(s.held_cycles <= 19);
  // The log: while held, the command does not change.
  const auto rows = read_csv(s.csv);
  REQUIRE(rows.size() == s.cycles);
  std::size_t held = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k][3] != 1.0) continue;
    ++held;
    for (std::size_t d = 0; d < 22; ++d) REQUIRE(rows[k][13 + d] == rows[k - 1][13 + d]);
  }
  CHECK(held == s.held_cycles);
}

TEST_CASE("deploy dry run: clean perception reproduces eval, the log replays to the same score, wrist config",
          "[deploy]") {
  const dt::Experiment e = leap_experiment("target: command, finger_max_velocity: 100, wrist_max_speed: 100, wrist_max_angular_speed: 100");
  const auto& refs = leap_references();
  dt::ReplayController replay;
  dt::DeployOptions o;
  o.dry_run = true;
  o.show_progress = false;
  const auto sequences = dt::select_deploy_sequences(refs, e.config.deploy, e.config.eval, e.config.source);
  const dt::DeployResult r = dt::deploy(e, refs, sequences, replay, dt::test::host(), temp("deploy_clean"), o);
  const dt::EvalResult ev = dt::evaluate(e, refs, sequences, replay, false, false);
  const dt::DeployedSequence& s = r.sequences.at(0);
  CHECK(s.stopped.empty());
  CHECK(s.replayed.translation_error == s.metrics.translation_error);  // the log is complete
  CHECK(s.replayed.finger_error == s.metrics.finger_error);
  // The same PD targets as eval up to the motors' resolution (0.088 degrees a tick), which is all
  // that differs here; contact makes that visible in the object, not in the hand.
  CHECK(s.metrics.translation_error == Approx(ev.sequences[0].translation_error).margin(0.04));
  CHECK(s.metrics.finger_error == Approx(ev.sequences[0].finger_error).margin(0.01));
  CHECK(s.metrics.wrist_error == Approx(ev.sequences[0].wrist_error).margin(0.002));
  // A fixed wrist drops the wrist targets (the log's wrist commands never move); an 'arm' wrist
  // without an arm is refused naming the key.
  const dt::Experiment fixed = leap_experiment("wrist: fixed");
  const dt::DeployResult f = dt::deploy(fixed, refs, sequences, replay, dt::test::host(), temp("deploy_fixed"), o);
  const auto rows = read_csv(f.sequences.at(0).csv);
  for (const auto& row : rows)
    for (std::size_t d = 0; d < 6; ++d) REQUIRE(row[13 + d] == rows[0][13 + d]);
  const dt::Experiment no_arm = leap_experiment("", false);
  CHECK_THROWS_WITH(dt::deploy(no_arm, refs, sequences, replay, dt::test::host(), temp("deploy_noarm"), o),
                    Contains("deploy.wrist") && Contains("has no wrist DoF"));
  // Outside a dry run the simulated perception (it needs the truth) is refused.
  dt::DeployOptions real;
  real.show_progress = false;
  CHECK_THROWS_WITH(dt::deploy(e, refs, sequences, replay, dt::test::host(), temp("deploy_real"), real),
                    Contains("only a dry run has"));
}
