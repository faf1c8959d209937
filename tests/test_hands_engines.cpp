// Every hand in every engine, end to end: the engine's fingertips follow the URDF's forward
// kinematics, and the hand closes around a box and lifts it under PD control.
#include <dextrack/dt_scene.h>
#include <urdf_parser/urdf_parser.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>

#include "core/adapters/physics.hpp"
#include "core/config/config.hpp"
#include "core/references/reference_generator.hpp"
#include "core/scene/kinematics.hpp"
#include "core/scene/object_model.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/evaluate.hpp"
#include "core/stages/simulate.hpp"
#include "core/task/metrics.hpp"
#include "test_support.hpp"

namespace {

// Every physics plugin with every hand plugin: swapping either is one config line.
std::vector<std::pair<std::string, std::string>> engine_hand_pairs() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& engine : dt::test::host().names_of_kind(DT_KIND_PHYSICS))
    for (const std::string& hand : dt::test::host().names_of_kind(DT_KIND_HAND)) out.emplace_back(engine, hand);
  return out;
}

std::string grasp_lift() { return std::string(DEXTRACK_SOURCE_DIR) + "/configs/grasp_lift.yaml"; }

// configs/grasp_lift.yaml in one engine, writing nothing into the source tree.
dt::ExperimentConfig grasp_lift_in(const std::string& engine) {
  dt::ExperimentConfig config = dt::load_config(grasp_lift());
  config.plugins.physics = engine;
  config.simulate.export_native.clear();
  config.run_dir = (std::filesystem::temp_directory_path() / "dextrack_test_lift").string();
  return config;
}

dt::Pose urdf_pose(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return {Eigen::Vector3d(p.position.x, p.position.y, p.position.z), Eigen::Quaterniond(w, x, y, z)};
}

// World poses of every URDF link, computed straight from the URDF (independent of the scene
// builder): palm = T(x, y, z) Rx Ry Rz, then each joint's origin and rotation about its axis.
std::map<std::string, dt::Pose> urdf_fk(const std::string& xml, const dt::HandDescription& hand,
                                        const std::vector<double>& q) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  std::map<std::string, dt::Pose> out;
  dt::Pose palm{Eigen::Vector3d(q[0], q[1], q[2]), dt::quat_from_wrist_euler(q[3], q[4], q[5])};
  std::function<void(const urdf::Link&, const dt::Pose&)> walk = [&](const urdf::Link& link, const dt::Pose& pose) {
    out[link.name] = pose;
    for (const auto& j : link.child_joints) {
      dt::Pose child = pose * urdf_pose(j->parent_to_joint_origin_transform);
      const auto it = std::find(hand.finger_joints.begin(), hand.finger_joints.end(), j->name);
      if (it != hand.finger_joints.end()) {
        const double angle = q[6 + static_cast<std::size_t>(it - hand.finger_joints.begin())];
        child.rotation = child.rotation * Eigen::AngleAxisd(angle, Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z));
      }
      walk(*model->getLink(j->child_link_name), child);
    }
  };
  walk(*model->getRoot(), palm);
  return out;
}

}  // namespace

TEST_CASE("fingertips match forward kinematics of our URDF, for every engine and hand", "[hands][engines]") {
  for (const auto& [engine, hand] : engine_hand_pairs()) {
    INFO(engine << " + " << hand);
    dt::test::WarningCounter warnings;
    dt::ExperimentConfig config = dt::load_config(grasp_lift());
    config.plugins.physics = engine;
    config.plugins.hand = hand;
    config.scene.hand.wrist = {-0.07, 0.0, 0.3, 0.3, 0.2, 0.1};
    const dt::Experiment e = dt::prepare_experiment(config, dt::test::host());
    // Reduced coordinates (MuJoCo) are exact; maximal coordinates (ODE) let joints drift within
    // their error correction (ERP 0.2): a fraction of a millimetre.
    const double tolerance = engine == "dextrack.physics.mujoco" ? 1e-9 : 5e-4;
    auto model = dt::PhysicsModel::compile(e.physics, e.scene);
    auto world = model->create_world();
    dt::WorldState state(model->dof_count(), model->body_count());
    std::vector<double> targets = e.scene.hand_initial_qpos;
    for (int k = 1; k <= 60; ++k) {
      // The wrist moves along a short arc while every finger closes towards 60 % of its range.
      targets[0] = -0.07 + 0.001 * k;
      targets[1] = 0.0005 * k;
      targets[5] = 0.1 + 0.004 * k;
      for (std::size_t d = 6; d < 22; ++d) {
        const dt::Joint& j = e.scene.bodies[static_cast<std::size_t>(e.scene.hand_dofs[d])].joint;
        targets[d] = j.lower + 0.6 * (j.upper - j.lower) * k / 60.0;
      }
      world->set_targets(targets.data(), targets.size());
      world->step(2);
      if (k % 20 != 0) continue;
      world->read(state);
      const auto fk = urdf_fk(e.hand.urdf_xml, e.hand, state.hand_qpos);
      const std::vector<dt::Pose> bodies = dt::poses_from_buffer(state.body_poses);
      for (const dt::LinkPoint& tip : e.hand.fingertips) {
        const Eigen::Vector3d engine_tip = dt::link_point(e.scene, bodies, tip.link, tip.offset);
        const Eigen::Vector3d expected = fk.at(tip.link) * tip.offset;
        INFO(tip.name << " at step " << k);
        CHECK((engine_tip - expected).norm() < tolerance);
      }
      CHECK(std::abs(state.hand_qpos[8] - e.scene.hand_initial_qpos[8]) > 0.1);  // the fingers really moved
    }
    CHECK(warnings.count() == 0);
  }
}

namespace {
// The experiment's grasp synthesis on a box of these half extents, 6 cm tall, resting on the table.
dt::GraspResult grasp_box(const dt::Experiment& e, const Eigen::Vector3d& half_extents) {
  dt::ObjectModel box;
  box.id = "box";
  box.parts.push_back({DT_GEOM_BOX, half_extents, dt::Pose{}});
  return dt::synthesise_grasp(e, box, {Eigen::Vector3d(0, 0, 0.0301), Eigen::Quaterniond::Identity()});
}
}  // namespace

TEST_CASE("every hand closes on a box and lifts it, in every engine (grasp synthesis)", "[hands][engines]") {
  for (const auto& [engine, hand] : engine_hand_pairs()) {
    INFO(engine << " + " << hand);
    dt::ExperimentConfig config = dt::load_config(grasp_lift());
    config.plugins.physics = engine;
    config.plugins.hand = hand;
    const dt::Experiment e = dt::prepare_experiment(config, dt::test::host());
    const dt::GraspResult g = grasp_box(e, Eigen::Vector3d(0.03, 0.03, 0.03));
    INFO(g.why);
    CHECK(g.ok);  // includes: the box rises at least 5 cm when the wrist rises 8 cm
    CHECK(g.touching_links >= 2);
  }
}

TEST_CASE("every hand pinches a box, thumb opposite its fingers, without shoving it (generate.grasp pinch)", "[hands][engines]") {
  for (const auto& [engine, hand] : engine_hand_pairs()) {
    INFO(engine << " + " << hand);
    dt::ExperimentConfig config = dt::load_config(grasp_lift());
    config.plugins.physics = engine;
    config.plugins.hand = hand;
    config.generate.grasp = "pinch";
    config.generate.max_shove = 0.02;
    const dt::Experiment e = dt::prepare_experiment(config, dt::test::host());
    const dt::GraspResult g = grasp_box(e, Eigen::Vector3d(0.025, 0.025, 0.03));
    INFO(g.why);
    REQUIRE(g.ok);  // includes: the box rises at least 5 cm when the wrist rises 8 cm
    CHECK(g.kind == "pinch");  // not the sweep it falls back to
    CHECK(g.touching_links >= 2);
    CHECK(g.shove_m <= 0.02);
    // The box sits between the thumb's tip and the other fingertips' middle, both near its sides.
    const std::vector<dt::Pose> bodies = dt::forward_kinematics(e.scene, g.hand_qpos);
    std::vector<Eigen::Vector3d> tips;
    for (const dt::LinkPoint& tip : e.hand.fingertips) tips.push_back(dt::link_point(e.scene, bodies, tip.link, tip.offset));
    const Eigen::Vector3d thumb = tips.front() - g.object.position;
    Eigen::Vector3d fingers = Eigen::Vector3d::Zero();
    for (std::size_t i = 1; i < tips.size(); ++i) fingers += (tips[i] - g.object.position) / static_cast<double>(tips.size() - 1);
    REQUIRE(e.hand.fingertips.front().name == "thumb");
    INFO("thumb " << thumb.transpose() << ", fingers " << fingers.transpose() << ", shove " << g.shove_m);
    CHECK(thumb.head<2>().dot(fingers.head<2>()) < 0);  // on opposite sides of the box's centre
    CHECK(thumb.head<2>().norm() < 0.025 + 0.02 + 0.015);
    CHECK(fingers.head<2>().norm() < 0.025 + 0.02 + 0.015);
  }
}

TEST_CASE("the scripted grasp_lift lifts the box in every engine", "[allegro][engines]") {
  for (const std::string& engine : dt::test::host().names_of_kind(DT_KIND_PHYSICS)) {
  INFO(engine);
  dt::test::WarningCounter warnings;
  const dt::ExperimentConfig config = grasp_lift_in(engine);
  const dt::Experiment e = dt::prepare_experiment(config, dt::test::host());
  const dt::SimulateSummary s = dt::run_simulate(e);
  INFO("object z: start " << s.object_start_z << ", end " << s.object_end_z);
  CHECK(s.object_end_z - s.object_start_z > 0.10);  // the wrist rises 15 cm; the box goes with it
  CHECK(s.final_contacts >= 2);
  CHECK(warnings.count() == 0);
  }
}

TEST_CASE("a short experiment runs on every engine with every hand, by changing one config line", "[hands][engines]") {
  for (const std::string& hand : dt::test::host().names_of_kind(DT_KIND_HAND)) {
    dt::ExperimentConfig config = dt::parse_config(
        "experiment: short\n"
        "plugins: {hand: " + hand + "}\n"
        "generate: {seed: 8, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1,"
        " frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}\n"
        "env: {worlds: 1, threads: 1}\n",
        "short.yaml");
    const dt::ReferenceSet refs = dt::generate_benchmark(dt::prepare_experiment(config, dt::test::host()));
    REQUIRE(refs.sequences.size() == 1);
    for (const std::string& engine : dt::test::host().names_of_kind(DT_KIND_PHYSICS)) {
      INFO(engine << " + " << hand);
      config.plugins.physics = engine;  // the one line
      const dt::Experiment e = dt::prepare_experiment(config, dt::test::host());
      dt::ReplayController replay;
      const dt::EvalResult r = dt::evaluate(e, refs, {&refs.sequences[0]}, replay);
      REQUIRE(r.sequences.size() == 1);
      CHECK(r.sequences[0].frames == refs.sequences[0].frames() - 1);
      CHECK(std::isfinite(r.sequences[0].translation_error));
      CHECK(r.sequences[0].wrist_error < 0.05);  // every engine's wrist PD follows the reference
    }
  }
}

TEST_CASE("the floor under the table catches an object dropped beyond its edge, in every engine", "[engines][metrics]") {
  for (const std::string& engine : dt::test::host().names_of_kind(DT_KIND_PHYSICS)) {
    INFO(engine);
    dt::test::WarningCounter warnings;
    const dt::ExperimentConfig config = grasp_lift_in(engine);
    const dt::Experiment e = dt::prepare_experiment(config, dt::test::host());
    // The 6 cm box 30 cm above the table top, 30 cm beyond the table's edge (half extent 0.5 m).
    const dt::Pose dropped{Eigen::Vector3d(0.8, 0, config.scene.table.height + 0.3), Eigen::Quaterniond::Identity()};
    const dt::Scene scene = dt::build_scene(e.hand, config.scene, dt::object_from_config(config.scene.object), dropped);
    auto model = dt::PhysicsModel::compile(e.physics, scene);
    auto world = model->create_world();
    std::vector<double> q = scene.hand_initial_qpos;
    double pose[7];
    dt::pose_to7(dropped, pose);
    world->reset(q, pose);
    world->set_targets(q.data(), q.size());
    world->step(2 * 120 * 3);  // 3 s
    dt::WorldState s(model->dof_count(), model->body_count());
    world->read(s, false);
    const double floor_z = config.scene.table.height - config.scene.table.floor_depth;
    CHECK(s.object_pose[2] == Approx(floor_z + 0.03).margin(0.01));  // resting on the floor, not falling
    CHECK(std::abs(s.object_velocity[2]) < 0.05);
    // The metrics call it what it is: fallen, a failure, with a bounded error.
    dt::MetricsAccumulator acc = dt::MetricsAccumulator::for_table(true, config.scene.table.height);
    const dt::Pose where = dt::pose_from7(s.object_pose);
    std::vector<double> hand(q.size(), 0.0);
    acc.add(where, dropped, dt::RotationSymmetry{}, hand.data(), hand.data(), hand.size());
    CHECK(acc.lost());
    const dt::SequenceMetrics m = acc.finish(dt::default_thresholds(), 10);
    CHECK(m.outcome == dt::Outcome::fell);
    CHECK(m.translation_error <= dt::kMaxFrameTranslationError);
    CHECK(m.success == std::vector<bool>{false, false});
    CHECK(warnings.count() == 0);
  }
}
