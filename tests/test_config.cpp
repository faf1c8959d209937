#include <catch2/catch.hpp>
#include <filesystem>

#include "core/common/error.hpp"
#include "core/config/config.hpp"
#include "core/setup/experiment.hpp"
#include "test_support.hpp"

using Catch::Contains;

namespace {

dt::ExperimentConfig parse(const std::string& yaml) { return dt::parse_config(yaml, "test.yaml"); }

}  // namespace

TEST_CASE("a minimal config takes every default", "[config]") {
  const auto c = parse("experiment: tiny\n");
  CHECK(c.experiment == "tiny");
  CHECK(c.run_dir == "runs/tiny");
  CHECK(c.plugins.physics == "dextrack.physics.mujoco");
  CHECK(c.scene.timestep_s == Approx(1.0 / 120.0));
  CHECK(c.scene.substeps == 2);
  CHECK_FALSE(c.scene.hand_gravity);
  CHECK(c.scene.object.density == 500);
}

TEST_CASE("the quickstart config is valid against the plugins", "[config]") {
  const auto c = dt::load_config(std::string(DEXTRACK_SOURCE_DIR) + "/configs/quickstart.yaml");
  const dt::Experiment e = dt::prepare_experiment(c, dt::test::host());
  CHECK(e.scene.dof_count() == 22);
}

TEST_CASE("malformed YAML names the file, line and column", "[config]") {
  CHECK_THROWS_WITH(parse("experiment: a\nscene: [1, 2\n"), Contains("test.yaml:") && Contains("malformed YAML"));
  CHECK_THROWS_WITH(parse("experiment: a\n---\nexperiment: b\n"),
                    Contains("test.yaml: holds 2 YAML documents") && Contains("an experiment is one document"));
  CHECK_THROWS_WITH(dt::load_config(std::filesystem::temp_directory_path().string()), Contains("is a directory, not a config file"));
}

TEST_CASE("a stray ',' where a document could start is refused, where yaml-cpp's LoadAll never returned", "[config]") {
  // Each of these made yaml-cpp 0.7's LoadAll loop, allocating gigabytes (fuzz_config found them).
  CHECK_THROWS_WITH(parse(",\n"), Contains("test.yaml:1:1: malformed YAML"));
  CHECK_THROWS_WITH(parse("# a comment\n  ,k: 1\neval:\n  controller: policy\n"), Contains("test.yaml:2:3: malformed YAML"));
  CHECK_THROWS_WITH(parse("experiment: a\n---\n,\n"), Contains("test.yaml:3:1: malformed YAML"));
  CHECK_THROWS_WITH(parse("experiment: a\n--- ,\n"), Contains("test.yaml:2:5: malformed YAML"));
  // A document that ends where a less indented line begins: the next one starts with ','.
  CHECK_THROWS_WITH(parse("  s2: 6\n, S2, S3]\n"), Contains("test.yaml:2:1: malformed YAML"));
  CHECK_THROWS_WITH(parse("experiment: a\n,k: 1\n"), Contains("test.yaml:2:1: malformed YAML"));
  CHECK_THROWS_WITH(parse("\"\",\n"), Contains("test.yaml:1:3: malformed YAML"));
  // Valid YAML with commas at the start of a line parses.
  CHECK(parse("experiment: a\nrun_dir: some\n  , continued\n").run_dir == "some , continued");
  CHECK_THROWS_WITH(parse("experiment: a\nscene: [1,\n,2]\n"), !Contains("cannot go past"));
  CHECK(parse("experiment: ','\n").experiment == ",");
}

TEST_CASE("an unknown key is an error that lists the known ones", "[config]") {
  CHECK_THROWS_WITH(parse("experiment: a\nscene:\n  timestep: 0.01\n"),
                    Contains("test.yaml:3:3: scene.timestep: unknown key") && Contains("timestep_s"));
  CHECK_THROWS_WITH(parse("experimnt: a\n"), Contains("test.yaml:1:1: experimnt: unknown key"));
}

TEST_CASE("a duplicate key is an error", "[config]") {
  CHECK_THROWS_WITH(parse("experiment: a\nexperiment: b\n"), Contains("test.yaml:2:1: experiment: duplicate key"));
}

TEST_CASE("a wrong type names the key and what was expected", "[config]") {
  CHECK_THROWS_WITH(parse("scene:\n  substeps: many\n"),
                    Contains("test.yaml:2:13: scene.substeps: expected a number, got 'many'"));
  CHECK_THROWS_WITH(parse("scene:\n  hand_gravity: 3\n"), Contains("scene.hand_gravity: expected true or false"));
  CHECK_THROWS_WITH(parse("scene:\n  object:\n    position: [0, 1]\n"),
                    Contains("scene.object.position: expected a sequence of 3 numbers, got 2 values"));
  CHECK_THROWS_WITH(parse("scene: 5\n"), Contains("scene: expected a mapping"));
  CHECK_THROWS_WITH(parse("- a\n- b\n"), Contains("expected a mapping of keys at the top level"));
  CHECK_THROWS_WITH(parse("scene:\n  timestep_s: .nan\n"), Contains("expected a finite number"));
}

TEST_CASE("an out-of-range value names the range", "[config]") {
  CHECK_THROWS_WITH(parse("scene:\n  timestep_s: 2\n"),
                    Contains("scene.timestep_s: expected a value in [1e-05, 0.1], got 2"));
  CHECK_THROWS_WITH(parse("simulate:\n  worlds: 0\n"), Contains("simulate.worlds: expected a value in [1, 4096]"));
  CHECK_THROWS_WITH(parse("simulate:\n  worlds: 1.5\n"), Contains("expected a non-negative integer"));
  CHECK_THROWS_WITH(parse("simulate:\n  script: dance\n"),
                    Contains("simulate.script: expected one of zero | hold | grasp_lift, got 'dance'"));
}

TEST_CASE("checks across keys name the key at fault", "[config]") {
  CHECK_THROWS_WITH(parse("scene:\n  object:\n    shape: sphere\n    size: [0.02, 0.03]\n"),
                    Contains("test.yaml:4:11: scene.object.size: a sphere needs 1 size value(s), got 2"));
  CHECK_THROWS_WITH(parse("scene:\n  object:\n    shape: mesh\n"), Contains("scene.object.mesh"));
  CHECK_THROWS_WITH(parse("scene:\n  object:\n    orientation: [1, 1, 0, 0]\n"),
                    Contains("scene.object.orientation: expected a unit quaternion"));
}

TEST_CASE("the new tracker and training knobs read and refuse by name", "[config]") {
  CHECK(parse("train:\n  expert_label: action\n").train.expert_label == "action");
  CHECK(parse("train:\n  iterations: 3\n").train.expert_label == "target");
  CHECK_THROWS_WITH(parse("train:\n  expert_label: actions\n"), Contains("train.expert_label"));
  CHECK(parse("track:\n  refinements: 3\n").track.refinements == 3);
  CHECK_THROWS_WITH(parse("track:\n  refinements: 0\n"), Contains("track.refinements"));
  CHECK(parse("eval:\n  sequences: [a, b]\n").eval.sequences == std::vector<std::string>{"a", "b"});
  CHECK(parse("track:\n  robust_draws: 2\n").track.robust_draws == 2);
  CHECK_FALSE(parse("track:\n  warm_start: false\n").track.warm_start);
  CHECK_THROWS_WITH(parse("track:\n  robust_offset: -1\n"), Contains("track.robust_offset"));
  CHECK(parse("eval:\n  controller: demonstration\n  demonstrations: d.h5\n").eval.demonstrations == "d.h5");
  CHECK_THROWS_WITH(parse("eval:\n  controller: demonstration\n"), Contains("eval.demonstrations"));
  CHECK_THROWS_WITH(parse("eval:\n  perturbation: finger_offset\n"), Contains("needs eval.controller demonstration"));
}

TEST_CASE("an unknown plugin name is an error before anything runs", "[config]") {
  const auto c = parse("plugins:\n  physics: dextrack.physics.havok\n");
  CHECK_THROWS_WITH(dt::prepare_experiment(c, dt::test::host()),
                    Contains("test.yaml:2:12: plugins.physics: unknown physics plugin 'dextrack.physics.havok'") &&
                        Contains("dextrack.physics.mujoco"));
  const auto wrong_kind = parse("plugins:\n  hand: dextrack.physics.mujoco\n");
  CHECK_THROWS_WITH(dt::prepare_experiment(wrong_kind, dt::test::host()),
                    Contains("plugins.hand") && Contains("not a hand plugin"));
}

TEST_CASE("a missing config or mesh file is named", "[config]") {
  CHECK_THROWS_WITH(dt::load_config("/nonexistent/x.yaml"), Contains("/nonexistent/x.yaml: cannot open"));
  const auto c = parse("scene:\n  object:\n    shape: mesh\n    mesh: missing.obj\n");
  CHECK_THROWS_WITH(dt::prepare_experiment(c, dt::test::host()), Contains("missing.obj: cannot open the mesh file"));
}

TEST_CASE("the schema documents every key with its default", "[config]") {
  const std::string schema = dt::config_schema();
  CHECK_THAT(schema, Contains("timestep_s: 0.008333333333333333") && Contains("# physics step"));
  CHECK_THAT(schema, Contains("physics: dextrack.physics.mujoco"));
  // The resolved config reads back to the same values.
  const auto c = parse("experiment: round\nscene:\n  substeps: 4\n");
  const auto back = parse(dt::to_yaml(c));
  CHECK(back.scene.substeps == 4);
  CHECK(back.run_dir == "runs/round");
}

TEST_CASE("command-line settings override the file, are checked by the schema and named by position", "[config]") {
  const std::string file = "experiment: o\nenv:\n  worlds: 4\n";
  const auto c = dt::parse_config(file, "o.yaml", {"env.worlds=8", "scene.hand.finger_gains={kp: 2}", "eval.splits=[S0]"});
  CHECK(c.env.worlds == 8);
  CHECK(c.scene.hand.finger_gains.kp.value() == 2.0);  // sections on the way are made
  CHECK(c.eval.splits == std::vector<std::string>{"S0"});
  CHECK(c.where("env.worlds") == "override 1: env.worlds");
  CHECK(c.where("scene.hand.finger_gains.kp") == "override 2: scene.hand.finger_gains.kp");
  CHECK_THAT(c.where("experiment"), Contains("o.yaml:1:"));
  // Recorded in the resolved config, which reads back to the same values.
  const std::string yaml = dt::to_yaml(c);
  CHECK_THAT(yaml, Contains("# override 1: env.worlds=8") && Contains("# override 3: eval.splits=[S0]"));
  CHECK(dt::parse_config(yaml, "back.yaml").env.worlds == 8);
  CHECK_THROWS_WITH(dt::parse_config(file, "o.yaml", {"env.worlds=2", "env.worlds=0"}),
                    Contains("override 2: env.worlds: expected a value in"));
  CHECK_THROWS_WITH(dt::parse_config(file, "o.yaml", {"env.wrld=1"}), Contains("did you mean 'worlds'?"));
  CHECK_THROWS_WITH(dt::parse_config(file, "o.yaml", {"=1"}), Contains("expected key.path=value"));
  CHECK_THROWS_WITH(dt::parse_config(file, "o.yaml", {"env.worlds.x=1"}), Contains("env.worlds is a value"));
  CHECK_THROWS_WITH(dt::parse_config(file, "o.yaml", {"eval.splits=[S0"}), Contains("override 1: eval.splits: malformed value"));
}

TEST_CASE("the command line's seed and controller are resolved with the config: checked, in their own run directories",
          "[config]") {
  const std::string yaml = "experiment: variant\neval: {controller: replay}\n";
  const dt::ExperimentConfig plain = dt::parse_config(yaml, "variant.yaml");
  CHECK(plain.run_dir == "runs/variant");
  const dt::ExperimentConfig seeded = dt::parse_config(yaml, "variant.yaml", {}, dt::RunVariant{7, ""});
  CHECK(seeded.learner.seed == 7);
  CHECK(seeded.run_dir == "runs/variant_seed7");
  // The configured controller keeps the run directory; another gets its own.
  CHECK(dt::parse_config(yaml, "variant.yaml", {}, dt::RunVariant{-1, "replay"}).run_dir == "runs/variant");
  const dt::ExperimentConfig policy = dt::parse_config(yaml, "variant.yaml", {"run_dir=out/x"}, dt::RunVariant{2, "policy"});
  CHECK(policy.eval.controller == "policy");
  CHECK(policy.run_dir == "out/x_seed2_policy");
  CHECK_THROWS_WITH(dt::parse_config(yaml, "variant.yaml", {}, dt::RunVariant{5000000000L, ""}),
                    Contains("--seed 5000000000"));
}
