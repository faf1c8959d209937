// dextrack: the command line. Parses arguments, loads the config and the plugins, runs a stage.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <iostream>
#include <optional>
#include <map>
#include <random>
#include <sstream>

#include "core/common/run_outputs.hpp"
#include "core/common/error.hpp"
#include "core/common/log.hpp"
#include "core/common/spelling.hpp"
#include "core/common/progress.hpp"
#include "core/common/blas_kernels.hpp"
#include "core/common/build_info.hpp"
#include "core/config/config.hpp"
#include "core/flywheel/flywheel.hpp"
#include "core/host/plugin_host.hpp"
#include "core/env/observation.hpp"
#include "core/learning/export.hpp"
#include "core/learning/features.hpp"
#include "core/mining/tracking_prior.hpp"
#include "core/references/human_source.hpp"
#include "core/references/perturbation.hpp"
#include "core/references/reference_generator.hpp"
#include "core/references/retarget.hpp"
#include "core/report/report.hpp"
#include "core/report/viewer.hpp"
#include "core/setup/experiment.hpp"
#include "core/stages/demonstration_replay.hpp"
#include "core/stages/evaluate.hpp"
#include "core/stages/run_dir.hpp"
#include "deploy_cli.hpp"
#include "mine_cli.hpp"
#include "mpi_ranks.hpp"
#include "core/mining/mining.hpp"
#include "render.hpp"
#include "core/env/tracking_env.hpp"
#include "core/learning/policy_controller.hpp"
#include "core/learning/train.hpp"
#include "core/data/object_features.hpp"
#include "core/setup/experiment_references.hpp"
#include "core/scene/scene_builder.hpp"
#include "core/stages/sim2sim.hpp"
#include "core/stages/simulate.hpp"
#include "core/trackers/sampling_tracker.hpp"

namespace {

namespace fs = std::filesystem;

// Every library of the search path, each probed in a child process (a crash there is a refusal).
void print_plugins(const dt::PluginHost& host, std::ostream& out) {
  out << "Plugin search path:\n";
  for (const auto& p : host.searched())
    out << "  " << p.string() << (fs::exists(p) ? "" : "  (does not exist)") << "\n";
  const dt::PluginHost::Listing listing = host.probe();
  out << "\nLoaded plugins (" << listing.plugins.size() << "):\n";
  out << std::left << "  " << std::setw(30) << "NAME" << std::setw(11) << "KIND" << std::setw(9) << "VERSION"
      << std::setw(6) << "ABI" << "CAPABILITIES\n";
  for (const auto& p : listing.plugins) {
    out << "  " << std::setw(30) << p->name << std::setw(11) << dt::kind_name(p->kind) << std::setw(9) << p->version
        << std::setw(6) << dt::abi_text(p->abi_version) << dt::capability_names(p->kind, p->capabilities) << "\n"
        << "  " << std::setw(30) << "" << p->description << "  [" << p->path.filename().string() << "]\n";
  }
  if (!listing.refusals.empty()) {
    out << "\nRefused (" << listing.refusals.size() << "):\n";
    for (const auto& r : listing.refusals)
      out << "  " << r.path.string() << (r.name.empty() ? "" : " (" + r.name + ")") << ": " << r.reason << "\n";
  }
}

// What the command line changes in a config, all applied as it is resolved (the config is then
// never changed again): key.path=value settings; simulate's --worlds, --threads and --duration as
// the settings simulate.*; --seed and --controller as a dt::RunVariant (their own run directories).
struct Overrides {
  std::vector<std::string> settings;  // key.path=value, over the file (checked by the schema as it is)
  long seed = -1;
  std::string controller;
  unsigned simulate_worlds = 0, simulate_threads = 0;
  double simulate_duration = -1;

  std::vector<std::string> all_settings() const {
    std::vector<std::string> all = settings;
    if (simulate_worlds > 0) all.push_back("simulate.worlds=" + std::to_string(simulate_worlds));
    if (simulate_threads > 0) all.push_back("simulate.threads=" + std::to_string(simulate_threads));
    if (simulate_duration >= 0) {
      std::ostringstream d;
      d << std::setprecision(17) << simulate_duration;
      all.push_back("simulate.duration_s=" + d.str());
    }
    return all;
  }
  dt::ExperimentConfig load(const std::string& config_path) const {
    return dt::load_config(config_path, all_settings(), dt::RunVariant{seed, controller});
  }
};

// Loads the plugins a config asks for (its search path and --plugin-path), then the experiment.
void load_plugins(const dt::ExperimentConfig& config, dt::PluginHost& host, const std::vector<std::string>& extra_paths) {
  std::vector<fs::path> path(extra_paths.begin(), extra_paths.end());
  for (const auto& p : dt::plugin_search_path(config.plugins, config.source)) path.push_back(p);
  host.search(path);  // each plugin's library is loaded when the experiment asks for it
}

dt::Experiment prepare_with_plugins(const dt::ExperimentConfig& config, dt::PluginHost& host,
                                    const std::vector<std::string>& extra_paths) {
  load_plugins(config, host, extra_paths);
  return dt::prepare_experiment(config, host);
}

dt::Experiment load_experiment(const std::string& config_path, const Overrides& overrides, dt::PluginHost& host,
                               const std::vector<std::string>& extra_paths) {
  return prepare_with_plugins(overrides.load(config_path), host, extra_paths);
}

// Retargets human references to the experiment's hand: writes references.path and, per frame,
// the keypoint residuals and penetration to <run_dir>/retarget_residuals.csv; prints a summary.
void retarget_and_write(const dt::Experiment& e, const dt::ReferenceSet& human) {
  std::vector<dt::RetargetReport> reports;
  const dt::ReferenceSet robot = dt::retarget_references(e, human, dt::retarget_options(e.config.retarget), &reports, e.config.env.threads);
  dt::write_references(e.config.references.path, robot);
  static const char* const names[21] = {"wrist", "thumb1", "thumb2", "thumb3", "thumb_tip", "index1", "index2",
                                        "index3", "index_tip", "middle1", "middle2", "middle3", "middle_tip",
                                        "ring1", "ring2", "ring3", "ring_tip", "pinky1", "pinky2", "pinky3",
                                        "pinky_tip"};
  std::ostringstream csv;
  csv << "sequence,frame";
  for (const auto& [k, v] : reports.front().median_residual) csv << "," << names[k] << "_mm";
  csv << ",penetration_mm\n" << std::setprecision(4);
  for (const dt::RetargetReport& r : reports) {
    const std::size_t M = r.median_residual.size();
    for (std::size_t t = 0; t < r.frames; ++t) {
      csv << r.sequence << "," << t;
      for (std::size_t j = 0; j < M; ++j) csv << "," << 1000 * r.residuals[t * M + j];
      csv << "," << 1000 * r.penetration[t] << "\n";
    }
  }
  dt::RunOutputs out(e.config.run_dir);
  out.write("retarget_residuals.csv", csv.str());
  out.commit();
  const std::string csv_path = (fs::path(e.config.run_dir) / "retarget_residuals.csv").string();
  std::cout << "median keypoint residual (mm) per sequence, " << e.hand.plugin_name << "; pen: deepest point of the "
            << "hand inside the object (mm)\n" << std::left << std::setw(34) << "sequence" << std::right
            << std::setw(8) << "frames" << std::setw(10) << "frames/s" << std::setw(7) << "scale" << std::setw(7) << "pen";
  for (const auto& [k, v] : reports.front().median_residual) std::cout << std::setw(11) << names[k];
  std::cout << "\n" << std::fixed;
  std::size_t frames = 0;
  double seconds = 0;
  for (const dt::RetargetReport& r : reports) {
    std::cout << std::left << std::setw(34) << r.sequence << std::right << std::setw(8) << r.frames
              << std::setprecision(0) << std::setw(10) << r.frames / r.seconds << std::setprecision(2)
              << std::setw(7) << r.scale << std::setprecision(1) << std::setw(7) << 1000 * r.max_penetration
              << std::setprecision(2);
    for (const auto& [k, v] : r.median_residual) std::cout << std::setw(11) << 1000 * v;
    std::cout << "\n";
    frames += r.frames;
    seconds += r.seconds;
  }
  std::cout << std::setprecision(0) << frames << " frames in " << std::setprecision(2) << seconds << " s ("
            << std::setprecision(0) << frames / seconds << " frames/s on one core)\n"
            << "wrote " << e.config.references.path << ": " << robot.sequences.size() << " robot references; "
            << "per-frame residuals in " << csv_path << "\n";
  for (const std::string& w : dt::joint_limit_warnings(e.scene, e.hand, reports)) dt::log::write(dt::log::Level::warning, "retarget", w);
}

// The eval stage's controller: replay, or a trained policy from its checkpoint.
std::unique_ptr<dt::Controller> make_controller(const dt::Experiment& e) {
  if (e.config.eval.controller == "replay") return std::make_unique<dt::ReplayController>();
  if (e.config.eval.controller == "demonstration") return std::make_unique<dt::ReplayController>("demonstration");
  const std::string path = dt::policy_checkpoint(e.config);
  return std::make_unique<dt::LoadedPolicy>(e, path, "policy " + fs::path(path).filename().string());
}

std::string errors_text(const dt::SequenceMetrics& m) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << 100 * m.translation_error << " cm/" << std::setprecision(3) << m.rotation_error;
  return s.str();
}

void print_training(const dt::TrainResult& r, std::ostream& out) {
  const double env_share = r.env_s / r.wall_s, learner_share = r.learner_s / r.wall_s;
  const double physics_share = r.env_cpu_s > 0 ? r.physics_cpu_s / r.env_cpu_s : 0.0;
  const unsigned here = r.iterations - std::min(r.resumed_at, r.iterations);  // this run's
  const double here_transitions = r.iterations ? static_cast<double>(r.transitions) * here / r.iterations : 0.0;
  if (r.resumed_at > 0) out << "resumed at iteration " << r.resumed_at << " (last.ckpt)\n";
  out << std::fixed << std::setprecision(1) << "trained " << r.iterations << " iterations, " << r.transitions
      << " transitions" << (r.resumed_at > 0 ? " (" + std::to_string(here) + " iterations in this run)" : std::string())
      << " in " << r.wall_s << " s (" << std::setprecision(0) << (r.wall_s > 0 ? here_transitions / r.wall_s : 0.0)
      << " transitions/s): environment " << 100 * env_share << "% (of it physics " << 100 * physics_share
      << "%), learner " << 100 * learner_share << "%\n"
      << "best validation success " << std::setprecision(1) << r.best_success << "% (median T_err "
      << 100 * r.best_translation_error << " cm); " << r.supervised_references << " references supervised\n";
  if (!std::isnan(r.validation_reward))
    out << std::setprecision(3) << "validation reward per step (deterministic policy): " << r.start_validation_reward
        << " untrained, " << r.validation_reward << " at the end\n";
}

// What one flywheel stage did: its mining, its training, its controller's table.
void print_flywheel_stage(const dt::Experiment& e, const dt::FlywheelStage& s, std::ostream& out) {
  out << std::fixed << std::setprecision(1) << "stage " << s.stage << ": mined " << s.mined << " demonstrations with the "
      << s.tracker << " tracker" << (s.on_prior ? " on the prior" : "") << " in " << s.mining_s << " s: " << s.mined_successful
      << " successful (" << s.by_path << " through a homotopy path), " << s.passing << " pass the reward threshold "
      << e.config.train.demonstration_threshold << "; mean episode reward " << s.mean_reward << "; " << s.union_size
      << " demonstrations so far (" << s.union_successful << " successful)\n";
  print_training(s.trained, out);
  dt::print_metrics_table(s.eval, out);
  out << std::flush;
}

// Every option of the command line, as parsed.
struct Args {
  long seed = -1;
  std::vector<std::string> plugin_paths;
  std::string config_path;
  std::vector<std::string> settings;  // key.path=value after the config
  std::string run_dir;                // --run-dir
  unsigned worlds = 0;
  unsigned threads = 0;
  double duration = -1;
  std::string controller_choice;
  bool resume = false;
  std::string demonstrations_from;
  std::vector<std::string> view_dirs;
  std::vector<std::string> view_sequences;
  std::size_t view_max = 12;
  std::string view_out;
  std::string render_path;
  std::string render_sequence_name;
  std::vector<std::size_t> render_frames;
  bool render_no_video = false;
  dt::RenderOptions render_options;
  std::string features_encoder;
  std::string render_size;
  bool dry_run = false;
  bool probe = false;
  double hold_s = 0;
  std::string export_source;
  std::string export_format = "torchscript";
  std::string export_out;
  std::size_t export_samples = 100;
  std::string demos_in, demos_format = "robomimic", demos_out;
};

// The subcommands, to dispatch on.
struct Commands {
  CLI::App *plugins = nullptr, *schema = nullptr, *validate = nullptr, *simulate = nullptr, *generate = nullptr,
           *eval = nullptr, *sim2sim = nullptr, *track = nullptr, *train = nullptr, *flywheel = nullptr,
           *features = nullptr, *view = nullptr, *render = nullptr, *deploy = nullptr, *mine_cmd = nullptr,
           *homotopy = nullptr, *retarget = nullptr, *export_cmd = nullptr,
           *export_demos = nullptr;
};

// "dextrack 0.1.0 (commit 1a2b3c4d5e6f)", the commit where built from a git checkout.
std::string version_text() {
  const std::string commit = dt::build_commit();
  const std::string kernels = dt::blas_kernels();
  return std::string("dextrack ") + dt::build_version() + (commit.empty() ? "" : " (commit " + commit + ")") +
         (kernels.empty() ? "" : "\nBLAS kernels: " + kernels);
}

// The first word of the command line that is not an option, when it names no subcommand: what to
// say about it ("" when it is one, or there is none).
std::string unknown_command(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word == "--plugin-path") {
      ++i;
      continue;
    }
    if (word.rfind("-", 0) == 0) continue;
    if (std::find(names.begin(), names.end(), word) != names.end()) return "";
    const std::string near = dt::closest_name(word, names);
    return "unknown command '" + word + "'" + (near.empty() ? "" : " (did you mean '" + near + "'?)") +
           "; `dextrack --help` lists them";
  }
  return "";
}

// A stage's positionals: its experiment YAML, then any key.path=value settings over it; and
// --run-dir, the same as run_dir=DIR.
void add_config(CLI::App* command, Args& a) {
  command->add_option("--run-dir", a.run_dir, "write the results here instead of the config's run_dir");
  command->add_option("config", a.config_path, "experiment YAML")->required();
  command->add_option("key.path=value", a.settings,
                      "settings over the config file, checked as the file is (e.g. env.worlds=8 'eval.splits=[S0]')");
}

Commands define_commands(CLI::App& app, Args& a) {
  Commands c;
  app.add_option("--plugin-path", a.plugin_paths, "extra plugin directory or library (repeatable)");

  c.plugins = app.add_subcommand("plugins", "list the plugins found, loaded and refused (and why)");
  c.schema = app.add_subcommand("schema", "print every config key with its default and documentation");

  c.validate = app.add_subcommand("validate", "check a config against the schema and the plugins");
  add_config(c.validate, a);

  c.simulate = app.add_subcommand("simulate", "step the scene with scripted targets and summarise");
  add_config(c.simulate, a);
  c.simulate->add_option("--worlds", a.worlds, "override simulate.worlds");
  c.simulate->add_option("--threads", a.threads, "override simulate.threads");
  c.simulate->add_option("--duration", a.duration, "override simulate.duration_s");

  c.generate = app.add_subcommand("generate", "write the synthetic benchmark to references.path");
  add_config(c.generate, a);
  c.eval = app.add_subcommand("eval", "track every sequence of eval.splits; write metrics.json and a table");
  add_config(c.eval, a);
  c.eval->add_option("--seed", a.seed, "evaluate the run of `train --seed N` (<run_dir>_seed<N>/best.ckpt)");
  c.eval->add_option("--controller", a.controller_choice, "override eval.controller; results go to <run_dir>_<controller>")
      ->check(CLI::IsMember({"replay", "policy", "demonstration"}));

  c.sim2sim = app.add_subcommand("sim2sim", "replay the references in every engine of sim2sim.engines; compare");
  add_config(c.sim2sim, a);

  c.track = app.add_subcommand("track", "track references one by one (track.tracker); write demonstrations");
  add_config(c.track, a);

  c.train = app.add_subcommand("train", "train a policy with the learner (PPO + imitation); train.csv, checkpoints");
  add_config(c.train, a);
  c.train->add_flag("--resume", a.resume, "continue from <run_dir>/last.ckpt");
  c.train->add_option("--seed", a.seed, "override learner.seed; results go to <run_dir>_seed<N>");
  c.flywheel = app.add_subcommand("flywheel", "the data flywheel: stages 1..flywheel.stages of drawing, mining, training, evaluating (resumes)");
  add_config(c.flywheel, a);
  c.flywheel->add_flag("--resume", a.resume, "accepted; a flywheel always resumes from its run directory");
  c.flywheel->add_option("--seed", a.seed,
                         "override learner.seed; results go to <run_dir>_seed<N>. The references drawn and mined keep "
                         "flywheel.seed and track.seed, so seeds compare learners on the same demonstrations");
  c.flywheel->add_option("--demonstrations", a.demonstrations_from, "reuse this demonstrations file instead of mining");
  c.features = app.add_subcommand("features", "train the object encoder on the references' objects; cache their features");
  add_config(c.features, a);
  c.features->add_option("--encoder", a.features_encoder,
                         "encode the references' objects with this trained encoder (a <features>.encoder.ckpt), no training: new "
                         "objects for a trained policy");
  c.export_cmd = app.add_subcommand("export", "write a trained policy as a standard file (TorchScript), with a JSON spec of its inputs and outputs");
  c.export_cmd->add_option("source", a.export_source, "a run directory of `dextrack train` (its best.ckpt) or a checkpoint in one")->required();
  c.export_cmd->add_option("--format", a.export_format, "torchscript")->check(CLI::IsMember({"torchscript", "onnx"}));
  c.export_cmd->add_option("--out", a.export_out, "where to write policy.pt, policy.json, policy_check.h5 (default: <run_dir>/export)");
  c.export_cmd->add_option("--samples", a.export_samples, "observations recorded into policy_check.h5")->check(CLI::PositiveNumber);
  c.export_demos = app.add_subcommand("export-demos", "write demonstrations in another tool's layout (robomimic's HDF5), with the observations of their replay");
  add_config(c.export_demos, a);
  c.export_demos->add_option("--demonstrations", a.demos_in, "the demonstrations file (default: train.demonstrations, else <run_dir>/<track.demonstrations>)");
  c.export_demos->add_option("--format", a.demos_format, "robomimic")->check(CLI::IsMember({"robomimic"}));
  c.export_demos->add_option("--out", a.demos_out, "the file to write (default: <demonstrations>.robomimic.hdf5)");
  c.view = app.add_subcommand("view", "write RUN_DIR/viewer.html: a self-contained browser replay of an eval run");
  c.view->add_option("run_dirs", a.view_dirs, "run directories of `dextrack eval` (several: methods side by side)")->required();
  c.view->add_option("--out", a.view_out, "where to write the page (default: <first run_dir>/viewer.html)");
  c.view->add_option("--sequences", a.view_sequences, "sequences to include, by name (default: the first --max)");
  c.view->add_option("--max", a.view_max, "how many sequences when --sequences is not given");
  c.render = app.add_subcommand("render", "PNG frames, a contact sheet and an MP4 of a run's rollout or of a reference file");
  c.render->add_option("path", a.render_path, "a run directory of `dextrack eval`, or a reference file (HDF5)")->required();
  c.render->add_option("--sequence", a.render_sequence_name, "which sequence (default: the first)");
  c.render->add_option("--frames", a.render_frames, "frames for the PNGs and the contact sheet (default: 6 evenly spaced)")
      ->delimiter(',');
  c.render->add_flag("--no-video", a.render_no_video, "skip the MP4");
  c.render->add_option("--camera", a.render_options.camera, "follow-object (default), follow-hand, or fixed (the whole motion in view)")
      ->check(CLI::IsMember(dt::camera_modes()));
  c.render->add_option("--size", a.render_size, "picture size WIDTHxHEIGHT (default 480x360)");
  c.render->add_option("--distance", a.render_options.distance, "camera distance (m; default 0.6, fitted to the motion when fixed)");
  c.render->add_option("--azimuth", a.render_options.azimuth_deg, "camera azimuth (deg; default 125)");
  c.render->add_option("--elevation", a.render_options.elevation_deg, "camera elevation (deg; default -28, looking down)");
  c.deploy = app.add_subcommand("deploy", "the 60 Hz control loop on a real hand (deploy.*); --dry-run: the robot plugin's stand-in, simulated perception");
  add_config(c.deploy, a);
  c.deploy->add_flag("--dry-run", a.dry_run, "run against the robot plugin's stand-in for its device, deploy.dry_run_arm and deploy.dry_run_perception");
  c.deploy->add_flag("--probe", a.probe, "only check the robot's device: the adapter, every motor's answer and settings; writes and moves nothing");
  c.deploy->add_option("--hold", a.hold_s, "only bring the robot up (torque on where it is) and hold for SECONDS, printing each joint's drift")
      ->check(CLI::PositiveNumber);
  c.deploy->add_option("--seed", a.seed, "deploy the run of `train --seed N` (<run_dir>_seed<N>/best.ckpt)");
  c.mine_cmd = app.add_subcommand("mine", "a mining stage: track.* references one per task, resumable; under mpirun, split across ranks");
  add_config(c.mine_cmd, a);
  c.homotopy = app.add_subcommand("homotopy", "homotopy path search over track.* references (homotopy.*): paths, effective parents");
  add_config(c.homotopy, a);
  c.retarget = app.add_subcommand("retarget", "retarget human references (retarget.input) into references.path");
  add_config(c.retarget, a);
  return c;
}

int run_plugins(const Args& a, const Overrides&, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  std::vector<fs::path> path(plugin_paths.begin(), plugin_paths.end());
  for (const auto& p : dt::PluginHost::default_search_path()) path.push_back(p);
  host.search(path);
  print_plugins(host, std::cout);
  return 0;
}

int run_schema(const Args&, const Overrides&, dt::PluginHost&, const dt::cli::Ranks&) {
  std::cout << dt::config_schema();
  return 0;
}

int run_validate(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  const dt::ExperimentConfig& c = e.config;
  // Every check that needs no simulation, so a config that passes does not fail at the first real
  // command: the run directory, the learner's options, the references and their splits (those the
  // file names), the checkpoint eval would load. Files a stage writes first are noted, not refused.
  if (fs::exists(c.run_dir) && !fs::is_directory(c.run_dir))
    throw dt::ConfigError(c.where("run_dir") + ": " + c.run_dir + " is a file, not a run directory");
  std::vector<std::string> notes;
  if (e.learner) (void)dt::make_learner(e, dt::observation_size(e.scene.dof_count(), e.hand.fingertips.size(), c.env.goal_rotation), e.scene.dof_count());
  const bool features_ready = !c.env.object_features || fs::exists(dt::features_path(c.features, c.references));
  if (!features_ready) notes.push_back("object features " + dt::features_path(c.features, c.references) + ": not there yet (`dextrack features CONFIG`)");
  if (fs::exists(c.references.path)) {
    const dt::ReferenceSet refs = dt::load_experiment_references(e);  // hand, joint order, checksums, values
    const std::size_t evaluated = dt::select_splits(refs, c.eval, c.source).size();
    const auto named = [&](const char* key) { return c.source.locations.count(key) > 0; };
    if (named("train.split") || named("train.sequences")) (void)dt::training_references(e.config.train, e.config.source, refs);
    if (named("train.validation_split")) (void)dt::validation_references(e.config.train, e.config.source, refs);
    notes.push_back("references " + c.references.path + ": " + std::to_string(refs.sequences.size()) + " sequences; eval takes " +
                    std::to_string(evaluated));
  } else {
    notes.push_back("references " + c.references.path + ": not there yet (`dextrack generate CONFIG` or an importer writes them)");
  }
  if (c.eval.controller == "policy") {
    const std::string checkpoint = dt::policy_checkpoint(c);
    if (fs::exists(checkpoint) && features_ready) {
      (void)dt::LoadedPolicy(e, checkpoint, "policy");  // the envelope, the learner, the dimensions
      notes.push_back("checkpoint " + checkpoint + ": loads");
    } else if (!c.eval.checkpoint.empty() && !fs::exists(checkpoint)) {
      throw dt::ConfigError(c.where("eval.checkpoint") + ": " + checkpoint + ": no such checkpoint");
    } else if (!fs::exists(checkpoint)) {
      notes.push_back("checkpoint " + checkpoint + ": not there yet (`dextrack train CONFIG`)");
    }
  }
  if (c.eval.controller == "demonstration") {
    if (fs::exists(c.eval.demonstrations))
      notes.push_back("demonstrations " + c.eval.demonstrations + ": " +
                      std::to_string(dt::read_demonstrations(c.eval.demonstrations).by_reference.size()) + " references");
    else
      notes.push_back("demonstrations " + c.eval.demonstrations + ": not there yet (`dextrack track CONFIG`)");
  }
  std::cout << config_path << ": OK (" << e.physics->name << ", " << e.hand_plugin->name << ", "
            << e.scene.bodies.size() << " bodies, " << e.scene.dof_count() << " hand DoF)\n";
  for (const std::string& n : notes) std::cout << "  " << n << "\n";
  return 0;
}

int run_simulate(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  const fs::path run_dir(e.config.run_dir);
  const dt::SimulateSummary s = dt::run_simulate(e);
  dt::print_summary(s, std::cout);
  dt::RunOutputs out(run_dir);
  dt::write_run_config(out, e.config);
  out.write("simulate.json", dt::summary_json(s));
  out.commit();
  std::cout << "results in " << run_dir.string() << "/ (config.yaml, simulate.json)\n";
  return 0;
}

int run_generate(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  dt::GenerateReport report;
  const bool human = e.config.generate.source == "human";
  if (human && e.config.retarget.input.empty())
    throw dt::ConfigError(e.config.where("retarget.input") +
                          ": generate.source human writes the human references there; name a file");
  const dt::ReferenceSet robot = dt::generate_benchmark(e, &report);
  if (robot.sequences.empty())  // refused before anything is written: an existing file stays
    throw dt::ConfigError(e.config.where("generate") + ": every sequence count (train, val, s0..s3) is 0: nothing to write");
  const dt::ReferenceSet set = human ? dt::human_references(e, robot) : robot;
  const std::string& path = human ? e.config.retarget.input : e.config.references.path;
  dt::write_references(path, set);
  std::cout << "wrote " << path << ": " << report.sequences << (human ? " human" : "") << " sequences of "
            << set.objects.size() << " objects (" << report.rejected_objects << " of " << report.objects
            << " drawn objects redrawn: no grasp) in " << std::fixed << std::setprecision(1) << report.seconds << " s\n";
  if (!report.redrawn_motions.empty()) {
    std::cout << "motions drawn again:";
    for (const auto& [why, n] : report.redrawn_motions) std::cout << " " << n << " (" << why << ")";
    std::cout << "\n";
  }
  if (!report.grasp_shove_m.empty()) {
    std::vector<double> shove = report.grasp_shove_m;
    std::sort(shove.begin(), shove.end());
    std::cout << "grasps (generate.grasp " << e.config.generate.grasp << "):";
    for (const auto& [kind, ids] : report.grasp_kinds) {
      std::cout << " " << ids.size() << " " << kind;
      if (kind == e.config.generate.grasp) continue;
      for (std::size_t i = 0; i < ids.size(); ++i) std::cout << (i ? ", " : " (") << ids[i];  // the fallbacks, by name
      std::cout << ")";
    }
    std::vector<double> turn = report.grasp_turn_deg;
    std::sort(turn.begin(), turn.end());
    std::cout << "; the closing slides the object " << std::setprecision(1) << 100 * shove[shove.size() / 2]
              << " cm (median), " << 100 * shove.back() << " cm (most); turned " << std::setprecision(0) << dt::kGraspTurnTestDeg
              << " deg, the grasp lets it turn " << turn[turn.size() / 2] << " deg in the hand (median), " << turn.back()
              << " deg (most)\n";
  }
  dt::print_motion_statistics(dt::motion_statistics(robot), std::cout);
  if (human) {
    std::cout << "human hand: wrist to middle fingertip " << std::setprecision(3) << dt::human_hand_length()
              << " m; " << e.hand.plugin_name << "'s is " << dt::robot_hand_length(e.scene, e.hand)
              << " m (retarget.scale 0 uses their ratio)\n";
    retarget_and_write(e, set);  // the robot references every later stage reads
  }
  return 0;
}

int run_eval(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  const dt::ReferenceSet refs = dt::load_experiment_references(e);
  std::vector<const dt::Reference*> sequences = dt::select_splits(refs, e.config.eval, e.config.source);
  const std::unique_ptr<dt::Controller> chosen_controller = make_controller(e);
  dt::Controller& replay = *chosen_controller;
  const fs::path run_dir(e.config.run_dir);
  // The demonstration controller: the selected sequences that have a demonstration, each on its targets.
  const bool demonstration = e.config.eval.controller == "demonstration";
  const dt::DemonstrationSet demos =
      demonstration ? dt::read_demonstrations(e.config.eval.demonstrations) : dt::DemonstrationSet{};
  if (demonstration) {
    const std::size_t selected = sequences.size();
    sequences = dt::demonstrated(sequences, demos);
    if (sequences.empty())
      throw dt::ConfigError(e.config.where("eval.demonstrations") + ": " + e.config.eval.demonstrations +
                            " demonstrates none of the " + std::to_string(selected) + " sequences eval selects");
    std::cout << e.config.eval.demonstrations << ": demonstrates " << sequences.size() << " of the " << selected
              << " selected sequences\n";
  }
  const auto baselines_at = [&](double finger_offset) {
    return demonstration ? dt::demonstration_baselines(sequences, demos, finger_offset, e.config.eval.seed)
                         : dt::Baselines{};
  };
  if (!e.config.eval.perturbation.empty()) {
    // Robustness: the same evaluation at every noise level of one perturbation.
    std::ostringstream table;
    nlohmann::json json;
    table << "controller: " << replay.name() << ", perturbation: " << e.config.eval.perturbation << "\n"
          << std::setw(10) << "level" << std::setw(8) << "seqs" << std::setw(11) << "T_err(cm)" << std::setw(9)
          << "R_err" << std::setw(12) << "succ 20deg" << std::setw(12) << "succ 40deg\n" << std::fixed;
    for (double level : e.config.eval.levels) {
      const bool on_targets = e.config.eval.perturbation == "finger_offset";
      const dt::ReferenceSet noisy = on_targets ? refs
                                                : dt::perturb(refs, e.config.eval.perturbation, level, e.config.eval.seed,
                                                              e.scene, e.hand.palm_normal);
      std::vector<const dt::Reference*> chosen = dt::select_splits(noisy, e.config.eval, e.config.source);
      if (demonstration) chosen = dt::demonstrated(chosen, demos);
      const dt::Baselines baselines = baselines_at(on_targets ? level : 0.0);
      const dt::EvalResult r = dt::evaluate(e, noisy, chosen, replay, false, true, demonstration ? &baselines : nullptr);
      const dt::SplitMetrics s = dt::summarise_every("all", r.sequences);
      table << std::defaultfloat << std::setprecision(4) << std::setw(10) << level << std::fixed << std::setw(8)
            << s.sequences << std::setprecision(2)
            << std::setw(11) << 100 * s.translation_error << std::setprecision(4) << std::setw(9) << s.rotation_error
            << std::setprecision(2) << std::setw(12) << s.success_rate[0] << std::setw(11) << s.success_rate[1] << "\n";
      json["levels"].push_back({{"level", level}, {"T_err_cm", 100 * s.translation_error},
                                {"R_err_rad", s.rotation_error}, {"success_percent", s.success_rate}});
    }
    json["perturbation"] = e.config.eval.perturbation;
    json["controller"] = replay.name();
    dt::RunOutputs out(run_dir);
    dt::write_run_config(out, e.config);
    out.write("robustness.json", json.dump(2) + "\n");
    out.write("robustness.txt", table.str());
    dt::write_report(out);
    out.commit();
    std::cout << table.str() << "results in " << run_dir.string() << "/ (report.html, robustness.json, robustness.txt)\n";
    return 0;
  }
  const dt::Baselines baselines = baselines_at(0.0);
  const dt::EvalResult result =
      dt::evaluate(e, refs, sequences, replay, /*record=*/true, true, demonstration ? &baselines : nullptr);
  // Staged and committed together: a failure on the way leaves the run's earlier results whole.
  dt::RunOutputs out(run_dir);
  dt::write_run_config(out, e.config);
  dt::write_run_metrics(out, result, e);
  dt::write_run_recording(out, result, refs, sequences);
  std::ostringstream table;
  dt::print_metrics_table(result, table);
  dt::write_viewer(e, out);
  dt::write_report(out);
  out.commit();
  std::cout << table.str() << "results in " << run_dir.string()
            << "/ (report.html, viewer.html, metrics.json, metrics.txt, rollouts.h5, references.h5, config.yaml)\n";
  return 0;
}

int run_deploy(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const auto& dry_run = a.dry_run;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  if (a.probe) return dt::cli::probe_command(e, host, dry_run);
  if (a.hold_s > 0) return dt::cli::hold_command(e, host, dry_run, a.hold_s);
  const std::unique_ptr<dt::Controller> controller = make_controller(e);
  return dt::cli::deploy_command(e, *controller, host, dry_run);
}

int run_sim2sim(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::ExperimentConfig config = overrides.load(config_path);
  load_plugins(config, host, plugin_paths);
  const dt::Sim2SimResult result = dt::run_sim2sim(config, host);
  std::ostringstream table;
  dt::print_sim2sim(result, table);
  const fs::path run_dir(config.run_dir);
  dt::RunOutputs out(run_dir);
  dt::write_run_config(out, config);
  out.write("sim2sim.json", dt::sim2sim_json(result));
  out.write("sim2sim.txt", table.str());
  out.commit();
  std::cout << table.str() << "results in " << run_dir.string() << "/ (config.yaml, sim2sim.json, sim2sim.txt)\n";
  return 0;
}

// Under mpirun: the worlds split evenly, and the learner can learn across ranks.
void check_ranks(const dt::Experiment& e, const dt::cli::Ranks& ranks) {
  (void)dt::worlds_per_rank(e.config.env, e.config.source, &ranks);
  if (ranks.ranks() > 1 && !dt::require_learner(e).has(DT_LEARNER_CAP_COLLECTIVE))
    throw dt::ConfigError(e.config.where("learner.plugin") + ": " + e.learner->name + " cannot learn across " +
                          std::to_string(ranks.ranks()) + " ranks (it lacks capability collective)");
}

int run_train(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks& ranks) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const auto& resume = a.resume;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  const dt::ReferenceSet refs = dt::load_experiment_references(e);
  dt::TrainRun run;
  run.references = dt::training_references(e.config.train, e.config.source, refs);
  run.validation = dt::validation_references(e.config.train, e.config.source, refs);
  run.run_dir = e.config.run_dir;
  run.resume = resume;
  run.group = &ranks;
  dt::DemonstrationSet demos;
  if (!e.config.train.demonstrations.empty()) {
    demos = dt::read_demonstrations(e.config.train.demonstrations);
    run.demonstrations = &demos;
  }
  // Everything that can refuse does so before the run directory is touched: its config.yaml must
  // keep describing the checkpoints beside it.
  const std::size_t O = dt::observation_dim(e), D = e.scene.dof_count();
  const fs::path last = fs::path(run.run_dir) / "last.ckpt";
  check_ranks(e, ranks);
  if (resume && fs::exists(last)) {
    dt::check_resumable(run.run_dir, e.config, dt::kFreeOnTrainResume, "train --resume");
    (void)dt::load_policy(e, last.string(), O, D, &ranks);
  } else {
    (void)dt::make_learner(e, O, D, &ranks);
  }
  if (ranks.rank() == 0) {  // before training: a later --resume is checked against it
    dt::RunOutputs out(run.run_dir);
    dt::write_run_config(out, e.config);
    out.commit();
  }
  const dt::TrainResult r = dt::train_policy(e, refs, run);
  if (ranks.rank() != 0) return 0;
  print_training(r, std::cout);
  dt::write_report(run.run_dir);
  std::cout << "results in " << run.run_dir << "/ (report.html, config.yaml, train.csv, last.ckpt, best.ckpt)\n";
  return 0;
}

int run_features(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  const dt::ReferenceSet refs = dt::load_experiment_references(e);
  const bool trained = !a.features_encoder.empty();
  const dt::FeaturesReport r = trained ? dt::encode_features(e, refs, a.features_encoder) : dt::compute_features(e, refs);
  std::cout << std::fixed << std::setprecision(3) << "encoded " << r.objects << " objects ("
            << (trained ? "with " + a.features_encoder : std::to_string(e.config.features.latent_dim) + "-d latent, " +
                                                             std::to_string(e.config.features.points) + " points each")
            << ") in " << std::setprecision(1) << r.wall_s << " s: reconstruction Chamfer " << std::setprecision(2)
            << 1e6 * r.loss << " mm^2, between different objects " << 1e6 * r.between_objects << " mm^2\n"
            << "wrote " << r.path << (trained ? "" : " and " + r.path + ".encoder.ckpt") << "\n";
  return 0;
}

int run_flywheel(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks& ranks) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const auto& demonstrations_from = a.demonstrations_from;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  const dt::ReferenceSet refs = dt::load_experiment_references(e);
  dt::FlywheelOptions options;
  options.demonstrations_from = demonstrations_from;
  options.on_stage = [&](const dt::FlywheelStage& s) { print_flywheel_stage(e, s, std::cout); };
  options.group = &ranks;
  check_ranks(e, ranks);
  const std::vector<dt::FlywheelStage> stages = dt::run_flywheel(e, refs, host, options);
  if (ranks.rank() != 0) return 0;
  // The last stage's rollouts, for the viewer and the report.
  const dt::FlywheelStage& last = stages.back();
  dt::RunOutputs out(last.dir);
  dt::write_run_recording(out, last.eval, refs, dt::select_splits(refs, e.config.eval, e.config.source));
  dt::write_viewer(e, out);
  dt::write_report(out);
  out.commit();
  if (stages.size() > 1) {
    print_flywheel_table(stages, std::cout);
    std::cout << "(succ%: success at the two thresholds per split, of the stage's controller)\n";
  }
  std::cout << "results in " << e.config.run_dir
            << (stages.size() > 1 ? "/ (flywheel.txt, flywheel.json, stage*/: demonstrations.h5, best.ckpt, metrics.json; "
                                    "the last stage's report.html, viewer.html)\n"
                                  : "/ (report.html, viewer.html, demonstrations.h5, train.csv, best.ckpt, metrics.json, "
                                    "metrics.txt, flywheel.txt)\n");
  return 0;
}

int run_render(const Args& a, const Overrides&, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& render_path = a.render_path;
  const auto& render_sequence_name = a.render_sequence_name;
  const auto& render_frames = a.render_frames;
  const auto& render_no_video = a.render_no_video;
  // A run directory: its rollout, the reference ghosted; a reference file: the reference alone.
  const bool run = fs::is_directory(render_path);
  dt::ExperimentConfig config;
  std::optional<dt::ReferenceSet> file;
  if (run) {
    const fs::path c = fs::path(render_path) / "config.yaml";
    if (!fs::exists(c)) throw dt::InputError(c.string() + ": missing; is " + render_path + " a run directory of `dextrack eval`?");
    config = dt::load_config(c.string());
  } else {
    if (!fs::exists(render_path)) throw dt::InputError(render_path + ": no such run directory or reference file");
    file = dt::read_references(render_path, dt::ReadOptions{});
    if (file->hand != dt::kHumanHand) config.plugins.hand = file->hand;  // a human hand: keypoints, no plugin
  }
  load_plugins(config, host, plugin_paths);
  config.plugins.physics = dt::render_engine(host, config.plugins.physics);  // whichever engine ran
  const dt::Experiment e = dt::prepare_experiment(config, host);
  const bool human = file && file->hand == dt::kHumanHand;
  const dt::ReferenceSet shown = human ? std::move(*file)
                                       : dt::read_run_references(run ? (fs::path(render_path) / "rollouts.h5").string() : render_path, e);
  const dt::ReferenceSet ghosts =
      run ? dt::read_run_references((fs::path(render_path) / "references.h5").string(), e) : dt::ReferenceSet{};
  if (shown.sequences.empty()) throw dt::InputError(render_path + ": holds no sequence");
  const dt::Reference* s = render_sequence_name.empty() ? &shown.sequences.front() : shown.find(render_sequence_name);
  if (!s) throw dt::InputError(render_path + ": no sequence '" + render_sequence_name + "'");
  dt::RenderOptions ro = a.render_options;
  if (!a.render_size.empty()) {
    int w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(a.render_size.c_str(), "%dx%d%c", &w, &h, &extra) != 2 || w < 16 || h < 16 || w > 4096 || h > 4096)
      throw dt::ConfigError("render: --size '" + a.render_size + "': expected WIDTHxHEIGHT, 16 to 4096 pixels each, e.g. 640x480");
    ro.width = w, ro.height = h;
  }
  ro.out_dir = run ? (fs::path(render_path) / "frames").string() : (fs::path(render_path).parent_path() / (fs::path(render_path).stem().string() + "_frames")).string();
  ro.frames = render_frames;
  ro.video = !render_no_video;
  ro.fps = static_cast<int>(std::lround(s->fps > 0 ? s->fps : 1.0 / (e.scene.timestep_s * e.scene.substeps)));
  const dt::RenderOutput out = dt::render_sequence(e, shown, *s, run ? ghosts.find(s->name) : nullptr, ro);
  std::cout << "rendered '" << s->name << "': " << out.frames.size() << " frames in " << ro.out_dir << "/" << s->name
            << "/, contact sheet " << out.contact_sheet << (out.video.empty() ? "" : ", video " + out.video) << "\n";
  if (run) dt::write_report(render_path);  // links the frames
  return 0;
}

int run_export(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  if (a.export_format == "onnx")
    throw dt::ConfigError("--format onnx: not shipped. No Debian package can run an ONNX model to check its actions "
                          "(onnxruntime is not packaged; python3-onnx 1.12 only checks a model's structure), and an "
                          "export that cannot be checked is not offered; torch.onnx.export on policy.pt makes one");
  const fs::path source(a.export_source);
  if (!fs::exists(source))
    throw dt::InputError(source.string() + ": no such run directory or checkpoint (a run directory of `dextrack train`, or a .ckpt in one)");
  const bool is_dir = fs::is_directory(source);
  const fs::path run_dir = is_dir ? source : source.parent_path();
  const fs::path checkpoint = is_dir ? (fs::exists(source / "best.ckpt") ? source / "best.ckpt" : source / "last.ckpt") : source;
  const fs::path config = run_dir / "config.yaml";
  if (!fs::exists(checkpoint)) throw dt::InputError(checkpoint.string() + ": missing; is " + run_dir.string() + " a run directory of `dextrack train`?");
  if (!fs::exists(config)) throw dt::InputError(config.string() + ": missing (the run's config, beside its checkpoints)");
  const dt::Experiment e = load_experiment(config.string(), overrides, host, a.plugin_paths);
  const dt::ReferenceSet refs = dt::load_experiment_references(e);
  const std::string out = a.export_out.empty() ? (run_dir / "export").string() : a.export_out;
  const dt::ExportedPolicy x = dt::export_policy(e, refs, checkpoint.string(), a.export_format, out, a.export_samples);
  std::cout << "exported " << checkpoint.string() << " (" << e.learner->name << ", " << dt::observation_dim(e)
            << " observations -> " << e.scene.dof_count() << " actions)\n  " << x.policy << "  the policy ("
            << a.export_format << "; torch.jit.load)\n  " << x.spec << "  its observation slices and action rule\n  "
            << x.check << "  " << x.samples << " recorded observations and dextrack's actions on them\n";
  return 0;
}

int run_export_demos(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const dt::Experiment e = load_experiment(a.config_path, overrides, host, a.plugin_paths);
  const std::string in = !a.demos_in.empty()                         ? a.demos_in
                         : !e.config.train.demonstrations.empty() ? e.config.train.demonstrations
                                                                  : (fs::path(e.config.run_dir) / e.config.track.demonstrations).string();
  const dt::DemonstrationSet demos = dt::read_demonstrations(in);
  const dt::ReferenceSet refs = dt::load_experiment_references(e);
  const fs::path in_path(in);
  const std::string out = !a.demos_out.empty() ? a.demos_out
                                               : (in_path.parent_path() / (in_path.stem().string() + ".robomimic.hdf5")).string();
  const dt::ExportedDemonstrations x = dt::export_demonstrations_robomimic(e, refs, demos, out);
  std::cout << "wrote " << x.path << ": " << x.demos << " demos, " << x.samples << " samples in robomimic's layout "
            << "(data/demo_i/: obs/ and next_obs/ with " << x.observation_keys
            << " keys, actions, rewards, dones; mask/<split>)\n  replayed: PD targets within "
            << std::setprecision(3) << x.worst_target_error << " of the demonstrations'\n";
  return 0;
}

int run_view(const Args& a, const Overrides&, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& view_dirs = a.view_dirs;
  const auto& view_sequences = a.view_sequences;
  const auto& view_max = a.view_max;
  const auto& view_out = a.view_out;
  std::vector<dt::ExperimentConfig> configs;
  for (const std::string& dir : view_dirs) {
    const fs::path c = fs::path(dir) / "config.yaml";
    if (!fs::exists(c)) throw dt::InputError(c.string() + ": missing; is " + dir + " a run directory of `dextrack eval`?");
    configs.push_back(dt::load_config(c.string()));
  }
  load_plugins(configs.front(), host, plugin_paths);
  std::vector<dt::Experiment> experiments;
  experiments.reserve(configs.size());
  for (const dt::ExperimentConfig& c : configs) experiments.push_back(dt::prepare_experiment(c, host));
  std::vector<dt::ViewedRun> runs;
  for (std::size_t i = 0; i < view_dirs.size(); ++i) runs.push_back({&experiments[i], view_dirs[i]});
  dt::ViewOptions options;
  options.sequences = view_sequences;
  options.max_sequences = view_max;
  const std::string out =
      dt::write_viewer(runs, options, view_out.empty() ? (fs::path(view_dirs.front()) / "viewer.html").string() : view_out);
  std::cout << "wrote " << out << " (" << fs::file_size(out) / 1024 << " KiB, self-contained: open it in a browser)\n";
  return 0;
}

int run_retarget(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  if (e.config.retarget.input.empty())
    throw dt::ConfigError(e.config.where("retarget.input") + ": name the human reference file to retarget");
  dt::ReadOptions options;
  options.fps = 1.0 / (e.scene.timestep_s * e.scene.substeps);
  options.expected_hand = dt::kHumanHand;
  const dt::ReferenceSet human = dt::read_references(e.config.retarget.input, options);
  retarget_and_write(e, human);
  return 0;
}

int run_track(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks&) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  const dt::ReferenceSet refs = dt::load_experiment_references(e);
  const std::vector<const dt::Reference*> chosen = dt::select_track_references(e.config.track, e.config.source, refs);
  const dt::TrackConfig& tc = e.config.track;
  dt::ReplayController replay;
  const dt::EvalResult before = dt::evaluate(e, refs, chosen, replay);
  const dt::EvalResult floor = dt::static_object_floor(chosen);
  const fs::path run_dir(e.config.run_dir);
  const std::unique_ptr<dt::LoadedPolicy> prior = dt::load_tracking_prior(e);
  // Each tracker from the plain reference and, with track.prior, on the prior's rollout.
  struct Variant {
    std::string tracker, label;
    bool prior;
  };
  std::vector<Variant> variants;
  for (const std::string& t : tc.tracker == "both" ? std::vector<std::string>{"sampling", "rl"}
                                                     : std::vector<std::string>{tc.tracker}) {
    variants.push_back({t, t, false});
    if (prior) variants.push_back({t, t + "+prior", true});
  }
  std::vector<std::vector<dt::Demonstration>> demos;
  for (const Variant& v : variants)
    demos.push_back(dt::cli::mine_all(e, refs, chosen, v.tracker, v.prior ? prior.get() : nullptr,
                                      (run_dir / (v.prior ? "rl_prior" : "rl")).string()));
  std::cout << std::left << std::setw(34) << "sequence" << std::right << std::setw(18) << "floor T/R err"
            << std::setw(5) << "ok" << std::setw(18) << "replay T/R err" << std::setw(5) << "ok";
  for (const Variant& v : variants)
    std::cout << std::setw(24) << (v.label + " T/R err") << std::setw(5) << "ok" << std::setw(9) << "wall s";
  std::cout << "\n" << std::fixed;
  // evaluate() lists sequences by name; chosen keeps track.sequences' order.
  const auto metrics_of = [](const dt::EvalResult& r, const std::string& name) -> const dt::SequenceMetrics& {
    const auto it = std::find_if(r.sequences.begin(), r.sequences.end(), [&](const auto& m) { return m.name == name; });
    if (it == r.sequences.end()) throw std::logic_error("no metrics for sequence '" + name + "'");
    return *it;
  };
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const dt::SequenceMetrics& b = metrics_of(before, chosen[i]->name);
    const dt::SequenceMetrics& f = metrics_of(floor, chosen[i]->name);
    std::cout << std::left << std::setw(34) << chosen[i]->name << std::right << std::setw(18) << errors_text(f)
              << std::setw(5) << (f.success[0] ? "yes" : "no") << std::setw(18) << errors_text(b) << std::setw(5)
              << (b.success[0] ? "yes" : "no");
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const dt::Demonstration& d = demos[k][i];
      std::cout << std::setw(24) << errors_text(d.metrics) << std::setw(5) << (d.success ? "yes" : "no")
                << std::setw(9) << std::setprecision(1) << d.wall_s;
    }
    std::cout << "\n";
  }
  dt::RunOutputs out(run_dir);  // the config and the demonstrations, committed together
  dt::write_run_config(out, e.config);
  const auto succeeded = [](const dt::EvalResult& r) {
    return std::count_if(r.sequences.begin(), r.sequences.end(), [](const dt::SequenceMetrics& m) { return m.success[0]; });
  };
  std::cout << "floor (static object) succeeded on " << succeeded(floor) << " of " << chosen.size()
            << ", replay on " << succeeded(before) << " of " << chosen.size() << "\n";
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const fs::path file(tc.demonstrations);
    const std::string name = variants.size() == 1 ? file.string()
                                                  : (file.stem().string() + "_" + variants[k].label + file.extension().string());
    const std::string demo_path = (run_dir / name).string();
    dt::write_demonstrations(out.stage(name), e.hand.plugin_name, dt::dof_names(e.hand), demos[k]);
    double wall = 0, reward = 0, roughness = 0;
    std::vector<double> t_err;
    std::size_t kept = 0;
    for (const auto& d : demos[k]) {
      roughness += dt::action_roughness(d);
      kept += d.success ? 1 : 0;
      wall += d.wall_s;
      reward += d.episode_reward;
      t_err.push_back(d.metrics.translation_error);
    }
    std::sort(t_err.begin(), t_err.end());
    const double n = static_cast<double>(chosen.size());
    std::cout << std::setprecision(1) << std::left << std::setw(15) << (variants[k].label + ":") << std::right
              << " succeeded on " << kept << " of " << chosen.size() << ", mean episode reward " << reward / n
              << ", median T_err " << 100 * t_err[t_err.size() / 2] << " cm, action change/RMS "
              << std::setprecision(2) << roughness / n << std::setprecision(1) << ", " << wall / n
              << " s per reference; demonstrations in " << demo_path << "\n";
  }
  out.commit();
  return 0;
}

int run_homotopy(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks& ranks) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  return dt::cli::homotopy_command(e, host, ranks);
}

int run_mine_cmd(const Args& a, const Overrides& overrides, dt::PluginHost& host, const dt::cli::Ranks& ranks) {
  const auto& plugin_paths = a.plugin_paths;
  const auto& config_path = a.config_path;
  const dt::Experiment e = load_experiment(config_path, overrides, host, plugin_paths);
  return dt::cli::mine_command(e, ranks);
}

}  // namespace

int main(int argc, char** argv) {
  const dt::cli::Ranks ranks(&argc, &argv);  // MPI, when started by mpirun
  // DEXTRACK_LOG=info shows the informational log too (why each object or motion was redrawn, ...).
  if (const char* level = std::getenv("DEXTRACK_LOG"); level && std::string(level) == "info")
    dt::log::set_min_level(dt::log::Level::info);
  CLI::App app{"dextrack: learn a neural tracking controller for dexterous hands from human references"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text());
  Args a;
  const Commands c = define_commands(app, a);
  // Every usage error exits 2, as a config error does; --help and --version exit 0.
  if (const std::string typo = unknown_command(app, argc, argv); !typo.empty()) {
    std::cerr << "error: " << typo << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (!a.run_dir.empty()) a.settings.push_back("run_dir=" + a.run_dir);

  try {
    const Overrides overrides{a.settings, a.seed, a.controller_choice, a.worlds, a.threads, a.duration};
    dt::PluginHost host;
    const std::pair<CLI::App*, int (*)(const Args&, const Overrides&, dt::PluginHost&, const dt::cli::Ranks&)> commands[] = {
        {c.plugins, run_plugins},
        {c.schema, run_schema},
        {c.validate, run_validate},
        {c.simulate, run_simulate},
        {c.generate, run_generate},
        {c.eval, run_eval},
        {c.deploy, run_deploy},
        {c.sim2sim, run_sim2sim},
        {c.train, run_train},
        {c.features, run_features},
        {c.flywheel, run_flywheel},
        {c.render, run_render},
        {c.view, run_view},
        {c.retarget, run_retarget},
        {c.track, run_track},
        {c.homotopy, run_homotopy},
        {c.mine_cmd, run_mine_cmd},
        {c.export_cmd, run_export},
        {c.export_demos, run_export_demos},
    };
    for (const auto& [command, run] : commands) {
      if (!command->parsed()) continue;
      // Only these split their work across ranks; any other would run R times over the same files.
      const bool splits = command == c.train || command == c.flywheel || command == c.mine_cmd || command == c.homotopy;
      if (ranks.ranks() > 1 && !splits) {
        if (ranks.rank() == 0)
          std::cerr << "error: dextrack " << command->get_name() << " runs in one process; under mpirun only train, "
                    << "flywheel, mine and homotopy split their work across ranks\n";
        return 2;
      }
      return run(a, overrides, host, ranks);
    }
  } catch (const dt::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
