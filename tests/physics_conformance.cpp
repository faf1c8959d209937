// The physics conformance suite. Written against the physics vtable (through core's adapters),
// never against an engine: the same file runs for every physics plugin, named by the environment
// variable DEXTRACK_TEST_PHYSICS. A capability the engine does not declare skips exactly the
// checks that need it, with a visible warning. Any engine warning fails the test.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "core/adapters/physics.hpp"
#include "core/common/error.hpp"
#include "core/scene/scene.hpp"
#include "test_support.hpp"

namespace {

constexpr double kG = 9.81;
constexpr double kDt = 1.0 / 120.0;

std::shared_ptr<const dt::Plugin> engine() {
  const char* name = std::getenv("DEXTRACK_TEST_PHYSICS");
  return dt::test::host().get(name ? name : "dextrack.physics.mujoco", DT_KIND_PHYSICS);
}

bool has(uint64_t capability, const char* what) {
  if (engine()->has(capability)) return true;
  WARN("skipped for " << engine()->name << ": " << what << " needs capability "
                      << dt::capability_names(DT_KIND_PHYSICS, capability));
  return false;
}

// A one-DoF "hand": an arm of mass 1 kg whose centre of mass is 0.1 m along x from a joint.
dt::Body arm(int joint_type, const Eigen::Vector3d& axis, double lower, double upper, double kp, double kd) {
  dt::Body b;
  b.name = "arm";
  b.role = DT_BODY_HAND;
  b.pose.position = Eigen::Vector3d(0, 0, 1.0);
  b.joint.type = joint_type;
  b.joint.dof_index = 0;
  b.joint.axis = axis;
  b.joint.lower = lower;
  b.joint.upper = upper;
  b.joint.kp = kp;
  b.joint.kd = kd;
  b.joint.effort_limit = 1000;
  b.joint.armature = 0.01;
  b.mass = 1.0;
  b.com = Eigen::Vector3d(0.1, 0, 0);
  b.inertia = 1e-3 * Eigen::Matrix3d::Identity();
  dt::Geom g;
  g.type = DT_GEOM_SPHERE;
  g.size = Eigen::Vector3d(0.02, 0, 0);
  g.pose.position = Eigen::Vector3d(0.1, 0, 0);
  b.geoms.push_back(g);
  return b;
}

dt::Body box(const Eigen::Vector3d& position, double half) {
  dt::Body b;
  b.name = "box";
  b.role = DT_BODY_OBJECT;
  b.joint.type = DT_JOINT_FREE;
  b.pose.position = position;
  b.mass = 0.2;
  b.inertia = (b.mass * 2 * half * half / 3) * Eigen::Matrix3d::Identity();
  dt::Geom g;
  g.type = DT_GEOM_BOX;
  g.collision_group = DT_COLLISION_OBJECT;
  g.size = Eigen::Vector3d::Constant(half);
  b.geoms.push_back(g);
  return b;
}

dt::Body table() {
  dt::Body b;
  b.name = "table";
  b.role = DT_BODY_STATIC;
  b.pose.position = Eigen::Vector3d(0, 0, -0.025);
  dt::Geom g;
  g.type = DT_GEOM_BOX;
  g.collision_group = DT_COLLISION_TABLE;
  g.size = Eigen::Vector3d(0.5, 0.5, 0.025);
  b.geoms.push_back(g);
  return b;
}

dt::Scene scene_of(std::vector<dt::Body> bodies, bool hand_gravity = false) {
  dt::Scene s;
  s.timestep_s = kDt;
  s.substeps = 2;
  s.hand_gravity = hand_gravity;
  s.bodies = std::move(bodies);
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    if (s.bodies[i].joint.dof_index >= 0) s.hand_dofs.push_back(static_cast<int>(i));
    if (s.bodies[i].role == DT_BODY_OBJECT) s.object_body = static_cast<int>(i);
  }
  s.hand_initial_qpos.assign(s.hand_dofs.size(), 0.0);
  return s;
}

// Runs n physics steps under one fixed target.
void run(dt::World& w, double target, int steps) {
  w.set_targets(&target, 1);
  w.step(static_cast<unsigned>(steps));
}

double joint_position(dt::World& w, const dt::PhysicsModel& m) {
  dt::WorldState s(m.dof_count(), m.body_count());
  w.read(s, false);
  return s.hand_qpos[0];
}

// A deterministic target sequence that keeps the arm and the box moving and in contact.
void wiggle(dt::World& w, int from, int to, double amplitude) {
  for (int k = from; k < to; ++k) {
    const double target = amplitude * std::sin(0.2 * k);
    w.set_targets(&target, 1);
    w.step(2);
  }
}

dt::Scene contact_scene() {
  // The arm (a prismatic z joint carrying a sphere) presses down on a box lying on the table.
  dt::Body pusher = arm(DT_JOINT_PRISMATIC, Eigen::Vector3d::UnitZ(), -0.5, 0.5, 200, 20);
  pusher.pose.position = Eigen::Vector3d(-0.1, 0, 0.09);  // sphere centre over the box centre
  pusher.geoms[0].collision_group = DT_COLLISION_HAND;
  return scene_of({pusher, box(Eigen::Vector3d(0, 0, 0.03), 0.03), table()});
}

std::vector<double> full_state(dt::World& w, const dt::PhysicsModel& m) {
  dt::WorldState s(m.dof_count(), m.body_count());
  w.read(s, false);
  std::vector<double> out = s.hand_qpos;
  out.insert(out.end(), s.hand_qvel.begin(), s.hand_qvel.end());
  out.insert(out.end(), s.object_pose, s.object_pose + 7);
  out.insert(out.end(), s.object_velocity, s.object_velocity + 6);
  out.insert(out.end(), s.body_poses.begin(), s.body_poses.end());
  return out;
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("a free-falling box follows the analytic trajectory", "[conformance]") {
  dt::test::WarningCounter warnings;
  const dt::Scene scene = scene_of({arm(DT_JOINT_REVOLUTE, Eigen::Vector3d::UnitY(), -1, 1, 10, 1),
                                    box(Eigen::Vector3d(0.5, 0.2, 2.0), 0.03)});
  auto model = dt::PhysicsModel::compile(engine(), scene);
  auto world = model->create_world();
  const int steps = 60;
  run(*world, 0.0, steps);
  dt::WorldState s(model->dof_count(), model->body_count());
  world->read(s);
  const double t = steps * kDt;
  CHECK(s.time_s == Approx(t));
  CHECK(s.object_velocity[2] == Approx(-kG * t).epsilon(1e-6));
  // First-order integrators lag the parabola by at most g dt t / 2 (semi-implicit Euler).
  CHECK(std::abs(s.object_pose[2] - (2.0 - 0.5 * kG * t * t)) <= kG * kDt * t);
  CHECK(s.object_pose[0] == Approx(0.5));
  CHECK(s.object_pose[1] == Approx(0.2));
  CHECK(s.object_pose[3] == Approx(1.0));
  CHECK(warnings.count() == 0);
}

TEST_CASE("a PD-driven joint settles at its target", "[conformance]") {
  dt::test::WarningCounter warnings;
  const dt::Scene scene = scene_of({arm(DT_JOINT_REVOLUTE, Eigen::Vector3d::UnitY(), -1, 1, 10, 1)});
  auto model = dt::PhysicsModel::compile(engine(), scene);
  auto world = model->create_world();
  run(*world, 0.5, 480);
  CHECK(joint_position(*world, *model) == Approx(0.5).margin(1e-4));
  CHECK(warnings.count() == 0);
}

TEST_CASE("a PD joint under gravity deflects by torque / stiffness", "[conformance]") {
  dt::test::WarningCounter warnings;
  const double kp = 10.0;
  const dt::Scene scene = scene_of({arm(DT_JOINT_REVOLUTE, Eigen::Vector3d::UnitY(), -1, 1, kp, 1)}, true);
  auto model = dt::PhysicsModel::compile(engine(), scene);
  auto world = model->create_world();
  run(*world, 0.0, 720);
  // Equilibrium of kp (0 - q) + m g l cos(q) = 0 for m = 1 kg, l = 0.1 m (fixed-point iteration).
  double expected = 0.0;
  for (int i = 0; i < 50; ++i) expected = 1.0 * kG * 0.1 * std::cos(expected) / kp;
  CHECK(joint_position(*world, *model) == Approx(expected).epsilon(0.01));
  CHECK(warnings.count() == 0);
}

TEST_CASE("joint limits hold against gravity", "[conformance]") {
  dt::test::WarningCounter warnings;
  // Unactuated (kp = kd = 0): gravity swings the arm until the upper limit stops it.
  const dt::Scene scene = scene_of({arm(DT_JOINT_REVOLUTE, Eigen::Vector3d::UnitY(), -0.3, 0.3, 0, 0)}, true);
  auto model = dt::PhysicsModel::compile(engine(), scene);
  auto world = model->create_world();
  run(*world, 0.0, 240);
  const double q = joint_position(*world, *model);
  CHECK(q <= 0.3 + 0.01);
  CHECK(q >= 0.3 - 0.02);
  CHECK(warnings.count() == 0);
}

TEST_CASE("hand-object contacts are reported with the normal from hand to object", "[conformance]") {
  if (!has(DT_PHYSICS_CAP_CONTACTS, "contact reporting")) return;
  dt::test::WarningCounter warnings;
  const dt::Scene scene = contact_scene();
  auto model = dt::PhysicsModel::compile(engine(), scene);
  auto world = model->create_world();
  run(*world, -0.02, 120);  // aim 1 cm into the box
  dt::WorldState s(model->dof_count(), model->body_count());
  world->read(s);
  REQUIRE(s.contact_count >= 1);
  const dt_contact& c = s.contacts[0];
  CHECK(c.hand_body == 0);
  CHECK(c.other_body == 1);
  CHECK(c.normal[2] < -0.9);
  CHECK(c.normal_force > 0.0);
  CHECK(s.object_pose[2] == Approx(0.03).margin(0.005));  // the table holds the box up
  CHECK(warnings.count() == 0);
}

TEST_CASE("save, step, restore, step reproduces the state", "[conformance]") {
  if (!has(DT_PHYSICS_CAP_SAVE_RESTORE, "save/restore")) return;
  dt::test::WarningCounter warnings;
  auto model = dt::PhysicsModel::compile(engine(), contact_scene());
  auto world = model->create_world();
  wiggle(*world, 0, 30, 0.02);
  std::vector<double> saved;
  world->save(saved);
  wiggle(*world, 30, 60, 0.02);
  const std::vector<double> first = full_state(*world, *model);
  world->restore(saved);
  wiggle(*world, 30, 60, 0.02);
  const std::vector<double> second = full_state(*world, *model);
  if (engine()->has(DT_PHYSICS_CAP_BITWISE_RESTORE)) {
    std::size_t differ = 0;
    while (differ < first.size() && first[differ] == second[differ]) ++differ;
    INFO("first difference at state element " << differ << " of " << first.size() << ": "
                                                 << (differ < first.size() ? first[differ] - second[differ] : 0.0));
    CHECK(bitwise_equal(first, second));
  } else {
    WARN("bitwise_restore not declared: comparing within 1e-9");
    for (std::size_t i = 0; i < first.size(); ++i) CHECK(first[i] == Approx(second[i]).margin(1e-9));
  }
  CHECK(warnings.count() == 0);
}

TEST_CASE("worlds stepped on two threads match worlds stepped serially", "[conformance]") {
  if (!has(DT_PHYSICS_CAP_CONCURRENT_WORLDS, "concurrent stepping")) return;
  dt::test::WarningCounter warnings;
  auto model = dt::PhysicsModel::compile(engine(), contact_scene());
  const int n = 4;
  auto make = [&] {
    std::vector<std::unique_ptr<dt::World>> w;
    for (int i = 0; i < n; ++i) w.push_back(model->create_world());
    return w;
  };
  auto serial = make();
  for (int i = 0; i < n; ++i) wiggle(*serial[i], 0, 60, 0.01 * (i + 1));
  auto parallel = make();
  std::thread a([&] {
    for (int i = 0; i < n; i += 2) wiggle(*parallel[i], 0, 60, 0.01 * (i + 1));
  });
  std::thread b([&] {
    for (int i = 1; i < n; i += 2) wiggle(*parallel[i], 0, 60, 0.01 * (i + 1));
  });
  a.join();
  b.join();
  for (int i = 0; i < n; ++i) CHECK(bitwise_equal(full_state(*serial[i], *model), full_state(*parallel[i], *model)));
  CHECK(warnings.count() == 0);
}

TEST_CASE("bad calls fail with a status and a message, never a crash", "[conformance]") {
  auto model = dt::PhysicsModel::compile(engine(), contact_scene());
  auto world = model->create_world();
  const double targets[3] = {0, 0, 0};
  CHECK_THROWS_WITH(world->set_targets(targets, 3), Catch::Contains(engine()->name));
  dt::WorldState wrong(5, model->body_count());
  CHECK_THROWS_AS(world->read(wrong), dt::PluginError);
  dt::Scene broken = contact_scene();
  broken.bodies[0].mass = 0;  // a moving body without mass
  CHECK_THROWS_AS(dt::PhysicsModel::compile(engine(), broken), dt::PluginError);
}
