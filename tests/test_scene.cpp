#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include "core/adapters/hand.hpp"
#include "core/common/error.hpp"
#include "core/scene/scene_builder.hpp"
#include "test_support.hpp"

namespace {

dt::HandDescription allegro() { return dt::describe_hand(dt::test::host().get("dextrack.hand.allegro", DT_KIND_HAND)); }

}  // namespace

TEST_CASE("the Allegro scene: 22 DoF behind a 6-joint wrist, fixed tips merged", "[scene]") {
  const dt::HandDescription hand = allegro();
  const dt::Scene scene = dt::build_scene(hand, dt::SceneConfig{});
  REQUIRE(scene.dof_count() == 22);
  const auto names = dt::dof_names(hand);
  CHECK(names[0] == "wrist_tx");
  CHECK(names[5] == "wrist_rz");
  CHECK(names[6] == "ffj0");
  CHECK(names[21] == "thj3");
  // 5 wrist links + palm + 16 finger links + object + table + floor; the 4 tip links have no body.
  CHECK(scene.bodies.size() == 25);  // + the floor under the table
  CHECK(scene.body_index("ff_tip") == -1);
  CHECK(scene.link("ff_tip").body == scene.body_index("ff_distal"));
  for (std::size_t d = 0; d < 22; ++d) CHECK(scene.bodies[static_cast<std::size_t>(scene.hand_dofs[d])].joint.dof_index == static_cast<int>(d));

  double hand_mass = 0;
  for (const dt::Body& b : scene.bodies) {
    if (b.role != DT_BODY_HAND) continue;
    hand_mass += b.mass;
    // Physically valid inertia: symmetric, positive definite, triangle inequality.
    CHECK((b.inertia - b.inertia.transpose()).norm() < 1e-15);
    const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.inertia).eigenvalues();
    CHECK(e.minCoeff() > 0);
    CHECK(e[0] + e[1] >= e[2] * (1 - 1e-9));
  }
  CHECK(hand_mass == Approx(0.9549 + 5 * 0.01).epsilon(1e-3));  // Drake's link masses + the wrist links

  const dt::Body& ffj1 = scene.bodies[static_cast<std::size_t>(scene.hand_dofs[7])];
  CHECK(ffj1.joint.lower == Approx(-0.196));
  CHECK(ffj1.joint.upper == Approx(1.61));
  CHECK(ffj1.joint.kp == 20);
  CHECK(ffj1.joint.kd == 1);
  CHECK(ffj1.joint.effort_limit == Approx(0.7));
  CHECK(ffj1.geoms.at(0).type == DT_GEOM_CAPSULE);

  const dt::Body& object = scene.bodies.at(static_cast<std::size_t>(scene.object_body));
  CHECK(object.mass == Approx(500 * 0.06 * 0.06 * 0.06));
  CHECK(scene.bodies.back().role == DT_BODY_STATIC);
}

TEST_CASE("gain overrides from the config replace the plugin's", "[scene]") {
  dt::HandConfig config;
  config.finger_gains.kp = 7.0;
  config.wrist_rotation_gains.kd = 3.0;
  const dt::HandDescription hand = dt::with_overrides(allegro(), config);
  CHECK(hand.finger_gains[3].kp == 7.0);
  CHECK(hand.finger_gains[3].kd == 1.0);
  CHECK(hand.wrist_rotation.kd == 3.0);
}

TEST_CASE("initial joints are clamped into their limits, a wrong count is an error", "[scene]") {
  dt::SceneConfig config;
  const dt::Scene scene = dt::build_scene(allegro(), config);
  CHECK(scene.hand_initial_qpos[18] == Approx(0.263));  // thj0's range starts at 0.263
  config.hand.fingers = {0.1, 0.2};
  CHECK_THROWS_WITH(dt::build_scene(allegro(), config), Catch::Contains("expected 16 values"));
}

TEST_CASE("a broken hand description is refused with what is wrong", "[scene]") {
  dt::HandDescription bad = allegro();
  bad.urdf_xml = "<robot name='x'><link name='palm'></robot>";
  CHECK_THROWS_WITH(dt::build_scene(bad, {}), Catch::Contains("URDF does not parse"));
  bad = allegro();
  bad.finger_joints[3] = "no_such_joint";
  CHECK_THROWS_WITH(dt::build_scene(bad, {}), Catch::Contains("URDF joint 'ffj3' is movable but not in the hand's DoF order"));
  bad = allegro();
  bad.palm_link = "wrist";
  CHECK_THROWS_WITH(dt::build_scene(bad, {}), Catch::Contains("root link is 'palm'"));
}
