// The conformance suites of the hand, robot, perception, encoder and generator kinds: written
// against the host's adapters (the vtables), run once per plugin of the kind (CTest
// conformance/<kind>/<plugin>, the plugin in DEXTRACK_TEST_PLUGIN, the kind as the Catch tag).
// A plugin of its kind must pass every case of its tag; physics and learners have suites of their
// own (physics_conformance.cpp, learner_conformance.cpp).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "core/adapters/encoder.hpp"
#include "core/adapters/generator.hpp"
#include "core/adapters/hand.hpp"
#include "core/adapters/perception.hpp"
#include "core/adapters/robot.hpp"
#include "core/common/error.hpp"
#include "test_support.hpp"

using Catch::Contains;

namespace {

std::shared_ptr<const dt::Plugin> plugin_under_test(dt_plugin_kind kind) {
  const char* name = std::getenv("DEXTRACK_TEST_PLUGIN");
  REQUIRE(name != nullptr);
  return dt::test::host().get(name, kind);
}

bool urdf_names(const std::string& urdf, const std::string& element, const std::string& name) {
  return urdf.find("<" + element + " name=\"" + name + "\"") != std::string::npos;
}

// Any hand of the build tree, for the robot kind's spec (a robot plugin checks the motor ids).
dt::HandDescription hand_for(const dt::Plugin& robot) {
  const bool wants_motors = robot.has(DT_ROBOT_CAP_STAND_IN);
  for (const auto& p : dt::test::host().plugins())
    if (p->kind == DT_KIND_HAND) {
      dt::HandDescription h = dt::describe_hand(p);
      if (!wants_motors || !h.motor_ids.empty()) return h;
    }
  FAIL("no hand plugin with motor ids in the build tree");
  return {};
}

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return !v.empty();
}

}  // namespace

TEST_CASE("hand: the description is complete and consistent with its own URDF", "[hand]") {
  const dt::HandDescription h = dt::describe_hand(plugin_under_test(DT_KIND_HAND));
  REQUIRE_FALSE(h.urdf_xml.empty());
  REQUIRE_FALSE(h.finger_joints.empty());
  CHECK(std::set<std::string>(h.finger_joints.begin(), h.finger_joints.end()).size() == h.finger_joints.size());
  for (const std::string& j : h.finger_joints) CHECK(urdf_names(h.urdf_xml, "joint", j));
  CHECK(urdf_names(h.urdf_xml, "link", h.palm_link));
  REQUIRE(h.finger_gains.size() == h.finger_joints.size());
  for (const dt::JointGains& g : h.finger_gains) {
    CHECK(g.kp > 0);
    CHECK(g.kd >= 0);
    CHECK(g.effort_limit > 0);
  }
  for (const dt::JointGains& g : {h.wrist_translation, h.wrist_rotation}) CHECK(g.kp > 0);
  CHECK(h.wrist_translation_range[0] < h.wrist_translation_range[1]);
  CHECK(h.wrist_rotation_range[0] < h.wrist_rotation_range[1]);
  REQUIRE_FALSE(h.fingertips.empty());
  for (const dt::LinkPoint& t : h.fingertips) CHECK(urdf_names(h.urdf_xml, "link", t.link));
  CHECK(urdf_names(h.urdf_xml, "link", h.palm_center.link));
  for (const dt::ManoPoint& m : h.mano) {
    CHECK(m.keypoint >= 0);
    CHECK(m.keypoint < 21);
    CHECK(urdf_names(h.urdf_xml, "link", m.link));
    CHECK(m.weight > 0);
  }
  for (const auto& [a, b] : h.contact_excludes) {
    CHECK(urdf_names(h.urdf_xml, "link", a));
    CHECK(urdf_names(h.urdf_xml, "link", b));
  }
  for (const Eigen::Vector3d& axis : {h.palm_normal, h.finger_axis})
    CHECK((axis.norm() == 0.0 || std::abs(axis.norm() - 1.0) < 1e-6));
  if (!h.motor_ids.empty()) {
    CHECK(h.motor_ids.size() == h.finger_joints.size());
    CHECK(std::set<int>(h.motor_ids.begin(), h.motor_ids.end()).size() == h.motor_ids.size());
  }
  CHECK(h.dof_count() == 6 + h.finger_joints.size());
}

TEST_CASE("robot: the lifecycle is enforced, reads follow what was written, options are refused by name", "[robot]") {
  const auto plugin = plugin_under_test(DT_KIND_ROBOT);
  const dt::HandDescription hand = hand_for(*plugin);
  const bool stand_in = plugin->has(DT_ROBOT_CAP_STAND_IN);
  dt::Robot robot(plugin, hand, {}, stand_in);
  CHECK((robot.wrist_dof() == 0 || robot.wrist_dof() == 6));
  CHECK((robot.joint_count() == 0 || robot.joint_count() == hand.finger_joints.size()));
  REQUIRE(robot.size() > 0);
  std::vector<double> q(robot.size(), 0.0), read(robot.size());
  CHECK_FALSE(robot.read(read.data()));
  CHECK_THROWS_WITH(robot.write(q.data()), Contains("only sent to an active robot"));
  robot.configure();
  REQUIRE(robot.read(read.data()));
  robot.activate();
  if (stand_in) robot.stand_in_follow(true);  // ideal actuators: a read returns the goal
  for (std::size_t i = 0; i < q.size(); ++i) q[i] = 0.05 * static_cast<double>(i % 5);
  REQUIRE(robot.write(q.data()));
  REQUIRE(robot.read(read.data()));
  for (std::size_t i = 0; i < q.size(); ++i) CHECK(read[i] == Approx(q[i]).margin(2e-3));  // a motor tick
  robot.safe_stop("conformance: safe stop");
  CHECK(robot.state() == dt::RobotState::fault);
  CHECK_THROWS(robot.write(q.data()));
  CHECK_THROWS_WITH(dt::Robot(plugin, hand, {{"no_such_option", "1"}}, stand_in), Contains("no_such_option"));
}

TEST_CASE("perception: a source answers polls, and a simulated one reports the truth it is fed", "[perception]") {
  const auto plugin = plugin_under_test(DT_KIND_PERCEPTION);
  std::map<std::string, std::string> options;
  if (plugin->name == "dextrack.perception.udp") options["port"] = "47311";
  dt::Perception p(plugin, options, 1);
  const dt_pose_estimate nothing = p.poll(0.0);
  if (!p.needs_truth()) CHECK_FALSE(nothing.valid);  // nothing was sent
  if (p.needs_truth()) {
    const double pose[7] = {0.1, -0.2, 0.3, 1, 0, 0, 0};
    dt_pose_estimate e{};
    for (int k = 0; k <= 60; ++k) {
      p.feed_truth(k / 60.0, pose);
      const dt_pose_estimate now = p.poll(k / 60.0);
      if (now.valid) e = now;
    }
    REQUIRE(e.valid);
    for (int i = 0; i < 3; ++i) CHECK(e.pose[i] == Approx(pose[i]).margin(0.05));
    CHECK(std::abs(std::sqrt(e.pose[3] * e.pose[3] + e.pose[4] * e.pose[4] + e.pose[5] * e.pose[5] + e.pose[6] * e.pose[6]) - 1) < 1e-6);
    CHECK(e.stamp_s <= 1.0 + 1e-9);
  }
  CHECK_THROWS_WITH(dt::Perception(plugin, {{"no_such_option", "1"}}, 1), Contains("no_such_option"));
}

TEST_CASE("encoder: training lowers nothing to NaN, encoding is deterministic, state round-trips", "[encoder]") {
  const auto plugin = plugin_under_test(DT_KIND_ENCODER);
  const std::size_t points = 32, latent = 8;
  std::vector<double> clouds(2 * points * 3);
  for (std::size_t i = 0; i < 2 * points; ++i) {  // a small sphere and a flat box
    const double a = 2.399963 * static_cast<double>(i), z = 1.0 - 2.0 * static_cast<double>(i % points) / (points - 1);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    const bool sphere = i < points;
    clouds[3 * i] = 0.03 * (sphere ? r * std::cos(a) : std::cos(a));
    clouds[3 * i + 1] = 0.03 * (sphere ? r * std::sin(a) : std::sin(a));
    clouds[3 * i + 2] = 0.03 * (sphere ? z : 0.1 * z);
  }
  dt::Encoder enc(plugin, points, latent, 3, {});
  CHECK(std::isfinite(enc.train(clouds, 5)));
  const std::vector<double> z1 = enc.encode(clouds);
  REQUIRE(z1.size() == 2 * latent);
  CHECK(all_finite(z1));
  CHECK(enc.encode(clouds) == z1);
  dt::Encoder copy(plugin, points, latent, 99, {});
  copy.load(enc.save());
  CHECK(copy.encode(clouds) == z1);
  CHECK_THROWS(copy.load("not an encoder's state"));
  CHECK_THROWS_WITH(dt::Encoder(plugin, points, latent, 1, {{"no_such_option", "1"}}), Contains("no_such_option"));
}

TEST_CASE("generator: trains, samples finite vectors of its size, and its state round-trips", "[generator]") {
  const auto plugin = plugin_under_test(DT_KIND_GENERATOR);
  const std::size_t dim = 4;
  std::vector<double> examples, conditions;
  for (int i = 0; i < 16; ++i)
    for (std::size_t d = 0; d < dim; ++d) {
      examples.push_back(0.1 * i + static_cast<double>(d));
      conditions.push_back(-0.1 * i);
    }
  dt::Generator g(plugin, dim, dim, 5, {});
  CHECK(std::isfinite(g.train(examples, {}, 5)));
  CHECK(std::isfinite(g.train(examples, conditions, 5)));
  const std::vector<double> unconditional = g.sample({}, 3);
  CHECK(unconditional.size() == 3 * dim);
  CHECK(all_finite(unconditional));
  const std::vector<double> given(conditions.begin(), conditions.begin() + 2 * static_cast<long>(dim));
  const std::vector<double> conditional = g.sample(given, 2);
  CHECK(conditional.size() == 2 * dim);
  CHECK(all_finite(conditional));
  // A saved state loaded into two fresh generators of one seed samples the same; a generator
  // that is not loaded (the same seed) samples differently: the state carries the weights.
  const std::string state = g.save();
  dt::Generator copy(plugin, dim, dim, 6, {}), twin(plugin, dim, dim, 6, {}), fresh(plugin, dim, dim, 6, {});
  copy.load(state);
  twin.load(state);
  const std::vector<double> from_copy = copy.sample(given, 2);
  CHECK(from_copy == twin.sample(given, 2));
  CHECK(from_copy != fresh.sample(given, 2));
  CHECK(copy.save().size() == state.size());
  CHECK_THROWS(copy.load("not a generator's state"));
  CHECK_THROWS_WITH(dt::Generator(plugin, dim, dim, 1, {{"no_such_option", "1"}}), Contains("no_such_option"));
}
