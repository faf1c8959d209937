// Mining: the tracking prior's baseline, trackers on a baseline, and the resumable mining stage.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/adapters/generator.hpp"
#include "core/common/error.hpp"
#include "core/env/rollout.hpp"
#include "core/learning/train.hpp"
#include "core/mining/homotopy.hpp"
#include "core/mining/mining.hpp"
#include "core/references/reference_generator.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/trackers/sampling_tracker.hpp"
#include "test_support.hpp"

using Catch::Contains;
namespace fs = std::filesystem;

namespace {

std::string temp(const std::string& name) { return (fs::temp_directory_path() / name).string(); }

dt::Experiment mining_experiment(const std::string& extra = "") {
  const dt::ExperimentConfig c = dt::parse_config(
      "experiment: mining_test\n"
      "generate: {seed: 5, train: 3, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1,"
      " frames_min: 100, frames_max: 240, approach_frames: 10, close_frames: 10, max_speed_mps: 1.5, max_angular_speed_dps: 540, val: 0}\n"
      "env: {worlds: 1, threads: 1}\n"
      "track: {samples: 4, horizon: 3, threads: 1, split: train, count: 3}\n" + extra,
      temp("mining_test.yaml"));
  return dt::prepare_experiment(c, dt::test::host());
}

const dt::ReferenceSet& references() {
  static const dt::ReferenceSet set = dt::generate_benchmark(mining_experiment());
  return set;
}

// A prior that always asks for the same residual: its baseline is the reference shifted by the
// accumulated residual, frame by frame.
class ConstantController : public dt::Controller {
 public:
  explicit ConstantController(double a) : a_(a) {}
  std::string name() const override { return "constant"; }
  void act(const double*, std::size_t worlds, std::size_t, double* actions, std::size_t dofs) override {
    std::fill(actions, actions + worlds * dofs, a_);
  }

 private:
  double a_;
};

}  // namespace

TEST_CASE("the tracking prior: a zero-residual prior's baseline is the reference, another one is its rollout",
          "[mining]") {
  const dt::Experiment e = mining_experiment();
  const dt::Reference& ref = *references().split("train").front();
  dt::ReplayController replay;
  const std::vector<double> flat = dt::prior_baseline(e, references(), ref, replay);
  REQUIRE(flat.size() == ref.hand_qpos.size());
  for (std::size_t i = 0; i < flat.size(); ++i) REQUIRE(flat[i] == Approx(ref.hand_qpos[i]).margin(1e-12));
  ConstantController push(0.5);
  const std::vector<double> pushed = dt::prior_baseline(e, references(), ref, push);
  const dt::Demonstration rollout = dt::rollout_demonstration(e, references(), ref, push);
  const std::size_t D = ref.dofs;
  for (std::size_t d = 0; d < D; ++d) CHECK(pushed[d] == ref.qpos(0)[d]);
  // Up to where the rollout got (a push may lose the object early), its targets; beyond, the last
  // offset carried on along the reference.
  const std::size_t reached = rollout.frames();
  for (std::size_t t = 0; t < reached; ++t)
    for (std::size_t d = 0; d < D; ++d) REQUIRE(pushed[(t + 1) * D + d] == rollout.targets[t * D + d]);
  for (std::size_t t = reached + 1; t < ref.frames(); ++t)
    for (std::size_t d = 0; d < D; ++d)
      REQUIRE(pushed[t * D + d] == Approx(ref.qpos(t)[d] + pushed[reached * D + d] - ref.qpos(reached)[d]));
  CHECK(pushed[(ref.frames() - 1) * D + 10] != Approx(ref.qpos(ref.frames() - 1)[10]));  // it moved the targets
}

TEST_CASE("the sampling tracker on a baseline: the reference as baseline changes nothing, a prior's does",
          "[mining]") {
  const dt::Experiment e = mining_experiment();
  const dt::Reference& ref = *references().split("train").front();
  const dt::Demonstration plain = dt::track_sampling(e, references(), ref).demonstration;
  const dt::Demonstration same = dt::track_sampling(e, references(), ref, ref.hand_qpos.data()).demonstration;
  CHECK(plain.targets == same.targets);
  ConstantController push(0.3);
  const std::vector<double> baseline = dt::prior_baseline(e, references(), ref, push);
  const dt::Demonstration on_prior = dt::mine_reference(e, references(), ref, "sampling", &baseline, temp("mine_rl"));
  CHECK(on_prior.tracker == "sampling+prior");
  CHECK(on_prior.targets != plain.targets);
  // The expert labels stay consistent: the first target is the baseline's next frame plus the
  // first residual (the residual rule's own arithmetic, not re-derived here).
  CHECK(on_prior.frames() == ref.frames() - 1);
}

TEST_CASE("a mining stage keeps one file per task, resumes, and merges in task order", "[mining]") {
  const dt::Experiment e = mining_experiment();
  const auto tasks = dt::select_track_references(e.config.track, e.config.source, references());
  REQUIRE(tasks.size() == 3);
  const std::string dir = temp("mining_stage");
  fs::remove_all(dir);
  const dt::MiningStage stage(dir, e.hand.plugin_name, dt::dof_names(e.hand));
  CHECK_FALSE(stage.done(tasks[0]->name));
  CHECK_THROWS_WITH(stage.merge(tasks, dir + "/all.h5"), Contains("task '" + tasks[0]->name + "' is not mined yet"));
  for (const dt::Reference* r : {tasks[2], tasks[0], tasks[1]}) {
    stage.save(dt::mine_reference(e, references(), *r, "sampling", nullptr, dir));
    CHECK(stage.done(r->name));
  }
  const auto merged = stage.merge(tasks, dir + "/all.h5");
  REQUIRE(merged.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) CHECK(merged[i].reference == tasks[i]->name);
  const dt::DemonstrationSet back = dt::read_demonstrations(dir + "/all.h5");
  CHECK(back.by_reference.size() == 3);
  CHECK(back.by_reference.at(tasks[1]->name).targets == merged[1].targets);
  // A damaged task file is refused by name.
  std::ofstream(stage.task_file(tasks[1]->name)) << "not hdf5";
  CHECK_THROWS_WITH(stage.load(tasks[1]->name), Contains(stage.task_file(tasks[1]->name)));
}

TEST_CASE("homotopy: neighbours by geometry and trajectory, on hand-made tasks", "[mining][homotopy]") {
  // Four tasks: 0 and 1 share geometry and nearly their motion; 2 shares 0's geometry but moves far;
  // 3 moves like 0 with another shape. Each term is scaled by its median over pairs.
  const auto task = [](std::vector<double> g, double dx) {
    dt::TaskFeature f;
    f.geometry = std::move(g);
    for (std::size_t k = 0; k < dt::kTrajectorySamples; ++k) f.trajectory.insert(f.trajectory.end(), {dx * k, 0, 0, 0, 0, 0});
    return f;
  };
  const dt::TaskDistance d({task({1, 1, 1}, 0.010), task({1, 1, 1}, 0.011), task({1, 1, 1}, 0.05), task({3, 3, 3}, 0.010)});
  CHECK(d(0, 1) < d(0, 2));
  CHECK(d(0, 1) < d(0, 3));
  CHECK(d(0, 2) == Approx(d(2, 0)));
  CHECK(d.neighbours(0, 2) == std::vector<std::size_t>{1, 3});
  CHECK(d.neighbours(2, 1) == std::vector<std::size_t>{1});  // 1 moves a little more like 2 than 0 does
  CHECK(d.neighbours(0, 10).size() == 3);
  // Real tasks: features of the generated set are finite and a task's nearest neighbour is not itself.
  const dt::Experiment e = mining_experiment();
  const auto tasks = dt::select_track_references(e.config.track, e.config.source, references());
  const auto features = dt::task_features(e, references(), tasks);
  REQUIRE(features.size() == 3);
  CHECK(features[0].geometry.size() == 3);  // no features file: the radii of gyration
  CHECK(features[0].trajectory.size() == 6 * dt::kTrajectorySamples);
  const dt::TaskDistance real(features);
  CHECK(real.neighbours(1, 1).front() != 1);
}

TEST_CASE("homotopy: backtracing follows effective parents to the root and stops at a cycle", "[mining][homotopy]") {
  //            0   1  2  3  4  5
  std::vector<long> parent{-1, 0, 1, -1, 5, 4};
  CHECK(dt::backtrace(parent, 2) == std::vector<std::size_t>{2, 1, 0});
  CHECK(dt::backtrace(parent, 0) == std::vector<std::size_t>{0});
  CHECK(dt::backtrace(parent, 3) == std::vector<std::size_t>{3});
  CHECK(dt::backtrace(parent, 4) == std::vector<std::size_t>{4, 5});  // 4 <- 5 <- 4: stop
}

TEST_CASE("homotopy: a transferred result is the parent's residual on the child's reference", "[mining][homotopy]") {
  const auto& refs = references();
  const auto train = refs.split("train");
  const dt::Reference& parent = *train[0];
  const dt::Reference& child = *train[1];
  dt::Demonstration result;
  result.dofs = parent.dofs;
  for (std::size_t t = 1; t < parent.frames(); ++t) {
    for (std::size_t d = 0; d < parent.dofs; ++d) result.targets.push_back(parent.qpos(t)[d] + 0.01 * static_cast<double>(d));
    result.rewards.push_back(0);
  }
  const std::vector<double> b = dt::transfer_result(result, parent, child);
  REQUIRE(b.size() == child.hand_qpos.size());
  for (std::size_t d = 0; d < child.dofs; ++d) {
    CHECK(b[d] == Approx(child.qpos(0)[d]));  // frame 0: no residual
    const std::size_t last = child.frames() - 1;
    CHECK(b[last * child.dofs + d] == Approx(child.qpos(last)[d] + 0.01 * static_cast<double>(d)));
  }
  result.rewards.pop_back();
  CHECK_THROWS_WITH(dt::transfer_result(result, parent, child), Contains("frames"));
}

TEST_CASE("weighted sampling follows its weights", "[mining][homotopy]") {
  std::mt19937_64 rng(3);
  const std::vector<double> weights{1, 2, 3, 0, 4};
  std::vector<int> first(5, 0);
  for (int trial = 0; trial < 20000; ++trial) ++first[dt::weighted_sample(weights, 1, rng).at(0)];
  CHECK(first[3] == 0);  // weight 0: never
  for (std::size_t i : {0, 1, 2, 4}) CHECK(first[i] / 20000.0 == Approx(weights[i] / 10.0).margin(0.015));
  const auto all = dt::weighted_sample(weights, 10, rng);
  CHECK(all.size() == 4);  // distinct, and the zero-weight one left out
  CHECK(std::set<std::size_t>(all.begin(), all.end()).size() == 4);
  std::vector<int> uniform(3, 0);
  for (int trial = 0; trial < 9000; ++trial) ++uniform[dt::weighted_sample({0, 0, 0}, 1, rng).at(0)];
  for (int c : uniform) CHECK(c == Approx(3000).margin(200));
  CHECK_THROWS(dt::weighted_sample({1, -1}, 1, rng));
}

TEST_CASE("the diffusion generator fits a tiny known conditional distribution", "[mining][generator]") {
  const auto plugin = dt::test::host().get("dextrack.generator.diffusion", DT_KIND_GENERATOR);
  dt::Generator g(plugin, 2, 1, 1, {{"hidden", "48"}, {"diffusion_steps", "40"}, {"batch", "128"}});
  // x = (2c, -c) + 0.05 noise, c uniform in [-1, 1].
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> uniform(-1, 1);
  std::normal_distribution<double> noise(0, 0.05);
  std::vector<double> x, c;
  for (int i = 0; i < 512; ++i) {
    const double ci = uniform(rng);
    c.push_back(ci);
    x.insert(x.end(), {2 * ci + noise(rng), -ci + noise(rng)});
  }
  CHECK(std::isfinite(g.train(x, {}, 200)));  // unconditional first, as the flywheel does
  const double loss = g.train(x, c, 800);   // then fine-tuned on (example, condition) pairs
  CHECK(loss < 0.5);
  for (const double condition : {0.5, -0.8}) {
    const std::vector<double> s = g.sample(std::vector<double>(400, condition), 400);
    double m0 = 0, m1 = 0, spread = 0;
    for (int i = 0; i < 400; ++i) m0 += s[2 * i] / 400, m1 += s[2 * i + 1] / 400;
    for (int i = 0; i < 400; ++i) spread += (s[2 * i] - 2 * condition) * (s[2 * i] - 2 * condition) / 400;
    CHECK(m0 == Approx(2 * condition).margin(0.15));
    CHECK(m1 == Approx(-condition).margin(0.15));
    CHECK(std::sqrt(spread) < 0.3);  // conditioned: far narrower than the data's spread (1.15)
  }
  const std::vector<double> free = g.sample({}, 400);  // unconditional: the whole range
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 400; ++i) lo = std::min(lo, free[2 * i]), hi = std::max(hi, free[2 * i]);
  CHECK(hi - lo > 2.5);
  const std::string state = g.save();
  dt::Generator h(plugin, 2, 1, 1, {{"hidden", "48"}, {"diffusion_steps", "40"}, {"batch", "128"}});
  h.load(state);
  CHECK_THROWS_WITH(h.load("garbage"), Contains("not a diffusion state"));
  dt::Generator other(plugin, 3, 1, 1, {{"hidden", "48"}, {"diffusion_steps", "40"}});
  CHECK_THROWS_WITH(other.load(state), Contains("another size"));
  CHECK_THROWS_WITH(dt::Generator(plugin, 2, 1, 1, {{"nope", "1"}}), Contains("unknown option 'nope'"));
}
