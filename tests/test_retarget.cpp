// Retargeting human captures: independent of the world's yaw, an approach that clears the object
// (for both hands), joint limits reported, hand-only captures.
#include <dextrack/dt_scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "core/config/config.hpp"
#include "core/env/controller.hpp"
#include "core/references/human_source.hpp"
#include "core/references/reference_generator.hpp"
#include "core/references/retarget.hpp"
#include "core/scene/object_sdf.hpp"
#include "core/setup/experiment.hpp"
#include "core/setup/experiment_references.hpp"
#include "core/stages/evaluate.hpp"
#include "test_support.hpp"

namespace {

dt::Experiment experiment_for(const std::string& hand, const std::string& generate) {
  const dt::ExperimentConfig c =
      dt::parse_config("experiment: retarget_test\nplugins: {hand: " + hand + "}\ngenerate: " + generate +
                           "\nenv: {worlds: 2, threads: 1}\n",
                       (std::filesystem::temp_directory_path() / "retarget_test.yaml").string());
  return dt::prepare_experiment(c, dt::test::host());
}

// The whole scene turned by `angle` about the world's z axis (physically the same capture).
dt::ReferenceSet turned(const dt::ReferenceSet& in, double angle) {
  const Eigen::AngleAxisd turn(angle, Eigen::Vector3d::UnitZ());
  dt::ReferenceSet out = in;
  for (dt::Reference& r : out.sequences) {
    for (std::size_t i = 0; i + 3 <= r.mano.size(); i += 3) {
      const Eigen::Vector3d p = turn * Eigen::Vector3d(r.mano[i], r.mano[i + 1], r.mano[i + 2]);
      std::copy(p.data(), p.data() + 3, r.mano.begin() + static_cast<long>(i));
    }
    for (std::size_t t = 0; t < r.frames(); ++t) {
      double* o = r.object_pos.data() + 3 * t;
      const Eigen::Vector3d p = turn * Eigen::Vector3d(o[0], o[1], o[2]);
      std::copy(p.data(), p.data() + 3, o);
      double* q = r.object_quat.data() + 4 * t;
      const Eigen::Quaterniond turned_q = Eigen::Quaterniond(turn) * Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
      q[0] = turned_q.w(), q[1] = turned_q.x(), q[2] = turned_q.y(), q[3] = turned_q.z();
    }
  }
  return out;
}

}  // namespace

TEST_CASE("retargeting does not depend on which way the world points: the same capture turned 0/90/180/270 deg",
          "[retarget]") {
  for (const std::string& hand : dt::test::host().names_of_kind(DT_KIND_HAND)) {
    INFO(hand);
    const dt::Experiment e = experiment_for(
        hand, "{seed: 5, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1, frames_min: 100,"
              " frames_max: 150, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}");
    const dt::ReferenceSet human = dt::human_references(e, dt::generate_benchmark(e));
    dt::RetargetOptions options;
    options.scale = 0;
    std::vector<dt::RetargetReport> base;
    dt::retarget_references(e, human, options, &base);
    for (const double degrees : {90.0, 180.0, 270.0}) {
      std::vector<dt::RetargetReport> reports;
      dt::retarget_references(e, turned(human, degrees * M_PI / 180), options, &reports);
      REQUIRE(reports.size() == base.size());
      for (std::size_t s = 0; s < reports.size(); ++s) {
        for (std::size_t j = 0; j < base[s].median_residual.size(); ++j) {
          INFO(degrees << " deg, " << reports[s].sequence << ", keypoint " << base[s].median_residual[j].first
                       << ": median residual " << 1000 * base[s].median_residual[j].second << " mm unturned, "
                       << 1000 * reports[s].median_residual[j].second << " mm turned");
          CHECK(std::abs(reports[s].median_residual[j].second - base[s].median_residual[j].second) < 0.001);
        }
        for (std::size_t d = 3; d < 6; ++d) {  // the wrist's rotations never reach their limits
          CHECK(reports[s].frames_at_lower[d] == 0);
          CHECK(reports[s].frames_at_upper[d] == 0);
        }
      }
    }
  }
}

TEST_CASE("an approach from 80 cm clears an upright object: no link inside it, replay leaves it standing", "[retarget]") {
  const std::string hand = GENERATE(as<std::string>{}, "dextrack.hand.allegro", "dextrack.hand.leap");
  INFO(hand);
  const dt::Experiment e = experiment_for(hand, "{seed: 5}");
  // An upright cylinder on the table; a human right hand comes from 80 cm away (above and to the
  // side), palm towards the object, fingers first and angled 25 deg towards it, to a side grasp;
  // its keypoints pass no closer than 2.5 cm to the surface until it closes. The robot hand is
  // larger: scaled about the wrist, its angled fingers reach into the object where the human's
  // clear it (the capture that was knocked over).
  constexpr double radius = 0.035, half_height = 0.09, human_gap = 0.025, tilt = 25 * M_PI / 180;
  constexpr std::size_t approach = 120, closing = 30, hold = 30, frames = approach + closing + hold;
  dt::ObjectModel bottle;
  bottle.id = "bottle";
  bottle.category = "cylinder";
  dt::ObjectPart part;
  part.type = DT_GEOM_CYLINDER;
  part.size = Eigen::Vector3d(radius, half_height, 0);
  bottle.parts = {part};
  const dt::ObjectSdf sdf(bottle);
  Eigen::Matrix3d wrist_frame;  // columns: fingers, lateral, palm normal
  wrist_frame.col(0) = Eigen::Vector3d(-std::sin(tilt), -std::cos(tilt), 0);
  wrist_frame.col(2) = Eigen::Vector3d(-std::cos(tilt), std::sin(tilt), 0);
  wrist_frame.col(1) = wrist_frame.col(2).cross(wrist_frame.col(0));
  const auto keypoints = [&](double x, std::size_t t) {  // the human hand at frame t, grasp wrist at x
    const Eigen::Vector3d grasp(x, 0.08, half_height), start = grasp + Eigen::Vector3d(0.0, 0.75, 0.28);
    const double s = std::min(1.0, static_cast<double>(t) / approach), eased = s * s * (3 - 2 * s);
    const double c = t <= approach ? 0.0 : 0.6 * std::min(1.0, static_cast<double>(t - approach) / closing);
    const double closure[5] = {c, c, c, c, c};
    const std::vector<double> k = dt::human_hand_keypoints(closure);
    std::vector<double> out;
    for (std::size_t j = 0; j < 21; ++j) {
      const Eigen::Vector3d p = start + eased * (grasp - start) + wrist_frame * Eigen::Vector3d(k[3 * j], k[3 * j + 1], k[3 * j + 2]);
      out.insert(out.end(), {p.x(), p.y(), p.z(), sdf(Eigen::Vector3d(p - Eigen::Vector3d(0, 0, half_height)))});
    }
    return out;  // 21 x (x, y, z, distance to the surface)
  };
  const auto closest = [&](double x) {
    double d = 1e9;
    for (std::size_t t = 0; t <= approach; ++t) {
      const std::vector<double> k = keypoints(x, t);
      for (std::size_t j = 0; j < 21; ++j) d = std::min(d, k[4 * j + 3]);
    }
    return d;
  };
  double near = 0.0, far = 0.3;  // the grasp's wrist x whose approach keeps human_gap: bisection
  for (int i = 0; i < 40; ++i) (closest(0.5 * (near + far)) < human_gap ? near : far) = 0.5 * (near + far);
  dt::Reference ref;
  ref.name = "approach_bottle";
  ref.object_id = bottle.id;
  ref.split = "S0";
  for (std::size_t t = 0; t < frames; ++t) {
    const std::vector<double> k = keypoints(far, t);
    for (std::size_t j = 0; j < 21; ++j) ref.mano.insert(ref.mano.end(), {k[4 * j], k[4 * j + 1], k[4 * j + 2]});
    ref.object_pos.insert(ref.object_pos.end(), {0.0, 0.0, half_height});
    ref.object_quat.insert(ref.object_quat.end(), {1.0, 0.0, 0.0, 0.0});
  }
  REQUIRE(closest(far) == Approx(human_gap).margin(1e-4));
  const Eigen::Vector3d first(ref.mano[0], ref.mano[1], ref.mano[2]);
  const Eigen::Vector3d last(ref.mano[63 * approach], ref.mano[63 * approach + 1], ref.mano[63 * approach + 2]);
  REQUIRE((first - last).norm() == Approx(0.80).margin(0.005));
  dt::ReferenceSet human;
  human.hand = dt::kHumanHand;
  human.objects[bottle.id] = bottle;
  human.sequences = {ref};

  const auto before_grasp = [&](const dt::RetargetReport& r) {
    return *std::max_element(r.penetration.begin(), r.penetration.begin() + approach);
  };
  dt::RetargetOptions off;
  off.scale = 0;
  off.penetration = 0;
  std::vector<dt::RetargetReport> without;
  dt::retarget_references(e, human, off, &without);
  const dt::RetargetOptions on = dt::retarget_options(dt::RetargetConfig{});  // `dextrack retarget`'s defaults
  REQUIRE(on.scale == 0);
  std::vector<dt::RetargetReport> with;
  const dt::ReferenceSet robot = dt::retarget_references(e, human, on, &with);
  INFO("deepest hand geometry inside the bottle before the grasp: " << 1000 * before_grasp(without.front())
                                                                    << " mm without the term, "
                                                                    << 1000 * before_grasp(with.front()) << " mm with it");
  CHECK(before_grasp(without.front()) > 0.004);  // the scene does what it says: the robot would hit
  CHECK(before_grasp(with.front()) <= 0.002);

  // Replayed on real physics, the object has not moved when the grasp begins.
  dt::ReplayController replay;
  const std::vector<const dt::Reference*> seqs{&robot.sequences.front()};
  const dt::EvalResult result = dt::evaluate(e, robot, seqs, replay, true, false);
  const dt::Trajectory& traj = result.trajectories.at(ref.name);
  double moved = 0, tilted = 0;
  for (std::size_t t = 0; t < approach; ++t) {
    const double* o = traj.object.data() + 7 * t;
    moved = std::max(moved, (Eigen::Vector3d(o[0], o[1], o[2]) - Eigen::Vector3d(0, 0, half_height)).norm());
    tilted = std::max(tilted, Eigen::Quaterniond(o[3], o[4], o[5], o[6]).angularDistance(Eigen::Quaterniond::Identity()));
  }
  INFO("before the grasp the object moved " << 1000 * moved << " mm and tilted " << tilted * 180 / M_PI << " deg");
  CHECK(moved < 0.002);
  CHECK(tilted * 180 / M_PI < 1.0);
}

TEST_CASE("a wrist that leaves the hand's reach is reported by joint, limit and share of frames", "[retarget]") {
  const dt::Experiment e = experiment_for(
      "dextrack.hand.allegro", "{seed: 5, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1,"
                               " frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}");
  dt::ReferenceSet human = dt::human_references(e, dt::generate_benchmark(e));
  for (dt::Reference& r : human.sequences) {  // a capture whose table stands 1.5 m up
    for (std::size_t i = 2; i < r.mano.size(); i += 3) r.mano[i] += 1.5;
    for (std::size_t i = 2; i < r.object_pos.size(); i += 3) r.object_pos[i] += 1.5;
  }
  dt::RetargetOptions options;
  options.scale = 0;
  std::vector<dt::RetargetReport> reports;
  dt::retarget_references(e, human, options, &reports);
  const std::vector<std::string> warnings = dt::joint_limit_warnings(e.scene, e.hand, reports);
  REQUIRE(!warnings.empty());
  CHECK_THAT(warnings.front(), Catch::Contains("'wrist_tz'") && Catch::Contains("upper limit (1.000 m)") &&
                                   Catch::Contains("100 %") && Catch::Contains("--table-height"));
}

TEST_CASE("a hand-only capture (object 'none') retargets, the stages that track an object refuse it", "[retarget]") {
  const dt::Experiment e = experiment_for(
      "dextrack.hand.allegro", "{seed: 5, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1,"
                               " frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}");
  dt::ReferenceSet human = dt::human_references(e, dt::generate_benchmark(e));
  REQUIRE(human.sequences.size() == 1);
  dt::ObjectModel none;
  none.id = "nothing";
  none.category = dt::ObjectModel::kNone;
  REQUIRE(none.none());
  human.objects = {{none.id, none}};
  human.sequences.front().object_id = none.id;
  const std::filesystem::path where = std::filesystem::temp_directory_path() / "dextrack_hand_only";
  std::filesystem::create_directories(where);
  const std::string dir = where.string();
  dt::write_references(dir + "/human.h5", human);
  const dt::ReferenceSet read = dt::read_references(dir + "/human.h5", dt::ReadOptions{});
  REQUIRE(read.object(none.id).none());

  std::vector<dt::RetargetReport> reports;
  const dt::ReferenceSet robot = dt::retarget_references(e, read, dt::retarget_options(dt::RetargetConfig{}), &reports);
  REQUIRE(reports.size() == 1);
  CHECK(reports.front().max_penetration == 0);
  for (const auto& [keypoint, median] : reports.front().median_residual) CHECK(median < 0.03);
  dt::write_references(dir + "/robot.h5", robot);

  dt::ExperimentConfig c = e.config;
  c.references.path = dir + "/robot.h5";
  const dt::Experiment with_robot = dt::prepare_experiment(c, dt::test::host());
  CHECK_THROWS_WITH(dt::load_experiment_references(with_robot),
                    Catch::Contains("robot.h5") && Catch::Contains("has no object") && Catch::Contains("retargeted"));
}
