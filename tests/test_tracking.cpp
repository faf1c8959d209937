// Metrics, reward, the residual action rule, the reference reader and the tracking environment,
// on hand-computed cases.
#include <dextrack/dt_scene.h>

#include <catch2/catch.hpp>
#include <hdf5.h>
#include <limits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/run_outputs.hpp"
#include "core/data/reference.hpp"
#include "core/data/tensorboard.hpp"
#include "core/env/control_step.hpp"
#include "core/env/observation.hpp"
#include "core/env/rollout.hpp"
#include "core/env/sampling_planner.hpp"
#include "core/references/human_source.hpp"
#include "core/references/perturbation.hpp"
#include "core/references/reference_generator.hpp"
#include "core/references/retarget.hpp"
#include "core/scene/object_catalog.hpp"
#include "core/scene/object_sdf.hpp"
#include "core/setup/experiment_references.hpp"
#include "core/stages/demonstration_replay.hpp"
#include "core/stages/evaluate.hpp"
#include "core/task/metrics.hpp"
#include "core/task/residual_action.hpp"
#include <ceres/jet.h>
#include "core/adapters/encoder.hpp"
#include "core/env/tracking_env.hpp"
#include "core/learning/features.hpp"
#include "core/learning/train.hpp"
#include "core/scene/object_points.hpp"
#include "core/task/reward.hpp"
#include "core/trackers/sampling_tracker.hpp"
#include "test_support.hpp"

using Catch::Contains;

namespace {

constexpr std::size_t kDofs = 22;

std::string temp(const std::string& name) { return (std::filesystem::temp_directory_path() / name).string(); }

constexpr const char* kSmallBenchmark =
    "{seed: 5, train: 3, val: 2, s0: 2, s1: 2, s2: 2, s3: 2, instances_seen: 1, instances_novel: 1, frames_min: 100,"
    " frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540}";

dt::Experiment experiment(const std::string& extra = "", const std::string& generate = kSmallBenchmark) {
  const dt::ExperimentConfig c = dt::parse_config(
      "experiment: tracking_test\n"
      "generate: " + generate + "\n"
      "env: {worlds: 4, threads: 2}\n" + extra,
      temp("tracking_test.yaml"));
  return dt::prepare_experiment(c, dt::test::host());
}

// A ball object of `radius` (m).
dt::ObjectModel ball(double radius) {
  dt::ObjectModel b;
  dt::ObjectPart part;
  part.type = DT_GEOM_SPHERE;
  part.size = {radius, 0, 0};
  b.parts = {part};
  return b;
}

// One small benchmark, generated once for the whole test process.
const dt::ReferenceSet& benchmark() {
  static const dt::ReferenceSet set = dt::generate_benchmark(experiment());
  return set;
}

dt::ReferenceSet tiny_set() {
  dt::ReferenceSet set;
  set.hand = "dextrack.hand.allegro";
  for (std::size_t d = 0; d < kDofs; ++d) set.dof_names.push_back("j" + std::to_string(d));
  dt::ObjectModel box;
  box.id = "box_a";
  box.category = "box";
  dt::ObjectPart part;
  part.type = DT_GEOM_BOX;
  part.size = Eigen::Vector3d(0.03, 0.03, 0.03);
  box.parts.push_back(part);
  set.objects[box.id] = box;
  dt::Reference r;
  r.name = "seq";
  r.object_id = "box_a";
  r.split = "S0";
  r.dofs = kDofs;
  r.hand_qpos.assign(3 * kDofs, 0.1);
  r.object_pos = {0, 0, 0.03, 0, 0, 0.04, 0, 0, 0.05};
  r.object_quat = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  set.sequences.push_back(r);
  return set;
}

dt::ReadOptions options() {
  dt::ReadOptions o;
  o.fps = 60.0;
  return o;
}

}  // namespace

TEST_CASE("metrics: identical trajectories have zero error and succeed", "[metrics]") {
  dt::MetricsAccumulator acc;
  const dt::Pose p{Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()))};
  std::vector<double> q(kDofs, 0.3);
  for (int t = 0; t < 10; ++t) acc.add(p, p, dt::RotationSymmetry{}, q.data(), q.data(), kDofs);
  const dt::SequenceMetrics m = acc.finish(dt::default_thresholds());
  CHECK(m.frames == 10);
  CHECK(m.rotation_error == Approx(0.0).margin(1e-12));
  CHECK(m.translation_error == 0.0);
  CHECK(m.wrist_error == 0.0);
  CHECK(m.finger_error == 0.0);
  CHECK(m.success == std::vector<bool>{true, true});
}

TEST_CASE("metrics: a constant offset is that offset, a 30 degree rotation is 0.5236 rad", "[metrics]") {
  dt::MetricsAccumulator acc;
  const dt::Pose ref{Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()};
  const dt::Pose moved{Eigen::Vector3d(0.03, 0.0, 0.04), Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitY()))};
  std::vector<double> q(kDofs, 0.0), q_ref(kDofs, 0.0);
  q[0] = 0.1;   // wrist 10 cm off
  q[6] = 0.32;  // one of 16 finger joints off by 0.32 rad
  for (int t = 0; t < 5; ++t) acc.add(moved, ref, dt::RotationSymmetry{}, q.data(), q_ref.data(), kDofs);
  const dt::SequenceMetrics m = acc.finish(dt::default_thresholds());
  CHECK(m.translation_error == Approx(0.05));
  CHECK(m.rotation_error == Approx(0.5236).epsilon(1e-4));
  CHECK(m.wrist_error == Approx(0.05));
  CHECK(m.finger_error == Approx(0.02));
  CHECK(m.success == std::vector<bool>{false, true});  // fails 20 degrees, passes 40 degrees
}

TEST_CASE("metrics: turns a shape cannot show are no error, others are", "[metrics]") {
  using Kind = dt::RotationSymmetry::Kind;
  const auto turn = [](double deg, const Eigen::Vector3d& axis) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()));
  };
  const Eigen::Quaterniond I = Eigen::Quaterniond::Identity(), r = turn(25, Eigen::Vector3d(1, 2, 3));
  const auto deg = [&](const Eigen::Quaterniond& q, const dt::RotationSymmetry& s) {
    const double angle = dt::symmetric_rotation_angle(q * r, r, s);  // q applied in the world frame
    // The nearest orientation that looks like q r is that far from r, and looks like q r.
    const Eigen::Quaterniond nearest = dt::nearest_equivalent(q * r, r, s);
    CHECK(dt::rotation_angle(nearest, r) == Approx(angle).margin(1e-6));
    CHECK(dt::symmetric_rotation_angle(nearest, q * r, s) == Approx(0).margin(1e-6));
    return angle * 180 / M_PI;
  };
  // A sphere: every turn.
  const dt::RotationSymmetry sphere = dt::RotationSymmetry::of_primitive(DT_GEOM_SPHERE, {0.04, 0, 0}, I);
  CHECK(sphere.kind == Kind::full);
  CHECK(deg(turn(130, Eigen::Vector3d(0, 1, 1)), sphere) == Approx(0).margin(1e-9));
  // A capsule lying along the object's x (its own z turned 90 degrees about y): a turn about the
  // axis, and end over end, are free; a tilt of the axis by 30 degrees is 30 degrees.
  const Eigen::Quaterniond lying = turn(90, Eigen::Vector3d::UnitY());
  const dt::RotationSymmetry rod = dt::RotationSymmetry::of_primitive(DT_GEOM_CAPSULE, {0.02, 0.07, 0}, lying);
  REQUIRE(rod.kind == Kind::axial);
  CHECK(rod.axis.isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  const Eigen::Vector3d world_axis = r * Eigen::Vector3d::UnitX();
  CHECK(deg(turn(70, world_axis), rod) == Approx(0).margin(1e-6));
  CHECK(deg(turn(180, world_axis.unitOrthogonal()), rod) == Approx(0).margin(1e-6));
  CHECK(deg(turn(30, world_axis.unitOrthogonal()), rod) == Approx(30).epsilon(1e-6));
  // A box of three different extents: its three half turns (4 elements); two equal: 8; a cube: 24.
  const dt::RotationSymmetry box = dt::RotationSymmetry::of_primitive(DT_GEOM_BOX, {0.03, 0.05, 0.08}, I);
  REQUIRE(box.kind == Kind::discrete);
  CHECK(box.turn_count == 4);
  CHECK(box.turns[0].isApprox(I));
  CHECK(dt::RotationSymmetry::of_primitive(DT_GEOM_BOX, {0.05, 0.05, 0.08}, I).turn_count == 8);
  CHECK(dt::RotationSymmetry::of_primitive(DT_GEOM_BOX, {0.05, 0.05, 0.05}, I).turn_count == 24);
  CHECK(deg(r * turn(180, Eigen::Vector3d::UnitZ()) * r.conjugate(), box) == Approx(0).margin(1e-6));
  CHECK(deg(r * turn(170, Eigen::Vector3d::UnitZ()) * r.conjugate(), box) == Approx(10).epsilon(1e-6));
  CHECK(deg(r * turn(90, Eigen::Vector3d::UnitZ()) * r.conjugate(), box) == Approx(90).epsilon(1e-6));
  // No symmetry (a mesh, several parts): the plain angle.
  const dt::RotationSymmetry none;
  CHECK(deg(turn(70, world_axis), none) == Approx(70).epsilon(1e-9));
  // From an object: one primitive has its symmetry; a hammer's head breaks its handle's; a spoon's
  // bowl on its handle's axis keeps the turn about it, not the one end over end.
  dt::ObjectModel hammer;
  hammer.parts = {{DT_GEOM_CAPSULE, {0.015, 0.07, 0}, {}}, {DT_GEOM_BOX, {0.02, 0.03, 0.02}, {}}};
  CHECK(dt::symmetry_of(hammer).kind == Kind::none);
  hammer.parts.pop_back();
  CHECK(dt::symmetry_of(hammer).kind == Kind::axial);
  CHECK(dt::symmetry_of(hammer).ends_alike);
  dt::ObjectModel spoon;
  spoon.parts = {{DT_GEOM_CAPSULE, {0.01, 0.06, 0}, {}}, {DT_GEOM_SPHERE, {0.025, 0, 0}, {Eigen::Vector3d(0, 0, 0.08), I}}};
  const dt::RotationSymmetry s_spoon = dt::symmetry_of(spoon);
  REQUIRE(s_spoon.kind == Kind::axial);
  CHECK_FALSE(s_spoon.ends_alike);
  const Eigen::Vector3d spoon_axis = r * Eigen::Vector3d::UnitZ();
  CHECK(deg(turn(120, spoon_axis), s_spoon) == Approx(0).margin(1e-6));
  CHECK(deg(turn(180, spoon_axis.unitOrthogonal()), s_spoon) == Approx(180).epsilon(1e-6));
  spoon.parts[1].pose.position.x() = 0.01;  // the bowl off the handle's line
  CHECK(dt::symmetry_of(spoon).kind == Kind::none);
  // The metric: a sphere turned 90 degrees on its reference is tracked.
  dt::MetricsAccumulator acc;
  const dt::Pose p{Eigen::Vector3d(0.1, 0.2, 0.3), r}, spun{p.position, turn(90, Eigen::Vector3d::UnitZ()) * r};
  std::vector<double> q(kDofs, 0.3);
  for (int t = 0; t < 10; ++t) acc.add(spun, p, sphere, q.data(), q.data(), kDofs);
  CHECK(acc.finish(dt::default_thresholds()).success == std::vector<bool>{true, true});
  // The reward's orientation term measures the same way: nothing for the spun sphere, the plain
  // angle for a shape without symmetry.
  dt::RewardConfig c;
  c.object_rotation_weight = 2.0;
  const Eigen::Vector3d tips[4] = {p.position, p.position, p.position, p.position};
  const dt::RewardInput on_sphere{q.data(), q.data(), kDofs, tips, 4, p.position, spun, p, sphere};
  CHECK(dt::tracking_reward(c, on_sphere).rotation == Approx(0).margin(1e-12));
  const dt::RewardInput on_mesh{q.data(), q.data(), kDofs, tips, 4, p.position, spun, p, none};
  CHECK(dt::tracking_reward(c, on_mesh).rotation == Approx(-2.0 * M_PI / 2));
}

TEST_CASE("metrics: split summaries are medians and success rates", "[metrics]") {
  std::vector<dt::SequenceMetrics> seqs(3);
  const double t[] = {0.01, 0.05, 0.30};
  for (int i = 0; i < 3; ++i) {
    seqs[static_cast<std::size_t>(i)].split = "S1";
    seqs[static_cast<std::size_t>(i)].translation_error = t[i];
    seqs[static_cast<std::size_t>(i)].success = {i < 2, true};
  }
  const dt::SplitMetrics s = dt::summarise("S1", seqs);
  CHECK(s.sequences == 3);
  CHECK(s.translation_error == Approx(0.05));
  CHECK(s.success_rate[0] == Approx(200.0 / 3));
  CHECK(s.success_rate[1] == Approx(100.0));
}

TEST_CASE("reward: every term on a hand-computed state", "[reward]") {
  const dt::RewardConfig c;
  std::vector<double> q(kDofs, 0.0), q_ref(kDofs, 0.0);
  q[0] = 0.1;   // wrist position error 0.1 (L1)
  q[3] = 0.2;   // wrist rotation error 0.2
  q[10] = 0.5;  // finger error 0.5
  const Eigen::Vector3d tips[4] = {Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d(0, 0, 0.05),
                                   Eigen::Vector3d(0.9, 0, 0)};  // the last one is capped at 0.6
  dt::RewardInput in{q.data(), q_ref.data(), kDofs, tips, 4, Eigen::Vector3d(0, 0, 0.1),
                     {Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()},
                     {Eigen::Vector3d(0.03, 0, 0), Eigen::Quaterniond::Identity()}, dt::RotationSymmetry{}};
  dt::RewardTerms r = dt::tracking_reward(c, in);
  CHECK(r.hand == Approx(-0.5 * (0.6 * 0.1 + 0.1 * 0.2 + 0.1 * 0.5)));
  CHECK(r.affinity == Approx(-0.3 * ((0.05 * 3 + 0.6) + 2 * 0.1)));
  CHECK_FALSE(r.in_contact);  // finger distances sum to 0.75 > 0.48
  CHECK(r.object == 0.0);
  CHECK(r.bonus == 0.0);

  const Eigen::Vector3d close[4] = {Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d(0, 0, 0.05),
                                    Eigen::Vector3d(0, -0.05, 0)};
  in.fingertips = close;
  r = dt::tracking_reward(c, in);
  CHECK(r.in_contact);
  CHECK(r.object == Approx(-2.0 * 0.03));
  CHECK(r.bonus == Approx(1.0 / (1.0 + 10 * 0.03)));
  CHECK(r.total() == Approx(r.hand + r.affinity + r.object + r.rotation + r.bonus));

  in.palm = Eigen::Vector3d(0, 0, 0.2);  // palm too far: finger distances are zeroed, no contact
  r = dt::tracking_reward(c, in);
  CHECK_FALSE(r.in_contact);
  CHECK(r.affinity == Approx(-0.3 * 2 * 0.2));
}

TEST_CASE("residual action: accumulation, clamping and the baseline swap", "[action]") {
  dt::ResidualActionConfig c;
  const double dt_s = 1.0 / 60.0;
  const dt::ResidualAction rule(c, dt_s, std::vector<double>(kDofs, -1.0), std::vector<double>(kDofs, 1.0));
  std::vector<double> baseline(kDofs, 0.0), action(kDofs, 0.5), cum(kDofs, 0.0), target(kDofs, 0.0);
  rule.apply(baseline.data(), action.data(), cum.data(), target.data());
  rule.apply(baseline.data(), action.data(), cum.data(), target.data());
  CHECK(cum[0] == Approx(2 * 0.5 * dt_s * 0.5));   // wrist translation: speed 0.5
  CHECK(cum[10] == Approx(2 * 20 * dt_s * 0.5));   // finger: speed 20
  CHECK(target[10] == Approx(cum[10]));
  // Actions beyond [-1, 1] count as +-1.
  std::vector<double> big(kDofs, 7.0), cum2(kDofs, 0.0);
  rule.apply(baseline.data(), big.data(), cum2.data(), target.data());
  CHECK(cum2[10] == Approx(20 * dt_s));
  // A target past a limit is clamped and the residual does not wind up beyond it.
  for (int k = 0; k < 20; ++k) rule.apply(baseline.data(), big.data(), cum2.data(), target.data());
  CHECK(target[10] == 1.0);
  CHECK(cum2[10] == Approx(1.0));
  // The same residual on another baseline moves the targets with it.
  std::vector<double> other(kDofs, 0.2), cum3 = cum, target3(kDofs);
  std::vector<double> zero(kDofs, 0.0);
  rule.apply(other.data(), zero.data(), cum3.data(), target3.data());
  CHECK(target3[0] == Approx(0.2 + cum[0]));
  // The expert action reproduces a demonstration's targets.
  std::vector<double> want(kDofs, 0.1), expert(kDofs), cum4(kDofs, 0.02), out(kDofs);
  rule.expert_action(baseline.data(), want.data(), cum4.data(), expert.data());
  rule.apply(baseline.data(), expert.data(), cum4.data(), out.data());
  CHECK(out[10] == Approx(0.1));  // a finger: its expert action lies inside [-1, 1]
}

TEST_CASE("residual action with a decay: a constant action settles at step / decay, the expert action still inverts",
          "[action]") {
  dt::ResidualActionConfig c;
  c.residual_decay = 0.2;
  const double dt_s = 1.0 / 60.0, finger_step = 20 * dt_s;
  const dt::ResidualAction rule(c, dt_s, std::vector<double>(kDofs, -10.0), std::vector<double>(kDofs, 10.0));
  std::vector<double> baseline(kDofs, 0.0), action(kDofs, 0.1), cum(kDofs, 0.0), target(kDofs, 0.0);
  rule.apply(baseline.data(), action.data(), cum.data(), target.data());
  CHECK(cum[10] == Approx(0.1 * finger_step));
  rule.apply(baseline.data(), action.data(), cum.data(), target.data());
  CHECK(cum[10] == Approx(0.8 * 0.1 * finger_step + 0.1 * finger_step));
  for (int k = 0; k < 200; ++k) rule.apply(baseline.data(), action.data(), cum.data(), target.data());
  CHECK(cum[10] == Approx(0.1 * finger_step / 0.2));  // bounded: an integrator would be at 202 steps' worth
  std::vector<double> want(kDofs, 0.3), expert(kDofs), out(kDofs);
  rule.expert_action(baseline.data(), want.data(), cum.data(), expert.data());
  rule.apply(baseline.data(), expert.data(), cum.data(), out.data());
  CHECK(out[10] == Approx(0.3));
}

TEST_CASE("references round-trip through HDF5, atomically", "[references]") {
  const std::string path = temp("dextrack_refs_ok.h5");
  dt::write_references(path, tiny_set());
  const dt::ReferenceSet back = dt::read_references(path, options());
  REQUIRE(back.sequences.size() == 1);
  CHECK(back.sequences[0].frames() == 3);
  CHECK(back.sequences[0].object_pos[5] == Approx(0.04));
  CHECK(back.object("box_a").parts.size() == 1);
  CHECK(back.dof_names.size() == kDofs);
  for (const auto& f : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    CHECK(f.path().filename().string().find("dextrack_refs_ok.h5.tmp") == std::string::npos);

  // A write that fails half-way leaves the previous file intact and no temporary behind.
  dt::ReferenceSet broken = tiny_set();
  broken.sequences[0].name = "no/such/group";
  CHECK_THROWS(dt::write_references(path, broken));
  CHECK(dt::read_references(path, options()).sequences.size() == 1);
}

TEST_CASE("an atomic write removes the temporaries killed writers of that file left, and only those", "[references]") {
  const std::string path = temp("dextrack_litter.h5");
  const std::string dead = path + ".tmp.999999999", alive = path + ".tmp.1", other = temp("dextrack_other.h5.tmp.999999999");
  for (const std::string& f : {dead, alive, other}) std::ofstream(f) << "half written";
  dt::write_references(path, tiny_set());
  CHECK_FALSE(std::filesystem::exists(dead));  // no process 999999999: its writer is gone
  CHECK(std::filesystem::exists(alive));       // process 1 lives: it may still be writing
  CHECK(std::filesystem::exists(other));       // another file's
  for (const std::string& f : {alive, other}) std::filesystem::remove(f);
}

TEST_CASE("a command's outputs are staged and land together at commit, or not at all", "[references]") {
  namespace fs = std::filesystem;
  const fs::path dir = temp("dextrack_run_outputs");
  fs::remove_all(dir);
  const auto read = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  {  // a command that fails before its end leaves no directory where there was none
    dt::RunOutputs out(dir);
    out.write("metrics.json", "{}");
    CHECK_FALSE(fs::exists(dir / "metrics.json"));
  }
  CHECK_FALSE(fs::exists(dir));
  {
    dt::RunOutputs out(dir);
    out.write("metrics.json", "old");
    out.commit();
  }
  REQUIRE(read(dir / "metrics.json") == "old");
  fs::create_directories(dir / ".staging.999999999");  // a killed command's (no such process)
  fs::create_directories(dir / ".staging.1");          // a live one's (process 1)
  {
    dt::RunOutputs out(dir);
    CHECK_FALSE(fs::exists(dir / ".staging.999999999"));
    CHECK(fs::exists(dir / ".staging.1"));
    out.write("metrics.json", "new");
    out.write("sub/frames.txt", "frames");
    CHECK(read(out.path("metrics.json")) == "new");  // what the command sees
    CHECK(read(dir / "metrics.json") == "old");       // what everyone else sees
    CHECK(out.path("train.csv") == (dir / "train.csv").string());  // not staged: the run's own
    const std::string elsewhere = temp("dextrack_elsewhere.h5");     // pointed out of the run: not staged
    CHECK(out.stage(elsewhere) == elsewhere);
  }
  CHECK(read(dir / "metrics.json") == "old");  // never committed
  CHECK_FALSE(fs::exists(dir / "sub"));
  {
    dt::RunOutputs out(dir);
    out.write("metrics.json", "new");
    out.write("sub/frames.txt", "frames");
    out.commit();
  }
  CHECK(read(dir / "metrics.json") == "new");
  CHECK(read(dir / "sub/frames.txt") == "frames");
  for (const auto& f : fs::directory_iterator(dir))
    CHECK((f.path().filename() == ".staging.1" || f.path().filename().string().rfind(".staging.", 0) != 0));
  fs::remove_all(dir);
}

TEST_CASE("the reference reader refuses bad data, naming file, sequence and field", "[references]") {
  const std::string path = temp("dextrack_refs_bad.h5");
  auto refused = [&](dt::ReferenceSet set, const dt::ReadOptions& o = options()) {
    dt::write_references(path, set);
    try {
      dt::read_references(path, o);
    } catch (const dt::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  dt::ReferenceSet s = tiny_set();
  s.sequences[0].object_pos[4] = std::nan("");
  CHECK_THAT(refused(s), Contains(path) && Contains("sequence 'seq'") && Contains("object_pos") && Contains("not finite"));
  s = tiny_set();
  s.sequences[0].object_quat[4] = 2.0;
  CHECK_THAT(refused(s), Contains("object_quat: frame 1 is not a unit quaternion"));
  s = tiny_set();
  s.sequences[0].fps = 30;
  CHECK_THAT(refused(s), Contains("fps is 30") && Contains("runs at 60"));
  s = tiny_set();
  s.sequences[0].fps = std::nan("");
  CHECK_THAT(refused(s), Contains("attribute 'fps' is nan, not a finite number"));
  s = tiny_set();
  s.sequences[0].object_id = "ghost";
  CHECK_THAT(refused(s), Contains("object_id 'ghost' is not in /objects"));
  s = tiny_set();
  s.sequences[0].object_pos[4] = 1e300;  // finite, but no tabletop is that far
  CHECK_THAT(refused(s), Contains("object_pos: value") && Contains("is beyond +-100"));
  s = tiny_set();
  s.objects.begin()->second.friction = std::numeric_limits<double>::infinity();
  CHECK_THAT(refused(s), Contains("attribute 'friction' is inf, not a finite number"));
  s = tiny_set();
  s.sequences[0].split = "";
  CHECK_THAT(refused(s), Contains("attribute 'split' is empty"));
  {  // A sequence without a split: refused, not summarised as a second 'all'.
    dt::write_references(path, tiny_set());
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    CHECK(H5Adelete_by_name(f, "sequences/seq", "split", H5P_DEFAULT) >= 0);
    H5Fclose(f);
    CHECK_THROWS_WITH(dt::read_references(path, options()), Contains("sequence 'seq'") && Contains("missing attribute 'split'"));
  }
  {  // HDF5's oldest format has no metadata checksums: refused before any header is decoded.
    const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    REQUIRE(f >= 0);
    H5Fclose(f);
    CHECK_THROWS_WITH(dt::read_references(path, options()),
                      Contains("written in HDF5's oldest format (superblock version 0") && Contains("h5repack -L"));
  }
  s = tiny_set();
  s.sequences.clear();
  CHECK_THAT(refused(s), Contains("holds no sequence"));
  s = tiny_set();
  s.sequences[0].object_pos.resize(6);  // 2 frames of positions for 3 of joints: not even written
  CHECK_THROWS_WITH(dt::write_references(path, s), Contains("object_pos has 2 frames, hand_qpos 3"));
  s = tiny_set();
  dt::ReadOptions other = options();
  other.expected_hand = "dextrack.hand.leap";
  CHECK_THAT(refused(s, other), Contains("references are for hand 'dextrack.hand.allegro'"));
  CHECK_THROWS_WITH(dt::read_references(temp("dextrack_no_such.h5"), options()), Contains("no such reference file"));
  std::ofstream(temp("dextrack_not.h5")) << "not hdf5";
  CHECK_THROWS_WITH(dt::read_references(temp("dextrack_not.h5"), options()), Contains("not an HDF5 file"));
}

TEST_CASE("joint values outside the hand's limits are clamped with a warning", "[references]") {
  const std::string path = temp("dextrack_refs_clamp.h5");
  dt::ReferenceSet s = tiny_set();
  s.sequences[0].hand_qpos[kDofs + 7] = 5.0;
  dt::write_references(path, s);
  dt::JointLimits limits{std::vector<double>(kDofs, -1.0), std::vector<double>(kDofs, 1.0)};
  dt::ReadOptions o = options();
  o.limits = &limits;
  dt::test::WarningCounter warnings;
  const dt::ReferenceSet back = dt::read_references(path, o);
  CHECK(back.sequences[0].hand_qpos[kDofs + 7] == 1.0);
  CHECK(warnings.count() == 1);
  CHECK_THAT(warnings.last(), Contains("frame 1 j7 = 5"));
}

TEST_CASE("synthesised grasps touch with at least two links and stay within the tolerance", "[generate]") {
  const dt::Experiment e = experiment();
  std::mt19937_64 rng(1);
  const dt::ObjectModel box = dt::make_object("box", "b", 500, rng);
  const dt::Pose rest{Eigen::Vector3d(0, 0, -box.bottom_z()), Eigen::Quaterniond::Identity()};
  const dt::GraspResult g = dt::synthesise_grasp(e, box, rest);
  REQUIRE(g.ok);
  CHECK(g.touching_links >= 2);
  CHECK(g.max_penetration <= e.config.generate.max_penetration);
  CHECK(g.hand_qpos.size() == kDofs);
}

TEST_CASE("generate.settle_in_place: the object does not slide, rise or turn before the motion moves it", "[generate]") {
  // How far the object moves (m) and turns (rad) before the motion starts (approach and closing:
  // 20 frames here).
  const auto slide = [](const dt::ReferenceSet& set) {
    double most = 0;
    for (const dt::Reference& r : set.sequences)
      for (std::size_t t = 0; t < 20; ++t)
        most = std::max(most, std::hypot(r.object_pos[3 * t] - r.object_pos[0], r.object_pos[3 * t + 1] - r.object_pos[1],
                                          r.object_pos[3 * t + 2] - r.object_pos[2]));
    return most;
  };
  const auto turn = [](const dt::ReferenceSet& set) {
    double most = 0;
    const auto quat = [](const dt::Reference& r, std::size_t t) {
      const double* q = r.object_quat.data() + 4 * t;
      return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    };
    for (const dt::Reference& r : set.sequences)
      for (std::size_t t = 0; t < 20; ++t) most = std::max(most, dt::rotation_angle(quat(r, t), quat(r, 0)));
    return most;
  };
  const char* generate =
      "{seed: 5, train: 3, val: 0, s0: 0, s1: 0, s2: 0, s3: 0, instances_seen: 2, instances_novel: 1, frames_min: 100,"
      " frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540";
  const dt::ReferenceSet slid = dt::generate_benchmark(experiment("", std::string(generate) + "}"));
  const dt::ReferenceSet in_place = dt::generate_benchmark(experiment("", std::string(generate) + ", settle_in_place: true}"));
  INFO("the object moves " << 1000 * slide(slid) << " mm and turns " << turn(slid) * 180 / M_PI
                           << " deg before the motion by default, " << 1000 * slide(in_place) << " mm and "
                           << turn(in_place) * 180 / M_PI << " deg settled in place");
  CHECK(slide(in_place) < 0.001);
  CHECK(turn(in_place) < 1e-6);
  CHECK(slide(slid) > slide(in_place));
  CHECK(turn(slid) > 0.1);  // the synthesised closing turns it
  REQUIRE(slid.sequences.size() == in_place.sequences.size());
}

TEST_CASE("a grasp turned 60 degrees says how far the object turns in the hand, and a limit rejects more", "[generate]") {
  dt::Experiment e = experiment();
  std::mt19937_64 rng(1);
  const dt::ObjectModel box = dt::make_object("box", "b", 500, rng);
  const dt::Pose rest{Eigen::Vector3d(0, 0, -box.bottom_z()), Eigen::Quaterniond::Identity()};
  const dt::GraspResult any = dt::synthesise_grasp(e, box, rest);
  REQUIRE(any.ok);
  INFO("the box turns " << any.turn_deg << " deg in the hand");
  CHECK(any.turn_deg >= 0.0);
  CHECK(any.turn_deg <= 180.0);
  e.config.generate.max_grasp_turn_deg = std::max(0.5, any.turn_deg / 2);
  const dt::GraspResult held = dt::synthesise_grasp(e, box, rest);
  INFO(held.why);
  if (held.ok) CHECK(held.turn_deg <= e.config.generate.max_grasp_turn_deg);  // another grasp that holds it
  else CHECK_THAT(held.why, Contains("turns in the hand further than generate.max_grasp_turn_deg"));
  // The grasp itself is the same with or without the test's limit: the test runs after it is found.
  e.config.generate.max_grasp_turn_deg = 180;
  const dt::GraspResult again = dt::synthesise_grasp(e, box, rest);
  REQUIRE(again.ok);
  CHECK(again.hand_qpos == any.hand_qpos);
  CHECK(again.turn_deg == any.turn_deg);
}

TEST_CASE("an object's extent is how far its parts reach along a direction of its frame", "[generate]") {
  dt::ObjectModel tool;
  tool.id = "tool";
  tool.parts.push_back({DT_GEOM_BOX, Eigen::Vector3d(0.10, 0.01, 0.02), dt::Pose{}});  // a handle along x
  dt::Pose head;
  head.position = Eigen::Vector3d(0.12, 0, 0);
  head.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  tool.parts.push_back({DT_GEOM_CYLINDER, Eigen::Vector3d(0.03, 0.05, 0), head});  // its axis turned onto x
  CHECK(tool.extent(Eigen::Vector3d::UnitX()) == Approx(0.12 + 0.05));
  CHECK(tool.extent(-Eigen::Vector3d::UnitX()) == Approx(0.10));
  CHECK(tool.extent(Eigen::Vector3d::UnitY()) == Approx(0.03));
  CHECK(tool.top_z() == Approx(0.03));
  CHECK(tool.bottom_z() == Approx(-0.03));
  const Eigen::Vector3d diagonal = Eigen::Vector3d(-1, 1, 0).normalized();  // the box's corner
  CHECK(tool.extent(diagonal) == Approx((0.10 + 0.01) / std::sqrt(2.0)));
}

TEST_CASE("the same seed writes the identical file", "[generate]") {
  const dt::Experiment e = experiment();
  const std::string a = temp("dextrack_gen_a.h5"), b = temp("dextrack_gen_b.h5");
  dt::write_references(a, benchmark());
  dt::write_references(b, dt::generate_benchmark(e));
  auto bytes = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  CHECK(bytes(a) == bytes(b));
  CHECK(bytes(a).size() > 1000);
}

TEST_CASE("splits are disjoint the way TACO's generalisation levels are", "[generate]") {
  const dt::ReferenceSet& set = benchmark();
  auto objects = [&](const std::string& split) {
    std::set<std::string> out;
    for (const dt::Reference* r : set.split(split)) out.insert(r->object_id);
    return out;
  };
  const std::set<std::string> seen_motions(dt::seen_motions().begin(), dt::seen_motions().end());
  const std::set<std::string> seen_categories(dt::seen_categories().begin(), dt::seen_categories().end());
  std::set<std::string> seen_objects = objects("train");
  for (const auto& o : objects("S0")) seen_objects.insert(o);
  for (const auto& o : objects("S2")) seen_objects.insert(o);
  for (const char* split : {"train", "S0", "S1"})
    for (const dt::Reference* r : set.split(split)) CHECK(seen_motions.count(r->motion) == 1);
  for (const char* split : {"S2", "S3"})
    for (const dt::Reference* r : set.split(split)) CHECK(seen_motions.count(r->motion) == 0);
  for (const auto& o : objects("S1")) {
    CHECK(seen_objects.count(o) == 0);                            // novel geometry ...
    CHECK(seen_categories.count(set.object(o).category) == 1);    // ... of a seen category
  }
  for (const auto& o : objects("S3")) CHECK(seen_categories.count(set.object(o).category) == 0);
  // val: held-out instances of seen categories with seen motions, used by nothing else.
  REQUIRE(set.split("val").size() == 2);
  std::set<std::string> other_objects = seen_objects;
  for (const auto& o : objects("S1")) other_objects.insert(o);
  for (const dt::Reference* r : set.split("val")) {
    CHECK(seen_motions.count(r->motion) == 1);
    CHECK(other_objects.count(r->object_id) == 0);
    CHECK(seen_categories.count(set.object(r->object_id).category) == 1);
  }
  for (const dt::Reference& r : set.sequences) {
    CHECK(r.frames() >= 100);
    CHECK(r.frames() <= 240);
  }
}

TEST_CASE("the motion statistics stay within the configured ranges and no split passes the floor", "[generate]") {
  const dt::Experiment e = experiment();
  const dt::GenerateConfig& g = e.config.generate;
  const dt::ReferenceSet& set = benchmark();
  const std::vector<dt::MotionStatistics> stats = dt::motion_statistics(set);
  REQUIRE(stats.size() == 6);
  const double deg = M_PI / 180;
  // Every motion lifts or carries at least the smaller lower bound (a place sets the object down
  // somewhere else, a carry lifts less but moves it that far); chains carry up to 1.5 carries, a
  // stir circles within 24 cm.
  const double least = std::min(g.lift_m[0], g.carry_m[0]), most = g.lift_m[1] + 1.5 * g.carry_m[1] + 0.24;
  for (const dt::MotionStatistics& m : stats) {
    INFO(m.split);
    CHECK(m.sequences == set.split(m.split).size());
    for (double f : m.floor_success) CHECK(f == 0.0);
    for (std::size_t i = 0; i < m.sequences; ++i) {
      CHECK(m.max_distance_m[i] >= least - 1e-3);
      CHECK(m.max_distance_m[i] <= most);
      CHECK(m.mean_distance_m[i] <= m.max_distance_m[i]);
      CHECK(m.max_rotation_rad[i] <= M_PI + 1e-9);
      CHECK(m.duration_s[i] >= g.frames_min / 60.0 - 1e-9);
      CHECK(m.duration_s[i] <= g.frames_max / 60.0 + 1e-9);
    }
  }
  for (const dt::Reference& r : set.sequences) {
    if (r.motion != "turn" && r.motion != "place" && r.motion != "pour" && r.motion != "flip") continue;
    INFO(r.name);
    double turned = 0;
    for (std::size_t t = 1; t < r.frames(); ++t)
      turned = std::max(turned, dt::rotation_angle(r.object_pose(t).rotation, r.object_pose(0).rotation));
    CHECK(turned >= g.rotation_deg[0] * deg - 1e-6);  // a reorientation turns at least the lower bound
  }
  std::ostringstream printed;
  dt::print_motion_statistics(stats, printed);
  CHECK_THAT(printed.str(), Contains("max dist(cm)") && Contains("floor 10cm-20deg-0.8") && Contains("val"));
}

TEST_CASE("the static-object floor on hand-made references", "[metrics]") {
  dt::ReferenceSet set = tiny_set();
  dt::Reference& r = set.sequences.front();
  // The object rises 0, 1, 2 cm (frames 0-2): the floor's error is the mean over frames 1-2 of the
  // distance from the first pose, 1.5 cm; the hand sits on the reference.
  dt::SequenceMetrics m = dt::static_object_metrics(r, dt::default_thresholds());
  CHECK(m.frames == 2);
  CHECK(m.translation_error == Approx(0.015));
  CHECK(m.rotation_error == Approx(0.0).margin(1e-12));
  CHECK(m.wrist_error == 0.0);
  CHECK(m.finger_error == 0.0);
  CHECK(m.success == std::vector<bool>{true, true});  // such a motion measures nothing
  // Lifted 30 cm at frame 1 and 2: fails at both thresholds.
  r.object_pos = {0, 0, 0.03, 0, 0, 0.33, 0, 0, 0.33};
  m = dt::static_object_metrics(r, dt::default_thresholds());
  CHECK(m.translation_error == Approx(0.30));
  CHECK(m.success == std::vector<bool>{false, false});
  // Turned 30 degrees in place: passes 40 degrees, fails 20.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()));
  r.object_pos = {0, 0, 0.03, 0, 0, 0.03, 0, 0, 0.03};
  r.object_quat = {1, 0, 0, 0, q.w(), q.x(), q.y(), q.z(), q.w(), q.x(), q.y(), q.z()};
  m = dt::static_object_metrics(r, dt::default_thresholds());
  CHECK(m.rotation_error == Approx(M_PI / 6));
  CHECK(m.success == std::vector<bool>{false, true});
  // The floor of an evaluation: per split and all, in every table.
  const dt::EvalResult floor = dt::static_object_floor({&r});
  REQUIRE(floor.splits.size() == 1);
  CHECK(floor.splits[0].success_rate == std::vector<double>{0.0, 100.0});
}

TEST_CASE("a sequence that ends early is a failure and its missing frames count", "[metrics]") {
  const dt::Pose p{Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()};
  const dt::Pose off{Eigen::Vector3d(0.02, 0, 0), Eigen::Quaterniond::Identity()};
  std::vector<double> q(kDofs, 0.0);
  dt::MetricsAccumulator acc;
  for (int t = 0; t < 5; ++t) acc.add(t < 4 ? p : off, p, dt::RotationSymmetry{}, q.data(), q.data(), kDofs);
  // Tracked 5 of 20 frames, perfectly but for the last (2 cm off): the 15 missing frames keep it.
  const dt::SequenceMetrics m = acc.finish(dt::default_thresholds(), 20);
  CHECK(m.outcome == dt::Outcome::terminated);
  CHECK(m.frames == 20);
  CHECK(m.tracked_frames == 5);
  CHECK(m.translation_error == Approx(16 * 0.02 / 20));
  CHECK(m.success == std::vector<bool>{false, false});  // 1.6 cm would pass, but it ended early
  // A flung object's error is bounded; a NaN state is a divergence.
  dt::MetricsAccumulator far;
  const dt::Pose flung{Eigen::Vector3d(500, 0, 0), Eigen::Quaterniond::Identity()};
  far.add(flung, p, dt::RotationSymmetry{}, q.data(), q.data(), kDofs);
  CHECK(far.lost());
  CHECK(far.finish(dt::default_thresholds()).outcome == dt::Outcome::diverged);
  CHECK(far.finish(dt::default_thresholds()).translation_error == dt::kMaxFrameTranslationError);
  dt::MetricsAccumulator nan;
  const dt::Pose broken{Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Quaterniond::Identity()};
  nan.add(broken, p, dt::RotationSymmetry{}, q.data(), q.data(), kDofs);
  CHECK(nan.finish(dt::default_thresholds()).outcome == dt::Outcome::diverged);
  CHECK(std::isfinite(nan.finish(dt::default_thresholds()).translation_error));
  // Summaries count them by cause.
  std::vector<dt::SequenceMetrics> seqs = {m, far.finish(dt::default_thresholds())};
  for (auto& s : seqs) s.split = "S0";
  const dt::SplitMetrics split = dt::summarise("S0", seqs);
  CHECK(split.terminated == 1);
  CHECK(split.diverged == 1);
  CHECK(split.ended_early() == 2);
}

TEST_CASE("a split named 'all' (an importer's default) is one split, the summary row is then 'total'", "[metrics]") {
  dt::Reference a, b;
  a.name = "a";
  a.split = "all";
  b.name = "b";
  b.split = "S0";
  dt::SequenceMetrics ma, mb;
  ma.name = "a";
  ma.split = "all";
  ma.translation_error = 0.01;
  ma.success = {true};
  mb.name = "b";
  mb.split = "S0";
  mb.translation_error = 0.3;
  mb.success = {false};
  const std::vector<dt::SplitMetrics> rows = dt::summarise_splits({&a, &b}, {ma, mb});
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].split == "all");
  CHECK(rows[0].sequences == 1);  // that split alone, not every sequence
  CHECK(rows[0].success_rate[0] == 100.0);
  CHECK(rows[2].split == "total");
  CHECK(rows[2].sequences == 2);
  CHECK(rows[2].success_rate[0] == 50.0);
}

TEST_CASE("with early termination, eval scores a terminated sequence as a failure over its whole length", "[env]") {
  dt::Experiment e = experiment();
  e.config.env.early_termination = true;
  e.config.env.early_termination_distance = 0.05;
  const dt::ReferenceSet& set = benchmark();
  std::vector<const dt::Reference*> seqs;
  for (const dt::Reference* r : set.split("S2")) seqs.push_back(r);
  dt::ReplayController replay;  // the fingers only touch: the object stays behind, and terminates
  const dt::EvalResult result = dt::evaluate(e, set, seqs, replay);
  std::size_t terminated = 0;
  for (const dt::SequenceMetrics& m : result.sequences) {
    if (m.outcome != dt::Outcome::terminated) continue;
    ++terminated;
    CHECK(m.tracked_frames < m.frames);
    CHECK(m.frames == set.find(m.name)->frames() - 1);
    CHECK(m.success == std::vector<bool>{false, false});
    CHECK(m.episode_reward < 0);  // charged for the frames it never reached
  }
  CHECK(terminated >= 1);
  CHECK(result.splits.front().terminated == terminated);
  REQUIRE(result.floor.size() == result.splits.size());  // the floor row beside it
  std::ostringstream table;
  dt::print_metrics_table(result, table);
  CHECK_THAT(table.str(), Contains("floor") && Contains("ended"));
  CHECK_THAT(dt::metrics_json(result, e), Contains("\"floor\"") && Contains("\"terminated\""));
}

TEST_CASE("an episode that ends early is charged its last step's cost for every frame it does not reach", "[env]") {
  // Frame 10 of 100: frames 11..99 are never reached.
  CHECK(dt::early_end_charge(-0.5, 10, 100) == Approx(-0.5 * 89));
  CHECK(dt::early_end_charge(0.25, 10, 100) == 0.0);   // a gain is never multiplied
  CHECK(dt::early_end_charge(-0.5, 99, 100) == 0.0);   // the reference's end is no early end
}

TEST_CASE("train.select_by: success with ties by T_err, or the validation reward", "[learn]") {
  dt::TrainResult best;
  best.best_success = 25;
  best.best_translation_error = 0.10;
  best.best_reward = -1.0;
  CHECK(dt::better_validation("success", 31.25, 0.20, -2.0, best));   // more successes, a worse reward
  CHECK_FALSE(dt::better_validation("reward", 31.25, 0.20, -2.0, best));
  CHECK(dt::better_validation("reward", 0, 0.30, -0.9, best));        // a better reward, no success
  CHECK_FALSE(dt::better_validation("success", 0, 0.30, -0.9, best));
  CHECK(dt::better_validation("success", 25, 0.05, -3.0, best));      // a tie broken by T_err
  CHECK_FALSE(dt::better_validation("reward", 25, 0.05, std::nan(""), best));
  CHECK_THROWS_WITH(dt::parse_config("experiment: x\ntrain: {select_by: loss}\n", "x.yaml"),
                    Contains("x.yaml") && Contains("train.select_by") && Contains("reward"));
}

TEST_CASE("the training split never selects checkpoints", "[learn]") {
  CHECK_THROWS_WITH(dt::parse_config("experiment: x\ntrain: {split: train, validation_split: train}\n", "x.yaml"),
                    Contains("x.yaml") && Contains("train.validation_split") && Contains("held-out"));
  CHECK(dt::parse_config("experiment: x\n", "x.yaml").train.validation_split == "val");
}

TEST_CASE("the environment: replay tracks a reference to its end with finite metrics", "[env]") {
  const dt::Experiment e = experiment();
  const dt::ReferenceSet& set = benchmark();
  dt::TrackingEnv env(e, set);
  CHECK(env.observation_dim() == 214);
  const dt::Reference& ref = set.sequences.front();
  env.reset(0, ref);
  env.reset(1, ref, 40);  // any frame
  CHECK(env.frame(1) == 40);
  std::vector<double> actions(env.worlds() * env.dofs(), 0.0);
  std::size_t steps = 0;
  while (!env.done(0)) {
    env.step(actions.data());
    ++steps;
    for (std::size_t k = 0; k < env.observation_dim(); ++k) REQUIRE(std::isfinite(env.observations()[k]));
  }
  CHECK(steps == ref.frames() - 1);
  CHECK(env.done(1));
  const dt::SequenceMetrics m = env.metrics(0);
  CHECK(m.frames == ref.frames() - 1);
  CHECK(std::isfinite(m.translation_error));
  CHECK(m.wrist_error < 0.05);  // the stiff wrist PD follows the reference closely
}

TEST_CASE("a world that moves to another object is kept and reused, and steps as a fresh one", "[env]") {
  const dt::Experiment e = experiment();
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference* a = &set.sequences.front();
  const dt::Reference* b = nullptr;
  for (const dt::Reference& r : set.sequences)
    if (r.object_id != a->object_id && b == nullptr) b = &r;
  REQUIRE(b != nullptr);
  dt::TrackingEnv env(e, set);
  std::vector<double> actions(env.worlds() * env.dofs(), 0.0);
  env.reset(0, *a);
  env.reset(0, *b);  // a's world becomes a spare, b's is created
  const std::size_t created = env.timing().worlds_created;
  for (int round = 0; round < 3; ++round) {  // back and forth: the spares serve
    env.reset(0, *a);
    for (int k = 0; k < 5; ++k) env.step(actions.data());
    env.reset(0, *b);
  }
  CHECK(env.timing().worlds_created == created);
  // A reused world, reset, steps exactly as a world created for the reference.
  env.reset(0, *a);
  dt::TrackingEnv fresh(e, set);
  fresh.reset(0, *a);
  for (int k = 0; k < 20; ++k) {
    env.step(actions.data());
    fresh.step(actions.data());
  }
  for (std::size_t k = 0; k < env.observation_dim(); ++k) REQUIRE(env.observations()[k] == fresh.observations()[k]);
}

TEST_CASE("worlds started in interleaved halves and finished step exactly as all at once", "[env]") {
  const dt::Experiment e = experiment();
  const dt::ReferenceSet& set = benchmark();
  dt::TrackingEnv whole(e, set), halves(e, set);
  REQUIRE(whole.worlds() == 4);
  for (std::size_t w = 0; w < 4; ++w) {
    const dt::Reference& r = set.sequences[w % set.sequences.size()];
    whole.reset(w, r, 3 * w);
    halves.reset(w, r, 3 * w);
  }
  std::vector<double> actions(whole.worlds() * whole.dofs());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 15; ++k) {
    for (double& a : actions) a = u(rng);
    whole.step(actions.data());
    if (k % 2 == 0) {  // one half in flight at a time, as training steps them
      halves.start_step(actions.data(), 0, 2);
      halves.finish_steps();
      halves.start_step(actions.data(), 1, 2);
      halves.finish_steps();
    } else {  // all in flight, a stride of 3: worlds 1; 0 and 3; 2
      halves.start_step(actions.data(), 1, 3);
      halves.start_step(actions.data(), 0, 3);
      halves.start_step(actions.data(), 2, 3);
      halves.finish_steps();
    }
    for (std::size_t i = 0; i < whole.worlds() * whole.observation_dim(); ++i)
      REQUIRE(whole.observations()[i] == halves.observations()[i]);
    for (std::size_t w = 0; w < 4; ++w) REQUIRE(whole.rewards()[w] == halves.rewards()[w]);
  }
  CHECK_THROWS_WITH(halves.start_step(actions.data(), 4, 2), Contains("world 4 with stride 2 of 4 worlds"));
  CHECK_THROWS_WITH(halves.start_step(actions.data(), 0, 0), Contains("world 0 with stride 0 of 4 worlds"));
}

TEST_CASE("the observation layout names what write_observation writes, contiguously", "[env]") {
  const dt::Experiment e = experiment();
  const dt::ReferenceSet& set = benchmark();
  dt::TrackingEnv env(e, set, 1);
  const std::vector<dt::ObservationSlice> layout = dt::observation_layout(kDofs, 4, false, 8);
  std::size_t at = 0;
  std::map<std::string, dt::ObservationSlice> by_name;
  for (const dt::ObservationSlice& s : layout) {
    CHECK(s.offset == at);
    at += s.size;
    by_name[s.name] = s;
  }
  CHECK(at == dt::observation_size(kDofs, 4, false) + 8);
  CHECK(layout.back().name == "object_feature");
  CHECK(dt::observation_layout(kDofs, 4, false, 0).back().name == "time_left");
  CHECK(dt::observation_layout(kDofs, 4, true, 0).back().name == "goal_rotation");
  CHECK(dt::observation_size(kDofs, 4, true) == dt::observation_size(kDofs, 4, false) + 4);

  // The slices' meanings hold on a real observation, mid-sequence, after the hand has moved.
  const dt::Reference& ref = set.sequences.front();
  env.reset(0, ref, 20);
  std::vector<double> action(kDofs, 0.3);
  for (int k = 0; k < 5; ++k) env.step(action.data());
  const double* o = env.observations();
  const auto at_slice = [&](const char* name, std::size_t k) { return o[by_name.at(name).offset + k]; };
  for (std::size_t d = 0; d < kDofs; ++d) {
    CHECK(at_slice("delta_qpos", d) == Approx(at_slice("next_reference_qpos", d) - at_slice("hand_qpos", d)));
    CHECK(at_slice("next_reference_qpos", d) == Approx(ref.qpos(env.frame(0) + 1)[d]));
    CHECK(at_slice("previous_action", d) == Approx(0.3));
  }
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(at_slice("palm_euler", k) == at_slice("hand_qpos", 3 + k));
    CHECK(at_slice("delta_wrist_position", k) == Approx(at_slice("delta_qpos", k)));
  }
  CHECK(at_slice("time_left", 0) > 0);
  double norm = 0;
  for (std::size_t k = 0; k < 4; ++k) norm += std::pow(at_slice("object_quaternion", k), 2);
  CHECK(norm == Approx(1.0));

  // env.goal_rotation: the same observation, then the turn owed to the reference object; applied
  // to the object's orientation it gives the reference's, with w >= 0.
  dt::Experiment with = e;
  with.config.env.goal_rotation = true;
  dt::TrackingEnv env_goal(with, set, 1);
  REQUIRE(env_goal.observation_dim() == env.observation_dim() + 4);
  env_goal.reset(0, ref, 20);
  for (int k = 0; k < 5; ++k) env_goal.step(action.data());
  const double* og = env_goal.observations();
  for (std::size_t k = 0; k < env.observation_dim(); ++k) CHECK(og[k] == Approx(o[k]).margin(1e-9));
  const dt::ObservationSlice q_obj = by_name.at("object_quaternion");
  const std::size_t g = env.observation_dim();
  const Eigen::Quaterniond owed(og[g], og[g + 1], og[g + 2], og[g + 3]);
  const Eigen::Quaterniond object(og[q_obj.offset], og[q_obj.offset + 1], og[q_obj.offset + 2], og[q_obj.offset + 3]);
  CHECK(owed.w() >= 0);
  CHECK(owed.norm() == Approx(1.0));
  CHECK((owed * object).angularDistance(ref.object_pose(env_goal.frame(0) + 1).rotation) < 1e-9);
}

TEST_CASE("eval.sequences picks sequences by name instead of the splits, an unknown one is named", "[env]") {
  const dt::ReferenceSet& set = benchmark();
  dt::ExperimentConfig c;
  c.eval.splits = {"S0"};
  const std::string name = set.split("S1").front()->name;
  c.eval.sequences = {name};
  const auto chosen = dt::select_splits(set, c.eval, c.source);
  REQUIRE(chosen.size() == 1);
  CHECK(chosen[0]->name == name);
  c.eval.sequences = {"no_such_sequence"};
  CHECK_THROWS_WITH(dt::select_splits(set, c.eval, c.source), Contains("eval.sequences") && Contains("no_such_sequence"));
}

TEST_CASE("eval with replay writes per-split metrics", "[env]") {
  const dt::Experiment e = experiment();
  const dt::ReferenceSet& set = benchmark();
  std::vector<const dt::Reference*> seqs;
  for (const dt::Reference& r : set.sequences) seqs.push_back(&r);
  dt::ReplayController replay;
  const dt::EvalResult result = dt::evaluate(e, set, seqs, replay);
  CHECK(result.sequences.size() == set.sequences.size());
  REQUIRE(!result.splits.empty());
  CHECK(result.splits.back().split == "all");
  CHECK_THAT(dt::metrics_json(result, e), Contains("\"T_err_cm\""));
}

TEST_CASE("the sampling tracker improves on its baseline and writes a demonstration", "[track]") {
  dt::Experiment e = experiment("track: {samples: 16, horizon: 8, noise: 0.3, threads: 2}\n");
  e.config.env.reward.object_rotation_weight = 1.0;
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = *set.split("S0").back();  // a turn replay loses (the fingers only touch)
  dt::Experiment baseline = e;
  baseline.config.track.samples = 1;  // only candidate 0, the unperturbed plan: replay
  const dt::TrackResult replayed = dt::track_sampling(baseline, set, ref);
  const dt::TrackResult tracked = dt::track_sampling(e, set, ref);
  INFO("episode reward: replay " << replayed.demonstration.episode_reward << ", tracked "
                                 << tracked.demonstration.episode_reward);
  CHECK(tracked.demonstration.episode_reward > replayed.demonstration.episode_reward);
  CHECK(tracked.demonstration.success);
  CHECK_FALSE(replayed.demonstration.success);
  for (double a : replayed.demonstration.actions) REQUIRE(a == 0.0);
  const dt::Demonstration& d = tracked.demonstration;
  CHECK(d.rewards.size() == ref.frames() - 1);
  CHECK(d.actions.size() == d.rewards.size() * ref.dofs);
  for (double a : d.actions) REQUIRE(std::abs(a) <= 1.0);
  const std::string path = temp("dextrack_demos.h5");
  dt::write_demonstrations(path, set.hand, set.dof_names, {d});
  CHECK(std::filesystem::file_size(path) > 1000);
  // Deterministic for a seed.
  CHECK(dt::track_sampling(e, set, ref).demonstration.actions == d.actions);
}

TEST_CASE("replaying a demonstration's targets reproduces its result, offset fingers change it", "[track]") {
  dt::Experiment e = experiment("track: {samples: 16, horizon: 8, noise: 0.3, threads: 2}\n");
  e.config.env.reward.object_rotation_weight = 1.0;
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = *set.split("S0").back();  // tracked (the test above); replay fails it
  dt::DemonstrationSet demos;
  demos.by_reference[ref.name] = dt::track_sampling(e, set, ref).demonstration;
  const dt::Demonstration& d = demos.by_reference.at(ref.name);
  REQUIRE(d.success);
  const std::vector<const dt::Reference*> chosen = dt::demonstrated({set.split("S0").front(), &ref}, demos);
  REQUIRE(chosen == std::vector<const dt::Reference*>{&ref});
  dt::ReplayController demonstration("demonstration");
  const auto replayed = [&](double offset) {
    const dt::Baselines b = dt::demonstration_baselines(chosen, demos, offset, 1);
    return dt::evaluate(e, set, chosen, demonstration, false, false, &b).sequences.at(0);
  };
  const dt::SequenceMetrics same = replayed(0.0);
  CHECK(same.success == d.metrics.success);
  CHECK_THAT(same.translation_error, Catch::WithinAbs(d.metrics.translation_error, 1e-9));
  CHECK_THAT(same.rotation_error, Catch::WithinAbs(d.metrics.rotation_error, 1e-9));
  const dt::SequenceMetrics offset = replayed(0.3);
  CHECK(std::abs(offset.translation_error - same.translation_error) > 1e-6);
  dt::Demonstration longer = d;
  longer.rewards.resize(ref.frames() + 1);
  dt::DemonstrationSet bad;
  bad.by_reference[ref.name] = longer;
  CHECK_THROWS_WITH(dt::demonstration_baselines(chosen, bad), Contains(ref.name) && Contains("control steps"));
}

TEST_CASE("robust scoring rolls every candidate out 1 + robust_draws times, deterministically, warm_start off plans afresh", "[track]") {
  dt::Experiment e = experiment("track: {samples: 8, horizon: 4, noise: 0.3, threads: 2}\n");
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = *set.split("S0").back();
  const std::size_t T = ref.frames(), substeps = e.scene.substeps;
  long planned = 0;  // candidate rollout steps of one draw over the whole reference
  for (std::size_t t = 0; t + 1 < T; ++t) planned += static_cast<long>(8 * std::min<std::size_t>(4, T - 1 - t) * substeps);
  const long own = static_cast<long>((T - 1) * substeps);  // the demonstration's own steps
  const dt::TrackResult plain = dt::track_sampling(e, set, ref);
  e.config.track.robust_draws = 2;
  const dt::TrackResult robust = dt::track_sampling(e, set, ref);
  CHECK(plain.physics_steps == own + planned);
  CHECK(robust.physics_steps == own + 3 * planned);
  CHECK(robust.demonstration.actions != plain.demonstration.actions);  // the offsets change the scores
  CHECK(dt::track_sampling(e, set, ref).demonstration.actions == robust.demonstration.actions);
  e.config.track.robust_draws = 0;
  e.config.track.warm_start = false;  // a fresh plan each step: the same sampling, other actions
  const dt::TrackResult fresh = dt::track_sampling(e, set, ref);
  CHECK(fresh.physics_steps == own + planned);
  CHECK(fresh.demonstration.actions != plain.demonstration.actions);
}

TEST_CASE("the sampling tracker's restarts keep the best try and stop at a success", "[track]") {
  dt::Experiment e = experiment("track: {samples: 4, horizon: 4, noise: 0.3, threads: 2}\n");
  e.config.env.reward.object_rotation_weight = 1.0;
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = *set.split("S1").front();
  const dt::TrackResult once = dt::track_sampling(e, set, ref);
  e.config.track.restarts = 3;
  const dt::TrackResult tries = dt::track_sampling(e, set, ref);
  INFO("one try: reward " << once.demonstration.episode_reward << (once.demonstration.success ? " (success)" : "")
                          << "; three: " << tries.demonstration.episode_reward);
  if (once.demonstration.success) {  // the first try is kept, and no other is made
    CHECK(tries.demonstration.actions == once.demonstration.actions);
    CHECK(tries.physics_steps == once.physics_steps);
  } else {
    CHECK_FALSE(dt::better_demonstration(once.demonstration, tries.demonstration));
    CHECK(tries.physics_steps > once.physics_steps);  // the other tries were made and count
    CHECK(tries.demonstration.wall_s >= once.demonstration.wall_s);
  }
  // The first try is the single one: restarts do not change a run that succeeds at once.
  e.config.track.samples = 16;
  e.config.track.horizon = 8;
  const dt::Reference& easy = *set.split("S0").back();  // tracked at once (the test above)
  const dt::Demonstration first = dt::track_sampling(e, set, easy).demonstration;
  e.config.track.restarts = 1;
  const dt::Demonstration single = dt::track_sampling(e, set, easy).demonstration;
  REQUIRE(single.success);
  CHECK(single.actions == first.actions);
}

TEST_CASE("action roughness: white noise is sqrt(2), a constant 0, a ramp small", "[track]") {
  dt::Demonstration d;
  d.dofs = 2;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.2);
  for (int i = 0; i < 20000; ++i) d.actions.push_back(gauss(rng));
  CHECK(dt::action_roughness(d) == Approx(std::sqrt(2.0)).epsilon(0.03));
  d.actions.assign(200, 0.5);
  CHECK(dt::action_roughness(d) == 0.0);
  d.actions.clear();
  for (int t = 0; t < 100; ++t) d.actions.insert(d.actions.end(), {0.01 * t, -0.01 * t});
  CHECK(dt::action_roughness(d) < 0.05);
  d.actions.assign(200, 0.0);
  CHECK(dt::action_roughness(d) == 0.0);
}

TEST_CASE("the sampling tracker's knots and refinements make smoother actions", "[track]") {
  dt::Experiment e = experiment("track: {samples: 16, horizon: 8, noise: 0.3, threads: 2}\n");
  e.config.env.reward.object_rotation_weight = 1.0;
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = *set.split("S0").back();
  const double per_step = dt::action_roughness(dt::track_sampling(e, set, ref).demonstration);
  e.config.track.knots = 3;
  e.config.track.refinements = 2;
  const double smooth = dt::action_roughness(dt::track_sampling(e, set, ref).demonstration);
  INFO("action change/RMS: per-step noise " << per_step << ", 3 knots and 2 refinements " << smooth);
  CHECK(per_step > 1.2);
  CHECK(smooth < 0.8 * per_step);
}

TEST_CASE("retargeting round trip: robot keypoints back to joints, for every hand", "[retarget]") {
  for (const std::string& hand : dt::test::host().names_of_kind(DT_KIND_HAND)) {
    INFO(hand);
    const dt::Experiment e = experiment("plugins: {hand: " + hand + "}\n",
                                        "{seed: 5, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1,"
                                        " instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}");
    const dt::ReferenceSet set = dt::generate_benchmark(e);
    const dt::Reference& ref = set.sequences.front();
    dt::RetargetOptions options;
    options.smoothness = 1e-4;
    options.max_iterations = 100;
    options.penetration = 0;  // kinematics only: a generated target may press a link into the table
    dt::Retargeter retargeter(e.scene, e.hand, options);
    std::vector<double> keypoints(ref.frames() * 63, 0.0);
    for (std::size_t t = 0; t < ref.frames(); ++t) {
      const std::vector<double> p = retargeter.robot_keypoints(ref.qpos(t));
      for (std::size_t j = 0; j < retargeter.correspondences(); ++j)
        for (int c = 0; c < 3; ++c)
          keypoints[63 * t + 3 * static_cast<std::size_t>(retargeter.keypoint_indices()[j]) + static_cast<std::size_t>(c)] =
              p[3 * j + static_cast<std::size_t>(c)];
    }
    const std::vector<double> start(ref.qpos(0), ref.qpos(0) + ref.dofs);
    const dt::RetargetResult r = retargeter.solve(keypoints, start);
    std::vector<double> residuals = r.residuals;
    std::sort(residuals.begin(), residuals.end());
    const double median = residuals[residuals.size() / 2], worst = residuals.back();
    double wrist = 0;
    for (std::size_t t = 0; t < ref.frames(); ++t)
      for (int d = 0; d < 3; ++d) wrist = std::max(wrist, std::abs(r.qpos[t * 22 + static_cast<std::size_t>(d)] - ref.qpos(t)[d]));
    INFO("keypoint residual median " << 1000 * median << " mm, worst " << 1000 * worst << " mm, wrist " << 1000 * wrist
                                     << " mm, " << ref.frames() / r.seconds << " frames/s");
    CHECK(median < 1e-3);
    CHECK(worst < 5e-3);
    CHECK(wrist < 5e-3);
  }
}

TEST_CASE("object distance fields: primitives, a composite, a convex mesh, and their derivatives", "[retarget]") {
  const auto part = [](int type, Eigen::Vector3d size, Eigen::Vector3d at = Eigen::Vector3d::Zero()) {
    dt::ObjectPart p;
    p.type = type;
    p.size = size;
    p.pose.position = at;
    return p;
  };
  const auto distance = [](const dt::ObjectModel& o, double x, double y, double z) {
    return dt::ObjectSdf(o)(Eigen::Vector3d(x, y, z));
  };
  dt::ObjectModel sphere, box, capsule, cylinder, tool, cube;
  sphere.parts = {part(DT_GEOM_SPHERE, {0.05, 0, 0})};
  CHECK(distance(sphere, 0.1, 0, 0) == Approx(0.05));
  CHECK(distance(sphere, 0, 0.01, 0) == Approx(-0.04));
  box.parts = {part(DT_GEOM_BOX, {0.02, 0.03, 0.04}, {0.1, 0, 0})};
  CHECK(distance(box, 0.1, 0, 0) == Approx(-0.02));
  CHECK(distance(box, 0.15, 0, 0) == Approx(0.03));
  CHECK(distance(box, 0.13, 0.04, 0) == Approx(std::sqrt(2) * 0.01));
  capsule.parts = {part(DT_GEOM_CAPSULE, {0.01, 0.05, 0})};
  CHECK(distance(capsule, 0, 0, 0.08) == Approx(0.02));
  CHECK(distance(capsule, 0.03, 0, 0.04) == Approx(0.02));
  cylinder.parts = {part(DT_GEOM_CYLINDER, {0.02, 0.05, 0})};
  CHECK(distance(cylinder, 0, 0, 0.06) == Approx(0.01));
  CHECK(distance(cylinder, 0.03, 0, 0) == Approx(0.01));
  CHECK(distance(cylinder, 0, 0, 0) == Approx(-0.02));
  tool.parts = {part(DT_GEOM_CYLINDER, {0.01, 0.05, 0}), part(DT_GEOM_SPHERE, {0.03, 0, 0}, {0, 0, 0.08})};
  CHECK(distance(tool, 0, 0, 0.08) == Approx(-0.03));  // the union: inside the head
  CHECK(distance(tool, 0.02, 0, 0) == Approx(0.01));   // beside the handle
  for (double x : {-0.03, 0.03})
    for (double y : {-0.03, 0.03})
      for (double z : {-0.03, 0.03}) cube.mesh_vertices.insert(cube.mesh_vertices.end(), {x, y, z});
  cube.mesh_faces = {0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3};
  CHECK(distance(cube, 0, 0, 0) == Approx(-0.03));
  CHECK(distance(cube, 0.05, 0, 0) == Approx(0.02));
  CHECK(distance(cube, 0, -0.01, 0) == Approx(-0.02));
  // Through Ceres' Jets: the gradient outside the box's +x face is +x.
  using Jet = ceres::Jet<double, 3>;
  const Eigen::Matrix<Jet, 3, 1> p(Jet(0.15, 0), Jet(0.0, 1), Jet(0.01, 2));
  const Jet d = dt::ObjectSdf(box)(p);
  CHECK(d.a == Approx(0.03));
  CHECK(d.v[0] == Approx(1.0));
  CHECK(d.v[1] == Approx(0.0).margin(1e-9));
}

TEST_CASE("the penetration term keeps the robot's keypoint links out of the object", "[retarget]") {
  const dt::Experiment e = experiment("", "{seed: 5, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1,"
                                          " instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}");
  const dt::ReferenceSet set = dt::generate_benchmark(e);
  const dt::Reference& ref = set.sequences.front();
  dt::RetargetOptions options;
  options.penetration = 0;
  const dt::Retargeter free(e.scene, e.hand, options);
  // Human keypoints on the robot's own links, 20 frames of the grasp; a sphere that swallows the
  // index fingertip (keypoint 8), 6 mm below it, and nothing else.
  const std::size_t first = 60, frames = 20;
  std::vector<double> keypoints(frames * 63, 0.0), position, quaternion;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  for (std::size_t t = 0; t < frames; ++t) {
    const std::vector<double> p = free.robot_keypoints(ref.qpos(first + t));
    for (std::size_t j = 0; j < free.correspondences(); ++j) {
      const std::size_t k = static_cast<std::size_t>(free.keypoint_indices()[j]);
      for (std::size_t c = 0; c < 3; ++c) keypoints[63 * t + 3 * k + c] = p[3 * j + c];
      if (k == 8 && t == 0) tip = Eigen::Vector3d(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
    }
  }
  tip.z() -= 0.006;  // off centre, where the distance field has a gradient
  for (std::size_t t = 0; t < frames; ++t) {
    position.insert(position.end(), {tip.x(), tip.y(), tip.z()});
    quaternion.insert(quaternion.end(), {1.0, 0.0, 0.0, 0.0});
  }
  const dt::ObjectSdf sdf(ball(0.015));
  const dt::RetargetObject object{&sdf, position.data(), quaternion.data()};
  const std::vector<double> start(ref.qpos(first), ref.qpos(first) + ref.dofs);
  const dt::RetargetResult without = free.solve(keypoints, start, object);
  options.penetration = 100;
  const dt::RetargetResult with = dt::Retargeter(e.scene, e.hand, options).solve(keypoints, start, object);
  const double before = *std::max_element(without.penetration.begin(), without.penetration.end());
  const double after = *std::max_element(with.penetration.begin(), with.penetration.end());
  INFO("deepest keypoint link inside the ball: " << 1000 * before << " mm without the term, " << 1000 * after
                                                  << " mm with it");
  CHECK(before > 0.005);
  CHECK(after < 0.3 * before);
}

TEST_CASE("squeeze targets drive a touching finger into the object, the wrist and untouched frames stay", "[retarget]") {
  const dt::Experiment e = experiment("", "{seed: 5, train: 0, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1,"
                                          " instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}");
  const dt::ReferenceSet set = dt::generate_benchmark(e);
  const dt::Reference& ref = set.sequences.front();
  const dt::Retargeter hand(e.scene, e.hand);
  // Two frames of one posture: in the first a ball just touches the index fingertip (1 mm in,
  // found by bisection along -z), in the second it lies a metre away.
  const std::size_t D = ref.dofs;
  std::vector<double> qpos(ref.qpos(60), ref.qpos(60) + D);
  qpos.insert(qpos.end(), ref.qpos(60), ref.qpos(60) + D);
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  const std::vector<double> p = hand.robot_keypoints(qpos.data());
  for (std::size_t j = 0; j < hand.correspondences(); ++j)
    if (hand.keypoint_indices()[j] == 8) tip = Eigen::Vector3d(p[3 * j], p[3 * j + 1], p[3 * j + 2]);
  const dt::ObjectSdf sdf(ball(0.02));
  const auto depth_at = [&](const double* q, double below) {
    return hand.deepest_penetration(q, sdf, Eigen::Matrix3d::Identity(), tip - Eigen::Vector3d(0, 0, below));
  };
  double lo = 0.0, hi = 0.1;  // depth_at(lo) > 1 mm > depth_at(hi)
  for (int k = 0; k < 40; ++k) ((depth_at(qpos.data(), 0.5 * (lo + hi)) > 0.001) ? lo : hi) = 0.5 * (lo + hi);
  const Eigen::Vector3d centre = tip - Eigen::Vector3d(0, 0, hi);
  const std::vector<double> position = {centre.x(), centre.y(), centre.z(), centre.x() + 1.0, centre.y(), centre.z()};
  const std::vector<double> quaternion = {1, 0, 0, 0, 1, 0, 0, 0};
  const std::vector<double> out =
      hand.squeeze_targets(qpos, dt::RetargetObject{&sdf, position.data(), quaternion.data()}, 0.01, 0.004);
  REQUIRE(out.size() == qpos.size());
  const double before = depth_at(qpos.data(), hi), after = depth_at(out.data(), hi);
  INFO("deepest finger sphere inside the ball: " << 1000 * before << " mm at the reference, " << 1000 * after
                                                  << " mm at the squeeze targets");
  CHECK(before == Approx(0.001).margin(2e-4));
  CHECK(after > 0.006);
  for (std::size_t d = 0; d < 6; ++d) CHECK(out[d] == qpos[d]);  // the wrist is held
  for (std::size_t d = 0; d < D; ++d) CHECK(out[D + d] == qpos[D + d]);  // nothing touches: unchanged
}

TEST_CASE("the synthetic human hand: adult proportions, rigid bones, digits on the object, retargets onto every hand",
          "[human]") {
  double lifted_off_any = 0;  // the largest gap without the contact term, over the hands
  for (const std::string& hand : dt::test::host().names_of_kind(DT_KIND_HAND)) {
    INFO(hand);
    const dt::Experiment e = experiment("plugins: {hand: " + hand + "}\n",
                                        "{seed: 5, train: 0, s0: 2, s1: 0, s2: 0, s3: 0, instances_seen: 1,"
                                        " instances_novel: 1, frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}");
    const dt::ReferenceSet robot = dt::generate_benchmark(e);
    const dt::ReferenceSet human = dt::human_references(e, robot);
    REQUIRE(human.hand == dt::kHumanHand);
    REQUIRE(human.sequences.size() == robot.sequences.size());
    CHECK(dt::human_hand_length() == Approx(0.187).margin(0.01));
    for (std::size_t i = 0; i < human.sequences.size(); ++i) {
      const dt::Reference& h = human.sequences[i];
      const dt::Reference& r = robot.sequences[i];
      REQUIRE(h.frames() == r.frames());
      CHECK(h.object_pos == r.object_pos);
      const auto kp = [&](std::size_t t, int k) {
        const double* p = h.mano.data() + 63 * t + 3 * static_cast<std::size_t>(k);
        return Eigen::Vector3d(p[0], p[1], p[2]);
      };
      // Bones keep their lengths in every frame (a skeleton, not a cloud of points).
      for (int k : {2, 7, 11, 18}) {
        const int parent = (k - 1) % 4 == 0 ? 0 : k - 1;
        const double length = (kp(0, k) - kp(0, parent)).norm();
        for (std::size_t t = 0; t < h.frames(); t += 9) REQUIRE((kp(t, k) - kp(t, parent)).norm() == Approx(length));
      }
      CHECK(dt::human_middle_finger_length(h) == Approx(dt::human_hand_length()));
      // At the last frame (grasped) the fingertips are near the object's surface, at the first
      // (approach, open hand) further away.
      const dt::ObjectSdf sdf(robot.object(r.object_id));
      const auto surface = [&](std::size_t t, int k) {
        const Eigen::Quaterniond q(h.object_quat[4 * t], h.object_quat[4 * t + 1], h.object_quat[4 * t + 2],
                                   h.object_quat[4 * t + 3]);
        const Eigen::Vector3d o(h.object_pos[3 * t], h.object_pos[3 * t + 1], h.object_pos[3 * t + 2]);
        return sdf(Eigen::Vector3d(q.conjugate() * (kp(t, k) - o)));
      };
      int touching = 0;
      for (int k : {4, 8, 12, 16, 20}) touching += surface(h.frames() - 1, k) < 0.02;
      CHECK(touching >= 2);
      CHECK(surface(0, 8) > surface(h.frames() - 1, 8));
    }
    // Retargeted back onto the robot hand (auto scale): keypoints and penetration stay small.
    std::vector<dt::RetargetReport> reports;
    dt::RetargetOptions options;
    options.scale = 0;
    const dt::ReferenceSet back = dt::retarget_references(e, human, options, &reports);
    REQUIRE(back.sequences.size() == human.sequences.size());
    for (const dt::RetargetReport& rep : reports) {
      double tips = 0;
      int n = 0;
      for (const auto& [k, v] : rep.median_residual)
        if (k == 4 || k == 8 || k == 12 || k == 16) tips += v, ++n;
      INFO(rep.sequence << ": scale " << rep.scale << ", median fingertip residual " << 1000 * tips / n
                        << " mm, deepest penetration " << 1000 * rep.max_penetration << " mm, "
                        << rep.frames / rep.seconds << " frames/s");
      CHECK(rep.scale > 1.0);
      CHECK(tips / n < 0.03);
      CHECK(rep.max_penetration < 0.01);
    }
    // Grasped (the last frame), with the contact term the robot's hand touches what the human's
    // holds; without it (the default) the scaled keypoints lift it off.
    const dt::ReferenceSet lifted = back;
    options.contact = 100;
    std::vector<dt::RetargetReport> touching_reports;
    const dt::ReferenceSet touching = dt::retarget_references(e, human, options, &touching_reports);
    for (const dt::RetargetReport& rep : touching_reports) {
      double tips = 0;
      int n = 0;
      for (const auto& [k, v] : rep.median_residual)
        if (k == 4 || k == 8 || k == 12 || k == 16) tips += v, ++n;
      INFO(rep.sequence << " with the contact term: median fingertip residual " << 1000 * tips / n
                        << " mm, deepest penetration " << 1000 * rep.max_penetration << " mm");
      CHECK(tips / n < 0.04);  // it trades the scaled keypoints' 1-3 cm past the object for touching it
      CHECK(rep.max_penetration < 0.01);
    }
    const dt::Retargeter fk(e.scene, e.hand);
    double lifted_off = 0;  // the largest gap without the term
    for (std::size_t i = 0; i < human.sequences.size(); ++i) {
      const dt::Reference& h = human.sequences[i];
      const std::size_t t = h.frames() - 1;
      const dt::ObjectSdf sdf(human.object(h.object_id));
      const Eigen::Matrix3d to_object =
          Eigen::Quaterniond(h.object_quat[4 * t], h.object_quat[4 * t + 1], h.object_quat[4 * t + 2], h.object_quat[4 * t + 3])
              .conjugate()
              .toRotationMatrix();
      const Eigen::Vector3d o(h.object_pos[3 * t], h.object_pos[3 * t + 1], h.object_pos[3 * t + 2]);
      const double with = fk.surface_gap(touching.sequences[i].qpos(t), sdf, to_object, o);
      const double without = fk.surface_gap(lifted.sequences[i].qpos(t), sdf, to_object, o);
      INFO(h.name << ": the hand's closest geometry " << 1000 * with << " mm from the object with the contact term, "
                  << 1000 * without << " mm without it");
      CHECK(std::abs(with) < 0.003);
      lifted_off = std::max(lifted_off, without);
    }
    lifted_off_any = std::max(lifted_off_any, lifted_off);
  }
  CHECK(lifted_off_any > 0.01);  // the Allegro's scale (1.2-1.3) lifts its fingers 1.6-3.2 cm off
}

TEST_CASE("reference perturbations do what they say and stay within the limits", "[robustness]") {
  const dt::Experiment e = experiment();
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = set.sequences.front();
  const std::vector<double> lower = e.scene.dof_lower(), upper = e.scene.dof_upper();
  const dt::ReferenceSet offset = dt::perturb(set, "offset", 0.03, 1, e.scene, e.hand.palm_normal);
  CHECK(offset.sequences.front().qpos(5)[0] == Approx(ref.qpos(5)[0] + 0.03));
  CHECK(offset.sequences.front().qpos(5)[7] == ref.qpos(5)[7]);
  const dt::ReferenceSet jitter = dt::perturb(set, "jitter", 0.01, 1, e.scene, e.hand.palm_normal);
  CHECK(jitter.sequences.front().hand_qpos != ref.hand_qpos);
  CHECK(dt::perturb(set, "jitter", 0.01, 1, e.scene, e.hand.palm_normal).sequences.front().hand_qpos ==
        jitter.sequences.front().hand_qpos);  // deterministic
  const dt::ReferenceSet outliers = dt::perturb(set, "outliers", 1.0, 1, e.scene, e.hand.palm_normal);
  for (std::size_t t = 0; t < ref.frames(); ++t)
    for (std::size_t d = 0; d < ref.dofs; ++d) {
      const double v = outliers.sequences.front().qpos(t)[d];
      REQUIRE(v >= lower[d]);
      REQUIRE(v <= upper[d]);
    }
  const dt::ReferenceSet pushed = dt::perturb(set, "penetration", 0.01, 1, e.scene, e.hand.palm_normal);
  const double* a = pushed.sequences.front().qpos(60);
  const double* b = ref.qpos(60);
  CHECK(std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) + std::pow(a[2] - b[2], 2)) == Approx(0.01));
  CHECK(a[2] < b[2]);  // palm down: pushed towards the table
  CHECK(dt::perturb(set, "jitter", 0.0, 1, e.scene, e.hand.palm_normal).sequences.front().hand_qpos == ref.hand_qpos);
}

// --- learning: demonstrations on disk, checkpoints, the training loop ----------------------------

namespace {

dt::Experiment learning_experiment(const std::string& extra = "") {
  return experiment(
      "learner: {options: {hidden: '16,16', minibatch: 64, mini_epochs: 2, threads: 1}}\n"
      "train: {iterations: 3, horizon: 8, eval_every: 2, checkpoint_every: 1, validation_split: S0,"
      " validation_count: 1, demonstration_threshold: -1000000}\n" + extra);
}

}  // namespace

TEST_CASE("TensorBoard events: CRC-32C's check value, one framed scalar record by hand", "[data]") {
  CHECK(dt::crc32c("123456789", 9) == 0xe3069283u);  // the CRC-32C catalogue's check value
  dt::EventFile events(1.5);
  const std::size_t first = events.bytes().size();
  CHECK(first == 12 + (1 + 8 + 2 + 13) + 4);  // framing + wall_time + file_version "brain.Event:2"
  events.scalar(300, 2.0, "a/b", 0.25f);
  const std::string record = events.bytes().substr(first);
  uint64_t length = 0;
  std::memcpy(&length, record.data(), 8);
  // wall_time 9 + step (tag, varint 300 = 2 bytes) 3 + summary (tag, len) 2 + value (tag, len) 2 +
  // tag (tag, len, "a/b") 5 + simple_value 5
  CHECK(length == 26);
  CHECK(record.size() == 12 + length + 4);
  const std::string body = record.substr(12, length);
  CHECK(body.substr(9, 3) == std::string("\x10\xac\x02", 3));
  float value = 0;
  std::memcpy(&value, body.data() + body.size() - 4, 4);
  CHECK(value == 0.25f);
}

TEST_CASE("demonstrations read back as written, a wrong file is refused by name", "[learn]") {
  const dt::ReferenceSet& set = benchmark();
  dt::Experiment e = experiment("track: {samples: 4, horizon: 2, threads: 2}\n");
  const dt::Demonstration d = dt::track_sampling(e, set, *set.split("S0").front()).demonstration;
  const std::string path = temp("dextrack_demos_roundtrip.h5");
  dt::write_demonstrations(path, set.hand, set.dof_names, {d});
  const dt::DemonstrationSet read = dt::read_demonstrations(path);
  REQUIRE(read.by_reference.count(d.reference) == 1);
  const dt::Demonstration& r = read.by_reference.at(d.reference);
  CHECK(r.targets == d.targets);
  CHECK(r.actions == d.actions);
  CHECK(r.episode_reward == d.episode_reward);
  CHECK(r.tracker == "sampling");
  CHECK_THROWS_WITH(dt::read_demonstrations(temp("no_such_demos.h5")), Contains("no such demonstrations file"));
  dt::write_references(temp("refs_not_demos.h5"), set);
  CHECK_THROWS_WITH(dt::read_demonstrations(temp("refs_not_demos.h5")), Contains("expected 'dextrack.demonstrations'"));
}

TEST_CASE("checkpoints load back bit-exactly, truncated, corrupt and foreign files are refused", "[learn]") {
  const dt::Experiment e = learning_experiment();
  const std::size_t O = dt::observation_size(kDofs, 4, false);
  auto learner = dt::make_learner(e, O, kDofs);
  const std::string path = temp("dextrack_test.ckpt");
  dt::write_checkpoint(path, *learner, dt::checkpoint_metadata(*learner, 1));
  auto loaded = dt::load_policy(e, path, O, kDofs);
  std::vector<double> obs(3 * O, 0.1), a(3 * kDofs), b(3 * kDofs);
  for (std::size_t i = 0; i < obs.size(); ++i) obs[i] = std::sin(0.37 * static_cast<double>(i));
  learner->act(obs.data(), 3, true, a.data());
  loaded->act(obs.data(), 3, true, b.data());
  CHECK(a == b);

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(temp(name), std::ios::binary) << content;
    return temp(name);
  };
  CHECK_THROWS_WITH(dt::load_policy(e, write("t.ckpt", bytes.substr(0, bytes.size() / 2)), O, kDofs),
                    Contains("truncated"));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x5a;
  CHECK_THROWS_WITH(dt::load_policy(e, write("c.ckpt", flipped), O, kDofs), Contains("checksum mismatch"));
  CHECK_THROWS_WITH(dt::load_policy(e, write("f.ckpt", "hello"), O, kDofs), Contains("not a dextrack checkpoint"));
  // A forged length that would wrap the reader's position (found by fuzz_checkpoint under UBSan).
  const std::size_t length_at = bytes.find('\n') + 1;  // the metadata length follows the magic line
  for (const uint64_t forged : {~uint64_t{0} - 3, ~uint64_t{0}}) {
    std::string huge = bytes;
    std::memcpy(&huge[length_at], &forged, 8);
    CHECK_THROWS_WITH(dt::load_policy(e, write("h.ckpt", huge), O, kDofs), Contains("truncated (ends inside the metadata)"));
  }
  CHECK_THROWS_WITH(dt::load_policy(e, path, O + 1, kDofs), Contains("observations"));
  CHECK_THROWS_WITH(dt::load_policy(e, temp("none.ckpt"), O, kDofs), Contains("cannot open"));
}

TEST_CASE("training writes its log and checkpoints, imitates demonstrations and resumes", "[learn]") {
  const dt::ReferenceSet& set = benchmark();
  const dt::Experiment e = learning_experiment("track: {samples: 4, horizon: 2, threads: 2}\n");
  const dt::Reference& ref = *set.split("train").front();
  dt::DemonstrationSet demos;
  demos.by_reference[ref.name] = dt::track_sampling(e, set, ref).demonstration;
  const std::string dir = temp("dextrack_train_test");
  std::filesystem::remove_all(dir);
  dt::TrainRun run;
  run.references = dt::training_references(e.config.train, e.config.source, set);
  run.validation = dt::validation_references(e.config.train, e.config.source, set);
  run.demonstrations = &demos;
  run.run_dir = dir;
  run.show_progress = false;
  const dt::TrainResult first = dt::train_policy(e, set, run);
  CHECK(first.iterations == 3);
  CHECK(first.transitions == 3 * 4 * 8);
  CHECK(first.supervised_references == 1);
  CHECK(std::filesystem::exists(dir + "/best.ckpt"));
  auto rows = [&] {
    std::ifstream in(dir + "/train.csv");
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  };
  REQUIRE(rows().size() == 4);  // header + 3 iterations
  CHECK_THAT(rows()[0], Contains("imitation_loss"));
  // Some iteration had a world on the demonstrated reference: a nonzero imitation loss.
  bool imitated = false;
  for (std::size_t i = 1; i < rows().size(); ++i) {
    std::stringstream s(rows()[i]);
    std::string field;
    for (int k = 0; k <= 12; ++k) std::getline(s, field, ',');
    imitated = imitated || std::stod(field) > 0;
  }
  CHECK(imitated);
  // --resume continues at iteration 3 and keeps the log.
  run.resume = true;
  run.iterations = 5;
  const dt::TrainResult resumed = dt::train_policy(e, set, run);
  CHECK(resumed.iterations == 5);
  CHECK(resumed.transitions == 5 * 4 * 8);
  CHECK(rows().size() == 6);
  // The best checkpoint drives the environment as a controller.
  auto learner = dt::load_policy(e, dir + "/best.ckpt", dt::observation_size(kDofs, 4, false), kDofs);
  dt::PolicyController controller(*learner);
  const dt::Demonstration rollout = dt::rollout_demonstration(e, set, ref, controller);
  CHECK(rollout.rewards.size() == ref.frames() - 1);
  for (double a : rollout.actions) REQUIRE(std::abs(a) <= 1.0);
}

TEST_CASE("training with one environment thread or two gives the same policy", "[learn]") {
  const dt::ReferenceSet& set = benchmark();
  std::vector<double> probe;
  for (unsigned threads : {1u, 2u}) {
    dt::Experiment e = learning_experiment();
    e.config.env.threads = threads;
    const std::string dir = temp("dextrack_train_threads_" + std::to_string(threads));
    std::filesystem::remove_all(dir);
    dt::TrainRun run;
    run.references = dt::training_references(e.config.train, e.config.source, set);
    run.run_dir = dir;
    run.show_progress = false;
    const dt::TrainResult r = dt::train_policy(e, set, run);
    CHECK(r.act_s > 0);
    CHECK(r.act_s < r.learner_s);
    // The trained policy's deterministic actions on one observation of every training reference.
    auto learner = dt::load_policy(e, dir + "/last.ckpt", dt::observation_size(kDofs, 4, false), kDofs);
    dt::TrackingEnv env(e, set, 1);
    std::vector<double> actions(kDofs);
    std::vector<double> seen;
    for (const dt::Reference* ref : run.references) {
      env.reset(0, *ref, 5);
      learner->act(env.observations(), 1, true, actions.data(), nullptr, nullptr, nullptr);
      seen.insert(seen.end(), actions.begin(), actions.end());
    }
    if (probe.empty()) {
      probe = seen;
    } else {
      REQUIRE(seen.size() == probe.size());
      for (std::size_t i = 0; i < seen.size(); ++i) REQUIRE(seen[i] == probe[i]);
    }
  }
}

TEST_CASE("train.dagger_labels: the sampling planner labels states of the policy's own rollout, deterministically",
          "[learn]") {
  const dt::ReferenceSet& set = benchmark();
  const auto imitation_losses = [&](unsigned labels, unsigned kept_worlds = 0) {
    dt::Experiment e = learning_experiment("track: {samples: 4, horizon: 2, threads: 1}\n");
    e.config.train.dagger_labels = labels;
    e.config.train.dagger_worlds = kept_worlds;
    dt::TrainRun run;
    run.references = dt::training_references(e.config.train, e.config.source, set);
    run.validation = dt::validation_references(e.config.train, e.config.source, set);
    run.run_dir = temp("dextrack_dagger_test");
    run.show_progress = false;
    std::filesystem::remove_all(run.run_dir);
    const dt::TrainResult r = dt::train_policy(e, set, run);
    CHECK(r.supervised_references == 0);  // no demonstration: every label is the planner's
    std::ifstream in(run.run_dir + "/train.csv");
    std::vector<double> losses;
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::stringstream row(line);
      std::string field;
      for (int k = 0; k <= 12; ++k) std::getline(row, field, ',');
      losses.push_back(std::stod(field));
    }
    return losses;
  };
  const std::vector<double> off = imitation_losses(0), on = imitation_losses(6);
  REQUIRE(on.size() == 3);
  for (double l : off) CHECK(l == 0.0);
  for (double l : on) {
    CHECK(std::isfinite(l));
    CHECK(l > 0.0);  // the untrained policy's mean (0) is not the planner's action
  }
  CHECK(imitation_losses(6) == on);
  // train.dagger_worlds: every step of the first world relabelled by the plan kept from its
  // previous step; as deterministic, and other labels than fresh plans give.
  const std::vector<double> kept = imitation_losses(0, 1);
  REQUIRE(kept.size() == 3);
  for (double l : kept) {
    CHECK(std::isfinite(l));
    CHECK(l > 0.0);
  }
  CHECK(imitation_losses(0, 1) == kept);
  CHECK(kept != on);
}

TEST_CASE("the sampling planner's plan can be kept and restored, a plan of the wrong size is refused", "[learn]") {
  dt::Experiment e = learning_experiment("track: {samples: 4, horizon: 3, threads: 1}\n");
  const dt::ReferenceSet& set = benchmark();
  dt::TrackingEnv env(e, set, 1);
  dt::SamplingPlanner planner(e.config.track, env.control_step(), e.scene.substeps, kDofs, env.fingertips());
  std::vector<double> plan(3 * kDofs);
  for (std::size_t i = 0; i < plan.size(); ++i) plan[i] = 0.01 * static_cast<double>(i % 7);
  planner.set_plan(plan);
  CHECK(planner.plan() == plan);
  planner.shift();  // the second step's actions come first, zeros at the end
  CHECK(planner.first_action()[1] == plan[kDofs + 1]);
  CHECK(planner.plan().back() == 0.0);
  CHECK_THROWS_WITH(planner.set_plan(std::vector<double>(5)), Catch::Contains("a plan of 5 values"));
}

TEST_CASE("PPO alone improves on an easy reference: a baseline whose fingers are all off by the same angle",
          "[learn]") {
  // Replay (a zero residual) on this baseline pays the offset at every step; the residual that
  // holds minus the offset tracks the reference. Only the hand term rewards. The settings are the
  // ones measured to learn at this batch size: a critic warmed up before the actor moves, a KL
  // target of 0.002 (DexTrack's 0.008 with batches 200x larger), sigma 0.05.
  const dt::ReferenceSet& set = benchmark();
  dt::Experiment e = experiment(
      "learner: {seed: 1, options: {hidden: '64,64', minibatch: 512, threads: 1, critic_warmup: 20, sigma: 0.05,"
      " kl_target: 0.002, learning_rate: 0.0001}}\n"
      "train: {mode: tracker, random_start: false, iterations: 60, horizon: 32, eval_every: 60, checkpoint_every: 60,"
      " validation_split: S0}\n");
  e.config.env.worlds = 16;
  e.config.env.reward.affinity_weight = 0;
  e.config.env.reward.object_position_weight = 0;
  e.config.env.reward.object_rotation_weight = 0;
  e.config.env.reward.bonus_distance = 0;
  const dt::Reference& ref = *set.split("train").front();
  std::vector<double> off = ref.hand_qpos;
  for (std::size_t t = 0; t < ref.frames(); ++t)
    for (std::size_t d = 6; d < kDofs; ++d) off[t * kDofs + d] += 0.3;
  const dt::Baselines baselines{{ref.name, off}};
  dt::TrainRun run;
  run.references = {&ref};
  run.validation = {&ref};
  run.baselines = &baselines;
  run.run_dir = temp("dextrack_ppo_easy");
  run.show_progress = false;
  std::filesystem::remove_all(run.run_dir);
  const dt::TrainResult r = dt::train_policy(e, set, run);
  // The deterministic policy's reward per step from the first frame (measured at seeds 1, 2, 3: -0.230 -> -0.193, -0.183, -0.145).
  INFO("validation reward per step: " << r.start_validation_reward << " -> " << r.validation_reward);
  CHECK(r.validation_reward > r.start_validation_reward + 0.02);
}

TEST_CASE("the PointNet autoencoder reconstructs a sphere and a box better than chance", "[learn][features]") {
  dt::ObjectModel sphere, box;
  sphere.id = "sphere";
  box.id = "box";
  dt::ObjectPart s, b;
  s.type = DT_GEOM_SPHERE;
  s.size = Eigen::Vector3d(0.04, 0, 0);
  b.type = DT_GEOM_BOX;
  b.size = Eigen::Vector3d(0.05, 0.03, 0.02);
  sphere.parts = {s};
  box.parts = {b};
  constexpr std::size_t n = 128;
  auto clouds = [&](uint64_t seed) {
    std::vector<double> c = dt::sample_surface(sphere, n, seed), d = dt::sample_surface(box, n, seed + 1);
    c.insert(c.end(), d.begin(), d.end());
    return c;
  };
  // The samples lie on the surfaces.
  const std::vector<double> c = clouds(1);
  for (std::size_t i = 0; i < n; ++i)
    REQUIRE(Eigen::Vector3d(c[3 * i], c[3 * i + 1], c[3 * i + 2]).norm() == Approx(0.04).margin(1e-9));
  dt::Encoder encoder(dt::test::host().get("dextrack.encoder.pointnet_ae", DT_KIND_ENCODER), n, 32, 1,
                      {{"threads", "1"}});
  for (uint64_t round = 0; round < 8; ++round) encoder.train(clouds(10 + round), 40);
  const std::vector<double> recon = encoder.reconstruct(c);
  // Chance: as many points uniform in the box's bounding volume.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<double> noise(3 * n);
  for (double& v : noise) v = u(rng);
  const double sphere_error = dt::chamfer_distance(&recon[0], &c[0], n);
  const double box_error = dt::chamfer_distance(&recon[3 * n], &c[3 * n], n);
  const double chance_sphere = dt::chamfer_distance(noise.data(), &c[0], n);
  const double chance_box = dt::chamfer_distance(noise.data(), &c[3 * n], n);
  const double swapped = dt::chamfer_distance(&recon[0], &c[3 * n], n);  // sphere's reconstruction vs the box
  INFO("Chamfer (mm^2): sphere " << 1e6 * sphere_error << " (chance " << 1e6 * chance_sphere << "), box "
                                 << 1e6 * box_error << " (chance " << 1e6 * chance_box << "), sphere vs box "
                                 << 1e6 * swapped);
  CHECK(sphere_error < 0.3 * chance_sphere);
  CHECK(box_error < 0.3 * chance_box);
  CHECK(sphere_error < swapped);
  // Different shapes, different features.
  const std::vector<double> z = encoder.encode(c);
  double distance = 0;
  for (std::size_t k = 0; k < 32; ++k) distance += std::abs(z[k] - z[32 + k]);
  CHECK(distance > 1e-3);
  // Its state round-trips; garbage is refused.
  dt::Encoder copy(dt::test::host().get("dextrack.encoder.pointnet_ae", DT_KIND_ENCODER), n, 32, 2, {{"threads", "1"}});
  copy.load(encoder.save());
  CHECK(copy.encode(c) == z);
  CHECK_THROWS_AS(copy.load("garbage"), dt::PluginError);
}

TEST_CASE("expert labels computed online reproduce the demonstration they come from", "[learn]") {
  const dt::ReferenceSet& set = benchmark();
  dt::Experiment e = experiment("track: {samples: 8, horizon: 4, threads: 2}\n");
  // A reference whose object stays on the table (the environment ends an episode whose object
  // falls off it; the tracker rolls on to the last frame).
  const dt::Reference& ref = *set.split("S0").back();
  const dt::Demonstration d = dt::track_sampling(e, set, ref).demonstration;
  dt::TrackingEnv env(e, set, 1);
  env.reset(0, ref);
  std::vector<double> label(kDofs);
  std::size_t f = 0;
  double worst = 0;
  while (!env.done(0)) {
    env.action_rule().expert_action(env.baseline(0) + (f + 1) * kDofs, &d.targets[f * kDofs], env.cumulative_residual(0),
                                    label.data());
    env.step(label.data());
    for (std::size_t k = 0; k < kDofs; ++k) worst = std::max(worst, std::abs(env.targets(0)[k] - d.targets[f * kDofs + k]));
    ++f;
  }
  CHECK(f == d.frames());
  CHECK(worst < 1e-9);
  CHECK(env.episode_reward(0) == Approx(d.episode_reward).epsilon(1e-6));
}

TEST_CASE("env.action.squeeze: the baseline's fingers close where they touch the object, ramped in", "[env]") {
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = *set.split("train").front();
  dt::Experiment e = experiment();
  e.config.env.action.squeeze = 0.01;
  e.config.env.action.squeeze_frames = 8;
  dt::TrackingEnv env(e, set, 1);
  env.reset(0, ref);
  const double* b = env.baseline(0);
  const std::size_t T = ref.frames();
  std::size_t first = T;  // the first frame whose baseline differs from the reference
  double most = 0;
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t d = 0; d < kDofs; ++d) {
      const double change = std::abs(b[t * kDofs + d] - ref.qpos(t)[d]);
      if (d < 6) CHECK(change == 0.0);  // only the fingers
      if (change > 0) first = std::min(first, t);
      most = std::max(most, change);
    }
  INFO("first squeezed frame " << first << " of " << T << ", largest change " << most << " rad");
  REQUIRE(first < T);
  CHECK(most > 0.05);
  double at_first = 0;  // ramped: the touch's first frame moves less than the most
  for (std::size_t d = 6; d < kDofs; ++d) at_first = std::max(at_first, std::abs(b[first * kDofs + d] - ref.qpos(first)[d]));
  CHECK(at_first < 0.5 * most);
  // A copy of the reference (not one of the environment's) gets the same baseline.
  const dt::Reference copy = ref;
  env.reset(0, copy);
  CHECK(std::vector<double>(env.baseline(0), env.baseline(0) + T * kDofs) == std::vector<double>(b, b + T * kDofs));
}

TEST_CASE("env.action.grasp_offset: the baseline is the reference plus the offset ramped in, a wrong length is named",
          "[env]") {
  const dt::ReferenceSet& set = benchmark();
  const dt::Reference& ref = *set.split("train").front();
  dt::Experiment e = experiment();
  std::vector<double> offset(kDofs, 0.0);
  for (std::size_t d = 0; d < kDofs; ++d) offset[d] = 0.01 * static_cast<double>(d + 1);
  e.config.env.action.grasp_offset = offset;
  e.config.env.action.grasp_offset_ramp = {10.0, 20.0};
  dt::TrackingEnv env(e, set, 1);
  env.reset(0, ref);
  const double* b = env.baseline(0);
  for (std::size_t d = 0; d < kDofs; ++d) {
    CHECK(b[5 * kDofs + d] == ref.qpos(5)[d]);  // before the ramp: the reference
    CHECK(b[15 * kDofs + d] == Approx(ref.qpos(15)[d] + 0.5 * offset[d]));  // half way
    CHECK(b[30 * kDofs + d] == Approx(ref.qpos(30)[d] + offset[d]));  // after it: the whole offset
  }
  // An explicit baseline (a controller's rollout, a demonstration) is used as it is.
  std::vector<double> given(ref.hand_qpos);
  given[30 * kDofs] += 1.0;
  env.reset(0, ref, 0, given.data());
  CHECK(env.baseline(0)[30 * kDofs] == given[30 * kDofs]);
  // The offset moves where replay's hand goes: the same steps, other finger positions.
  dt::Experiment plain = experiment();
  dt::TrackingEnv without(plain, set, 1);
  env.reset(0, ref);
  without.reset(0, ref);
  std::vector<double> zero(kDofs, 0.0);
  for (int t = 0; t < 40; ++t) {
    env.step(zero.data());
    without.step(zero.data());
  }
  const std::size_t O = env.observation_dim();
  CHECK(std::vector<double>(env.observations(), env.observations() + O) !=
        std::vector<double>(without.observations(), without.observations() + O));
  e.config.env.action.grasp_offset.pop_back();
  dt::TrackingEnv wrong(e, set, 1);
  CHECK_THROWS_WITH(wrong.reset(0, ref), Catch::Contains("env.action.grasp_offset: expected 22 values"));
}
