// Mining: the tracking prior's baseline, trackers on a baseline, and the resumable mining stage.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/mining.hpp"
#include "core/reference_generator.hpp"
#include "core/sampling_tracker.hpp"
#include "core/scene_builder.hpp"
#include "core/train.hpp"
#include "test_support.hpp"

using Catch::Contains;
namespace fs = std::filesystem;

namespace {

std::string temp(const std::string& name) { return (fs::temp_directory_path() / name).string(); }

dt::Experiment mining_experiment(const std::string& extra = "") {
  const dt::ExperimentConfig c = dt::parse_config(
      "experiment: mining_test\n"
      "generate: {seed: 5, train: 3, s0: 1, s1: 0, s2: 0, s3: 0, instances_seen: 1, instances_novel: 1,"
      " frames_min: 100, frames_max: 110}\n"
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

TEST_CASE("the tracking prior: a zero-residual prior's baseline is the reference; another one is its rollout",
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
  for (std::size_t t = 0; t + 1 < ref.frames(); ++t)
    for (std::size_t d = 0; d < D; ++d) REQUIRE(pushed[(t + 1) * D + d] == rollout.targets[t * D + d]);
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
  const auto tasks = dt::select_track_references(e, references());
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
