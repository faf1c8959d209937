// Experiment configuration: typed structs, read from YAML with every key checked. The keys, their
// defaults and their documentation live in one place, config.cpp's visit() functions, which both
// read a file and print the schema (`dextrack schema`).
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace dt {

// The reward's weights (reward.hpp states the formula) and the residual action rule's speeds
// (residual_action.hpp): config values, so that config includes no task rule.
struct RewardConfig {
  double hand_weight = 0.5;
  double wrist_position_weight = 0.6;
  double wrist_rotation_weight = 0.1;
  double finger_weight = 0.1;
  double affinity_weight = 0.3;
  double fingertip_cap = 0.6;
  double palm_cap = 0.5;
  double contact_palm_distance = 0.12;
  double contact_finger_distance = 0.48;
  double object_position_weight = 2.0;
  bool object_position_gated = true;  // the object term only in contact (DexTrack); false: always
  double object_rotation_weight = 0.0;
  double bonus_distance = 0.05;
};

struct ResidualActionConfig {
  double wrist_translation_speed = 0.5;  // speed_scale of the 3 wrist translations
  double wrist_rotation_speed = 0.5;     // of the 3 wrist rotations
  double finger_speed = 20.0;            // of every finger joint
  double residual_decay = 0.0;           // share of the cumulative residual dropped each step (DexTrack: 0)
  // A constant offset of the baseline's hand targets (one per DoF, the hand's order), ramped in
  // linearly between two reference frames (core/task/grasp_offset.hpp); [] = none.
  std::vector<double> grasp_offset;
  std::array<double, 2> grasp_offset_ramp{30.0, 50.0};
  // How far the baseline drives each finger that touches the object inside it (m; 0 = not at all),
  // ramped in over squeeze_frames frames as the touch begins (core/env/reference_baseline.hpp).
  double squeeze = 0.0;
  double squeeze_touch = 0.004;  // m: a finger sphere this close to the surface touches it
  double squeeze_frames = 10.0;
};

struct PluginsConfig {
  std::string physics = "dextrack.physics.mujoco";
  std::string hand = "dextrack.hand.allegro";
  std::vector<std::string> search_path;
};

// Optional overrides of a hand plugin's gains; unset values keep the plugin's.
struct GainsOverride {
  std::optional<double> kp, kd, effort_limit, damping, armature;
};

struct HandConfig {
  // Initial wrist: x, y, z (m), then the x, y, z wrist rotations (rad, intrinsic).
  std::array<double, 6> wrist{0.0, 0.0, 0.2, 0.0, 0.0, 0.0};
  std::vector<double> fingers;  // initial finger joints; empty = zeros clamped to the limits
  GainsOverride finger_gains, wrist_translation_gains, wrist_rotation_gains;
};

struct ObjectConfig {
  std::string shape = "box";  // box | sphere | cylinder | capsule | mesh
  std::vector<double> size{0.03, 0.03, 0.03};
  std::string mesh;           // OBJ file for shape: mesh (relative to the config file)
  double mesh_scale = 1.0;
  double density = 500.0;
  double friction = 1.0;
  std::array<double, 3> position{0.0, 0.0, 0.03};
  std::array<double, 4> orientation{1.0, 0.0, 0.0, 0.0};
};

struct TableConfig {
  bool enabled = true;
  double height = 0.0;
  std::array<double, 2> half_extent{0.5, 0.5};
  double friction = 1.0;
  double floor_depth = 0.75;  // a ground plane this far below the table top catches what falls (m); 0: none
};

struct SceneConfig {
  double timestep_s = 1.0 / 120.0;
  unsigned substeps = 2;
  std::array<double, 3> gravity{0.0, 0.0, -9.81};
  bool hand_gravity = false;
  bool hand_self_collision = false;
  HandConfig hand;
  ObjectConfig object;
  TableConfig table;
};

// The scripted grasp of `dextrack simulate`: approach, close the fingers, lift, hold.
struct GraspScriptConfig {
  std::array<double, 3> approach_offset{0.0, 0.0, -0.05};  // wrist displacement while approaching, m
  double approach_s = 0.5;
  double close_s = 0.6;
  double lift_s = 1.0;
  double lift_height = 0.15;
  std::vector<double> closed_fingers;  // finger targets when closed; empty = close_fraction of range
  double close_fraction = 0.6;
};

struct SimulateConfig {
  std::string script = "grasp_lift";  // zero | hold | grasp_lift
  double duration_s = 3.0;
  unsigned worlds = 1;
  unsigned threads = 1;
  GraspScriptConfig grasp;
  std::string export_native;  // write the engine's own model file here (relative to run_dir)
};

// Where the experiment's kinematic references live (written by `generate`, read by `eval`).
struct ReferencesConfig {
  std::string path = "data/benchmark.h5";  // relative to the working directory
};

// The synthetic benchmark (`dextrack generate`).
struct GenerateConfig {
  std::string source = "robot";  // robot: references.path | human: the human hand's keypoints to retarget.input, retargeted to references.path
  unsigned seed = 1;
  unsigned train = 120, val = 20, s0 = 30, s1 = 30, s2 = 30, s3 = 30;  // sequences per split
  unsigned instances_seen = 3;   // object instances per seen category (train, S0, S2)
  unsigned instances_val = 1;    // held-out instances per seen category (val)
  unsigned instances_novel = 2;  // new instances per category for S1 and S3
  unsigned frames_min = 180, frames_max = 600;  // 3-10 s at 60 Hz
  unsigned approach_frames = 30, close_frames = 20;
  // Motion magnitudes, after real captures (GRAB, TACO, ARCTIC): the object lifted, carried and
  // turned this far from where it rested.
  std::array<double, 2> lift_m{0.20, 0.40};      // height of a lift
  std::array<double, 2> carry_m{0.20, 0.50};     // horizontal distance of a carry (a place: up to the table's edge)
  std::array<double, 2> rotation_deg{60, 180};   // a reorientation: turn, pour, flip, new resting pose
  double max_speed_mps = 0.6;                    // peak object speed of a segment
  double max_angular_speed_dps = 180;            // peak object angular speed of a segment
  double jitter_qpos = 0.0;       // std of Gaussian noise on every hand joint, per frame (rad or m)
  double jitter_object = 0.0;     // std of noise on the object position, per frame (m)
  double penetration = 0.0;       // push the grasp this far into the object (m), like mocap error
  double max_penetration = 0.005; // a synthesised grasp deeper than this is rejected (m)
  // How a grasp is synthesised: sweep, palm down over the object and the fingers swept onto it;
  // pinch, the thumb's tip and the other fingertips placed on opposite sides by inverse kinematics.
  std::string grasp = "sweep";
  double max_shove = 0.0;  // reject a grasp whose closing slides the object further than this (m); 0 = any
  // true: the reference's object stays where it lies until the motion moves it (the hand comes to
  // it in the grasp's relative pose), not shoved across the table and up as the synthesised
  // grasp's closing shoved it (4-7 cm, up to 13 mm up).
  bool settle_in_place = false;
  // Reject a grasp that lets the object turn in the hand further than this (deg) when the lifted
  // grasp turns 60 deg about either horizontal axis; 0 = any.
  double max_grasp_turn_deg = 0.0;
};

struct EnvConfig {
  unsigned worlds = 16;
  unsigned threads = 2;
  ResidualActionConfig action;
  RewardConfig reward;
  bool early_termination = false;
  double early_termination_distance = 0.2;  // m of object position error
  bool object_features = false;             // append each object's geometry feature (features.path)
  bool goal_rotation = false;               // append the turn owed to the reference object (observation.hpp)
};

struct EvalConfig {
  std::string controller = "replay";  // replay | policy | demonstration
  std::string checkpoint;             // policy: checkpoint file; '' = <run_dir>/best.ckpt
  std::string demonstrations;         // demonstration: the demonstrations file whose targets are replayed
  std::vector<std::string> splits;  // [] = every split in the file
  std::vector<std::string> sequences;  // by name, instead of splits; [] = the splits
  std::string perturbation;         // "" | jitter | offset | penetration | outliers | finger_offset
  std::vector<double> levels;       // noise levels to evaluate (with a perturbation)
  unsigned seed = 1;
};

// Per-trajectory tracking (`dextrack track`): which references, and the sampling tracker's knobs.
struct TrackConfig {
  std::string tracker = "sampling";  // sampling | rl | both (side by side)
  unsigned rl_iterations = 60;       // PPO iterations of the RL tracker per reference
  std::vector<std::string> sequences;  // by name; [] = the first `count` of `split`
  std::string split = "train";
  unsigned count = 4;
  unsigned samples = 16;       // candidate futures per control step (candidate 0 = the plan)
  unsigned horizon = 8;        // control steps each candidate looks ahead
  double noise = 0.3;          // std of the Gaussian perturbation of the actions
  unsigned knots = 0;          // smooth perturbations: noise at this many knots over the horizon, linear between; 0 = per step
  unsigned refinements = 1;    // MPPI iterations per control step, each sampling around the last one's plan
  bool warm_start = true;      // keep the plan between steps (shifted); false: a fresh plan every step
  double temperature = 0.1;    // softmax temperature, relative to the candidates' reward spread
  double action_cost = 0.0;    // control cost per step: action_cost * mean over DoF of a^2
  unsigned robust_draws = 0;   // extra rollouts per candidate with offset finger targets; its return is the mean
  double robust_offset = 1e-3; // rad: std of those offsets (constant over a rollout, per finger joint)
  unsigned restarts = 1;       // sampling: independent tries per reference, the best kept (stops at a success)
  unsigned seed = 1;
  unsigned threads = 2;
  std::string demonstrations = "demonstrations.h5";  // inside run_dir
  std::string prior;  // checkpoint of the generalist whose rollout is the baseline; '' = none
};

// Retargeting human references (`dextrack retarget`) into references.path.
struct RetargetConfig {
  std::string input;         // human references (hand "mano"), relative to the working directory
  double scale = 0.0;        // human keypoints scaled about the wrist keypoint; 0 = auto (robot over human hand length)
  double smoothness = 1e-3;  // weight of |q - q_previous|^2
  double penetration = 1000.0; // weight of the hand geometry's depth inside the object (squared, m^2)
  double clearance = 0.0;    // m the hand's geometry keeps from the object's surface
  double approach_clearance = 0.01;  // m more while the human hand is that far clear of the object
  double contact = 0.0;  // weight of the contact term: a touching human digit's robot link keeps its gap; 0 = off
};

// The learner plugin and its options (text, checked by the plugin: `dextrack schema` lists ours).
struct LearnerConfig {
  std::string plugin = "dextrack.learner.ppo_il";
  std::map<std::string, std::string> options;
  unsigned seed = 1;
};

// `dextrack train`: PPO (+ imitation) in the batched environment.
struct TrainConfig {
  std::string mode = "generalist";     // generalist: many references | tracker: one reference
  std::string split = "train";         // the references to train on
  std::vector<std::string> sequences;  // by name; [] = the whole split (tracker: its first)
  unsigned iterations = 100;
  unsigned horizon = 32;               // control steps per world per iteration
  bool random_start = true;            // episodes start at a random frame of their reference
  std::string demonstrations;          // HDF5 demonstrations that supervise; '' = none
  double demonstration_threshold = 50; // episode reward a demonstration needs to supervise
  // target: the residual that reproduces the demonstration's PD target from the policy's own
  // cumulative residual (the paper's) | action: the demonstration's own residual action at that frame
  std::string expert_label = "target";
  // DAgger-style relabelling: this many states per iteration, drawn from the policy's own rollout
  // on any training reference, get the sampling planner's first action from that state (track.*
  // settings, a fresh plan) as their label, with weight dagger_weight; 0 = off.
  unsigned dagger_labels = 0;
  // The planner's memory in DAgger: every step of the group's first dagger_worlds worlds is
  // relabelled, each by a plan kept from that world's previous step (shifted), as the tracker keeps
  // its own, instead of a fresh plan; 0 = off.
  unsigned dagger_worlds = 0;
  double dagger_weight = 1.0;
  std::string validation_split = "val";  // held out: selects best.ckpt; never the training split
  unsigned validation_count = 20;      // references of validation_split evaluated (the first n)
  // What makes a validation the best: success (at the first threshold; ties by median T_err) or
  // reward (mean per step, early endings charged: it moves with every sequence, not in 1/n steps).
  std::string select_by = "success";
  unsigned eval_every = 10;            // iterations between validations (and at the end)
  unsigned checkpoint_every = 5;
};

// `dextrack features`: the object geometry encoder, trained on every object of the references.
struct FeaturesConfig {
  std::string plugin = "dextrack.encoder.pointnet_ae";
  std::map<std::string, std::string> options;
  std::string path;           // '' = <references.path stem>.features.h5
  unsigned points = 256;      // surface points per cloud
  unsigned latent_dim = 256;
  unsigned steps = 600;
  unsigned resample_every = 50;
  unsigned seed = 1;
};

// `dextrack flywheel`, stage 1: sample training references, mine demonstrations, train.
struct FlywheelConfig {
  unsigned samples = 20;  // training references drawn uniformly
  unsigned seed = 1;
  unsigned stages = 1;          // 1: sample, mine, train | 3: DexTrack's data flywheel
  unsigned later_samples = 20;  // references drawn in stages 2 and 3, weighted by the controller's error
  bool prior = true;            // stages 2-3 mine on the previous controller's rollout
  bool homotopy = true;         // stage 2 searches homotopy paths and trains the generator; stage 3 uses it
};

struct HomotopyConfig {
  unsigned neighbours = 3;     // nearest tasks tried as parents
  unsigned iterations = 3;     // K
  bool random_parents = true;  // also try as many random tasks (iteration 1), for comparison
  unsigned seed = 1;
  std::string generator = "dextrack.generator.diffusion";  // proposes parents; '' = none
  std::map<std::string, std::string> generator_options;
  unsigned generator_steps = 2000;  // optimisation steps, unconditional and conditional each
};

struct Sim2SimConfig {
  std::vector<std::string> engines{"dextrack.physics.mujoco", "dextrack.physics.bullet", "dextrack.physics.ode"};
};

struct DeployPluginConfig {
  std::string plugin;
  std::map<std::string, std::string> options;
};

struct DeployConfig {
  DeployPluginConfig robot{"dextrack.robot.leap_dynamixel", {}};
  DeployPluginConfig arm{"", {}};  // the robot that carries the hand (6 wrist DoF); '' = none
  std::string wrist = "arm";         // arm: the wrist DoF go to the arm (or the robot) | fixed: dropped
  DeployPluginConfig perception{"dextrack.perception.simulated", {}};
  // A dry run's stand-ins for what it does not drive: the object's pose source and the arm.
  std::string dry_run_perception = "dextrack.perception.simulated";
  std::string dry_run_arm = "dextrack.robot.simulated_arm";
  std::string target = "sim_state";  // sim_state: the sim-in-the-loop hand's state | command: the PD targets
  double rate_hz = 60;
  double finger_max_velocity = 8.0;  // rad/s, host-enforced
  double wrist_max_speed = 1.0;      // m/s, host-enforced
  double wrist_max_angular_speed = 4.0;  // rad/s, host-enforced
  double watchdog_s = 0.05;     // a cycle longer than this sends the robot to its safe state
  double hold_after_s = 0.25;   // no valid object pose for this long: hold the hand
  double abort_after_s = 2.0;   // ... for this long: give up the sequence
  double approach_s = 3.0;      // time allowed to move to the first frame at the rate limits
  bool realtime = true;         // pace the loop at rate_hz (dry runs may run as fast as they can)
  std::vector<std::string> sequences;  // by name; [] = the first `count` of eval.splits
  unsigned count = 4;
  unsigned seed = 1;                   // of the simulated perception's noise
  std::vector<double> sweep_position_noise, sweep_latency, sweep_dropout;  // robustness levels (dry run)
};

// Where each key of a resolved config was set, for error messages. A function that takes its
// slice of the config (a TrainConfig, a TrackConfig) takes this beside it when it can refuse a value.
struct ConfigSource {
  std::string file;                               // the file it was read from
  std::map<std::string, std::string> locations;   // key path -> "file:line:column" or "override N"
  std::string where(const std::string& key) const;  // "file:line:col: key"
};

struct ExperimentConfig {
  std::string experiment = "experiment";
  std::string run_dir;  // default runs/<experiment>
  PluginsConfig plugins;
  SceneConfig scene;
  SimulateConfig simulate;
  ReferencesConfig references;
  GenerateConfig generate;
  EnvConfig env;
  EvalConfig eval;
  Sim2SimConfig sim2sim;
  TrackConfig track;
  RetargetConfig retarget;
  LearnerConfig learner;
  TrainConfig train;
  FlywheelConfig flywheel;
  FeaturesConfig features;
  DeployConfig deploy;
  HomotopyConfig homotopy;

  ConfigSource source;
  std::vector<std::string> overrides;  // the command line's key.path=value settings, in order
  std::string where(const std::string& key) const { return source.where(key); }
};

// Reads and checks a YAML experiment; throws ConfigError naming file, line, key and expectation.
// `overrides` are key.path=value settings (the value is YAML: 8, true, [S0, S1], {kp: 2}) applied
// over the file before it is read, so the schema checks them as it checks the file; an error in
// the n-th names it "override n".
// What a command line asks of an experiment besides settings, resolved with it (the config is
// never changed afterwards): --seed N sets learner.seed and puts the results in <run_dir>_seed<N>;
// --controller C sets eval.controller and, where the file configures another, puts them in
// <run_dir>_<C> (the configured controller's results stay where they are).
struct RunVariant {
  long seed = -1;          // -1: the file's learner.seed
  std::string controller;  // '': the file's eval.controller
};
ExperimentConfig load_config(const std::string& path, const std::vector<std::string>& overrides = {},
                             const RunVariant& variant = {});
ExperimentConfig parse_config(const std::string& yaml_text, const std::string& source_name,
                              const std::vector<std::string>& overrides = {}, const RunVariant& variant = {});

// Every key with its type, default and documentation, as YAML comments.
std::string config_schema();

// The resolved configuration as YAML (written into the run directory).
std::string to_yaml(const ExperimentConfig& config);

// The keys whose values differ between two resolved configurations (to_yaml's), as
// "key.path: before -> after", in the schema's order. A key the first lacks (a config written by
// an older version) is not a difference. ConfigError naming `before_name` when it is not YAML.
std::vector<std::string> config_differences(const std::string& before_yaml, const std::string& after_yaml,
                                            const std::string& before_name);

// The checkpoint eval, deploy and report use with eval.controller: policy: eval.checkpoint, or
// <run_dir>/best.ckpt.
std::string policy_checkpoint(const ExperimentConfig& config);

}  // namespace dt
