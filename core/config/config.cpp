#include "core/config/config.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/spelling.hpp"

namespace dt {
namespace {

// --- checks a key may carry ------------------------------------------------------------------
struct Range {
  double lo, hi;
};
struct Choices {
  std::vector<std::string> values;
};
struct Count {
  std::size_t min, max;
};

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

// ============================================================================================
// The schema: every key, its default (the struct's initialiser) and its documentation.
// ============================================================================================
template <class V>
void visit(V& v, PluginsConfig& c) {
  v.key("physics", c.physics, "physics plugin, by name (`dextrack plugins` lists them)");
  v.key("hand", c.hand, "hand plugin, by name");
  v.key("search_path", c.search_path, "extra plugin directories, searched before the default path");
}

template <class V>
void visit(V& v, GainsOverride& c) {
  v.key("kp", c.kp, "stiffness (N m/rad or N/m); unset = the hand plugin's", Range{0, 1e7});
  v.key("kd", c.kd, "PD damping (N m s/rad or N s/m)", Range{0, 1e6});
  v.key("effort_limit", c.effort_limit, "actuator force/torque limit (N m or N)", Range{0, 1e6});
  v.key("damping", c.damping, "passive joint damping", Range{0, 1e6});
  v.key("armature", c.armature, "reflected rotor inertia added to the joint", Range{0, 1e3});
}

template <class V>
void visit(V& v, HandConfig& c) {
  v.key("wrist", c.wrist, "initial wrist: x, y, z (m), then rotations about x, y, z (rad, intrinsic)",
        Range{-10, 10});
  v.key("fingers", c.fingers, "initial finger joints in the hand's DoF order; [] = zeros clamped to limits");
  v.section("finger_gains", c.finger_gains, "overrides for every finger joint");
  v.section("wrist_translation_gains", c.wrist_translation_gains, "overrides for the 3 wrist translations");
  v.section("wrist_rotation_gains", c.wrist_rotation_gains, "overrides for the 3 wrist rotations");
}

template <class V>
void visit(V& v, ObjectConfig& c) {
  v.key("shape", c.shape, "box | sphere | cylinder | capsule | mesh",
        Choices{{"box", "sphere", "cylinder", "capsule", "mesh"}});
  v.key("size", c.size,
        "box: 3 half extents; sphere: radius; cylinder, capsule: radius and half-length (m)", Range{1e-4, 1.0},
        Count{1, 3});
  v.key("mesh", c.mesh, "OBJ file of a convex object (shape: mesh), relative to this file");
  v.key("mesh_scale", c.mesh_scale, "factor applied to the mesh's vertices (0.01 for centimetres)",
        Range{1e-6, 1e3});
  v.key("density", c.density, "kg/m^3", Range{1, 1e5});
  v.key("friction", c.friction, "sliding friction coefficient", Range{0, 10});
  v.key("position", c.position, "initial position (m)", Range{-10, 10});
  v.key("orientation", c.orientation, "initial orientation, quaternion w, x, y, z (unit)", Range{-1, 1});
}

template <class V>
void visit(V& v, TableConfig& c) {
  v.key("enabled", c.enabled, "put a table under the object");
  v.key("height", c.height, "height of the table top (m)", Range{-10, 10});
  v.key("half_extent", c.half_extent, "half size of the table top in x and y (m)", Range{0.01, 100});
  v.key("friction", c.friction, "sliding friction coefficient", Range{0, 10});
  v.key("floor_depth", c.floor_depth, "a floor plane this far below the table top catches a dropped object (m; 0: no floor)",
        Range{0, 100});
}

template <class V>
void visit(V& v, SceneConfig& c) {
  v.key("timestep_s", c.timestep_s, "physics step (s); DexTrack: 1/120", Range{1e-5, 0.1});
  v.key("substeps", c.substeps, "physics steps per control step (60 Hz control with 1/120 s: 2)", Range{1, 1000});
  v.key("gravity", c.gravity, "m/s^2", Range{-100, 100});
  v.key("hand_gravity", c.hand_gravity, "false: the hand is gravity compensated (DexTrack)");
  v.key("hand_self_collision", c.hand_self_collision, "let hand links collide with each other");
  v.section("hand", c.hand, "the hand's initial state and gain overrides");
  v.section("object", c.object, "the manipulated object");
  v.section("table", c.table, "the support under the object");
}

template <class V>
void visit(V& v, GraspScriptConfig& c) {
  v.key("approach_offset", c.approach_offset, "wrist displacement during the approach (m)", Range{-2, 2});
  v.key("approach_s", c.approach_s, "duration of the approach (s)", Range{0, 100});
  v.key("close_s", c.close_s, "duration of the finger closing (s)", Range{0, 100});
  v.key("lift_s", c.lift_s, "duration of the lift (s)", Range{0, 100});
  v.key("lift_height", c.lift_height, "how far the wrist rises (m)", Range{-2, 2});
  v.key("closed_fingers", c.closed_fingers, "finger targets when closed, DoF order; [] = close_fraction");
  v.key("close_fraction", c.close_fraction, "closed target as a fraction of each finger joint's range",
        Range{0, 1});
}

template <class V>
void visit(V& v, SimulateConfig& c) {
  v.key("script", c.script, "zero: all targets 0 | hold: keep the initial pose | grasp_lift",
        Choices{{"zero", "hold", "grasp_lift"}});
  v.key("duration_s", c.duration_s, "simulated time (s)", Range{0, 3600});
  v.key("worlds", c.worlds, "independent worlds stepped side by side", Range{1, 4096});
  v.key("threads", c.threads, "worker threads stepping the worlds", Range{1, 256});
  v.section("grasp", c.grasp, "the grasp_lift script");
  v.key("export_native", c.export_native, "write the engine's own model file here (inside run_dir); '' = no");
}

template <class V>
void visit(V& v, ReferencesConfig& c) {
  v.key("path", c.path, "HDF5 reference file (docs/reference-format.md), relative to the working directory");
}

template <class V>
void visit(V& v, GenerateConfig& c) {
  v.key("source", c.source,
        "robot: robot references to references.path | human: the synthetic human hand's keypoints (same motions) "
        "to retarget.input, then retargeted (retarget.*) into references.path",
        Choices{{"robot", "human"}});
  v.key("seed", c.seed, "the same seed gives the same file", Range{0, 4e9});
  v.key("train", c.train, "training sequences (seen categories and motions)", Range{0, 100000});
  v.key("val", c.val, "validation sequences: held-out instances of seen categories, seen motions (selects checkpoints)",
        Range{0, 100000});
  v.key("s0", c.s0, "S0: seen objects, seen motions", Range{0, 100000});
  v.key("s1", c.s1, "S1: novel geometry of seen categories, seen motions", Range{0, 100000});
  v.key("s2", c.s2, "S2: seen objects, novel motions", Range{0, 100000});
  v.key("s3", c.s3, "S3: novel categories and novel motions", Range{0, 100000});
  v.key("instances_seen", c.instances_seen, "object instances per seen category", Range{1, 1000});
  v.key("instances_val", c.instances_val, "held-out instances per seen category (val)", Range{1, 1000});
  v.key("instances_novel", c.instances_novel, "novel instances per category (S1, S3)", Range{1, 1000});
  v.key("frames_min", c.frames_min, "shortest sequence (frames at 60 Hz)", Range{60, 100000});
  v.key("frames_max", c.frames_max, "longest sequence", Range{60, 100000});
  v.key("approach_frames", c.approach_frames, "frames of the approach phase", Range{1, 10000});
  v.key("close_frames", c.close_frames, "frames of the finger closing", Range{1, 10000});
  v.key("lift_m", c.lift_m, "range of a lift's height (m)", Range{0, 2});
  v.key("carry_m", c.carry_m, "range of a carry's horizontal distance (m)", Range{0, 2});
  v.key("rotation_deg", c.rotation_deg, "range of a reorientation's angle (deg)", Range{0, 180});
  v.key("max_speed_mps", c.max_speed_mps, "peak object speed within a motion segment (m/s)", Range{0.01, 10});
  v.key("max_angular_speed_dps", c.max_angular_speed_dps, "peak object angular speed within a segment (deg/s)",
        Range{1, 3600});
  v.key("jitter_qpos", c.jitter_qpos, "mocap-like noise on the hand joints (std per frame)", Range{0, 1});
  v.key("jitter_object", c.jitter_object, "noise on the object position (std per frame, m)", Range{0, 1});
  v.key("penetration", c.penetration, "push the hand this far into the object during manipulation (m)", Range{0, 0.05});
  v.key("max_penetration", c.max_penetration, "reject synthesised grasps deeper than this (m)", Range{0, 0.05});
  v.key("grasp", c.grasp,
        "sweep: palm down over the object, the fingers swept onto it | pinch: the thumb's tip and the other "
        "fingertips on opposite sides (inverse kinematics), the palm on the object's top where the fingers reach; "
        "an object with no pinch that holds is drawn again, and its last draw may take a sweep",
        Choices{{"sweep", "pinch"}});
  v.key("max_shove", c.max_shove, "reject a grasp whose closing slides the object further than this (m); 0 = any",
        Range{0, 1});
  v.key("settle_in_place", c.settle_in_place,
        "true: the reference's object lies still where it lay until the motion moves it (turned only about the vertical "
        "as the grasp turned it), the hand coming to it in the grasp's relative pose (a capture's hand closes on the "
        "object where it lies); false: it slides, rises and turns as the synthesised grasp's closing shoved it");
  v.key("max_grasp_turn_deg", c.max_grasp_turn_deg,
        "reject a grasp that lets the object turn in the hand further than this (deg, over its symmetries) when the "
        "lifted grasp turns 60 deg about either horizontal axis; 0 = any",
        Range{0, 180});
}

template <class V>
void visit(V& v, ResidualActionConfig& c) {
  v.key("wrist_translation_speed", c.wrist_translation_speed, "speed_scale of the wrist translations", Range{0, 1e3});
  v.key("wrist_rotation_speed", c.wrist_rotation_speed, "speed_scale of the wrist rotations", Range{0, 1e3});
  v.key("finger_speed", c.finger_speed, "speed_scale of the finger joints", Range{0, 1e3});
  v.key("residual_decay", c.residual_decay,
        "share of the cumulative residual dropped each control step: 0 integrates (DexTrack); > 0 bounds the drift of a "
        "biased or noisy policy",
        Range{0, 1});
  v.key("grasp_offset", c.grasp_offset,
        "added to the reference's hand targets to make the residual's baseline (one per DoF, the hand's order; "
        "tools/demo_offsets.py prints the successful demonstrations' mean); [] = the reference itself",
        Range{-10, 10});
  v.key("grasp_offset_ramp", c.grasp_offset_ramp,
        "reference frames over which grasp_offset ramps in linearly from 0 to its full value (the grasp's closing)",
        Range{0, 1e7});
  v.key("squeeze", c.squeeze,
        "m the residual's baseline drives each finger sphere that touches the object inside it, so that the hand grips "
        "what a retargeted reference only touches; 0 = the reference's fingers",
        Range{0, 0.1});
  v.key("squeeze_touch", c.squeeze_touch, "m from the object's surface within which a finger sphere touches it",
        Range{0, 0.05});
  v.key("squeeze_frames", c.squeeze_frames, "reference frames over which the squeeze ramps in (and out) as a touch "
        "begins (ends)", Range{1, 1e4});
}

template <class V>
void visit(V& v, RewardConfig& c) {
  v.key("hand_weight", c.hand_weight, "hand tracking term weight", Range{0, 1e3});
  v.key("wrist_position_weight", c.wrist_position_weight, "inside the hand term", Range{0, 1e3});
  v.key("wrist_rotation_weight", c.wrist_rotation_weight, "inside the hand term", Range{0, 1e3});
  v.key("finger_weight", c.finger_weight, "inside the hand term", Range{0, 1e3});
  v.key("affinity_weight", c.affinity_weight, "hand-object affinity term weight", Range{0, 1e3});
  v.key("fingertip_cap", c.fingertip_cap, "cap on each fingertip-object distance (m)", Range{0, 10});
  v.key("palm_cap", c.palm_cap, "cap on the palm-object distance (m)", Range{0, 10});
  v.key("contact_palm_distance", c.contact_palm_distance, "in contact: palm-object distance below (m)", Range{0, 10});
  v.key("contact_finger_distance", c.contact_finger_distance, "in contact: summed fingertip distance below (m)",
        Range{0, 10});
  v.key("object_position_weight", c.object_position_weight, "object position term weight (in contact)", Range{0, 1e3});
  v.key("object_position_gated", c.object_position_gated,
        "true: the object term applies only in contact (DexTrack) | false: always, so dropping the object never pays");
  v.key("object_rotation_weight", c.object_rotation_weight, "object orientation term weight", Range{0, 1e3});
  v.key("bonus_distance", c.bonus_distance, "success bonus when the object is this close (m)", Range{0, 10});
}

template <class V>
void visit(V& v, EnvConfig& c) {
  v.key("worlds", c.worlds, "worlds stepped in parallel", Range{1, 100000});
  v.key("threads", c.threads, "worker threads", Range{1, 256});
  v.section("action", c.action, "the cumulative residual action");
  v.section("reward", c.reward, "the tracking reward");
  v.key("early_termination", c.early_termination, "end an episode when the object strays too far");
  v.key("early_termination_distance", c.early_termination_distance, "object position error that ends it (m)",
        Range{0, 10});
  v.key("object_features", c.object_features,
        "append each object's geometry feature (features.path, from `dextrack features`) to the observation");
  v.key("goal_rotation", c.goal_rotation,
        "append the reference object's orientation at the next frame relative to the object's (a quaternion, "
        "w >= 0) to the observation; the paper's observation has the goal position only");
}

template <class V>
void visit(V& v, EvalConfig& c) {
  v.key("controller", c.controller,
        "replay: the reference itself as PD targets (zero residual) | policy: a trained checkpoint | "
        "demonstration: the PD targets of eval.demonstrations, open loop (the sequences it holds)",
        Choices{{"replay", "policy", "demonstration"}});
  v.key("checkpoint", c.checkpoint, "policy: the checkpoint file; '' = <run_dir>/best.ckpt");
  v.key("demonstrations", c.demonstrations, "demonstration: the demonstrations file (`dextrack track`'s)");
  v.key("splits", c.splits, "splits to evaluate; [] = all in the file");
  v.key("sequences", c.sequences, "sequences to evaluate by name, instead of the splits; [] = the splits");
  v.key("perturbation", c.perturbation,
        "perturb the references: '' | jitter | offset | penetration | outliers; or, with the demonstration "
        "controller, its targets: finger_offset (each finger joint's target shifted by a constant)",
        Choices{{"", "jitter", "offset", "penetration", "outliers", "finger_offset"}});
  v.key("levels", c.levels,
        "noise levels for the perturbation (rad/m std, m, m, outlier probability, or the finger offsets' std in rad)");
  v.key("seed", c.seed, "seed of the perturbation noise", Range{0, 4e9});
}

template <class V>
void visit(V& v, TrackConfig& c) {
  v.key("tracker", c.tracker,
        "sampling: receding-horizon MPPI over the residual actions | rl: PPO on the one reference | both",
        Choices{{"sampling", "rl", "both"}});
  v.key("rl_iterations", c.rl_iterations, "rl: PPO iterations per reference (learner.*, train.horizon)",
        Range{1, 1e6});
  v.key("sequences", c.sequences, "references to track, by name; [] = the first `count` of `split`");
  v.key("split", c.split, "where to take them from when `sequences` is empty");
  v.key("count", c.count, "how many", Range{1, 100000});
  v.key("samples", c.samples, "candidate futures per control step (candidate 0 is the plan)", Range{1, 4096});
  v.key("horizon", c.horizon, "control steps each candidate looks ahead", Range{1, 1000});
  v.key("noise", c.noise, "std of the Gaussian perturbation of the actions", Range{0, 10});
  v.key("knots", c.knots,
        "smooth perturbations (MuJoCo MPC's spline plans): noise drawn at this many knots spread over the horizon, "
        "linear in between (1: constant over the horizon); 0 = independent noise per step",
        Range{0, 1000});
  v.key("refinements", c.refinements,
        "MPPI iterations per control step: each samples around the plan the previous one left (the cost grows with it)",
        Range{1, 100});
  v.key("temperature", c.temperature, "softmax temperature relative to the reward spread", Range{1e-6, 100});
  v.key("warm_start", c.warm_start,
        "sampling: keep the plan between control steps (shifted one step on); false plans afresh at every step, "
        "as the online expert of train.dagger_labels does: a controller of the state alone");
  v.key("action_cost", c.action_cost,
        "control cost per step in a candidate's return: action_cost x mean over DoF of a^2 (the cumulative residual "
        "integrates every action: without it, noise that buys nothing drifts the fingers off the grasp)",
        Range{0, 1e3});
  v.key("robust_draws", c.robust_draws,
        "robust scoring: each candidate also rolls out this many times with every finger target offset by a constant "
        "drawn from N(0, robust_offset^2) (the same draws for every candidate of a step), and scores the mean return; "
        "0 = the one exact rollout. A plan that only works on its exact targets (a lucky draw of a chaotic contact) "
        "then loses to one that holds; the cost grows with 1 + robust_draws",
        Range{0, 64});
  v.key("robust_offset", c.robust_offset, "robust scoring: std of the finger target offsets (rad)", Range{0, 1});
  v.key("restarts", c.restarts,
        "sampling: independent tries per reference (try 0 draws from `seed`, try k from (seed, k)); the best is kept, "
        "success first, then the episode reward, and a success ends the tries",
        Range{1, 1000});
  v.key("seed", c.seed, "the same seed gives the same demonstrations", Range{0, 4e9});
  v.key("threads", c.threads, "threads rolling out candidates", Range{1, 256});
  v.key("demonstrations", c.demonstrations, "demonstration file, inside run_dir");
  v.key("prior", c.prior,
        "tracking prior: a generalist checkpoint whose rollout of each reference is the baseline the tracker "
        "optimises on ('' = the plain reference; `track` then shows both side by side)");
}

template <class V>
void visit(V& v, RetargetConfig& c) {
  v.key("input", c.input, "human references (HDF5, hand 'mano', docs/reference-format.md)");
  v.key("scale", c.scale,
        "human keypoints scaled about the wrist (robot hands are larger); 0 = auto: robot / human "
        "wrist-to-middle-fingertip length",
        Range{0, 10});
  v.key("smoothness", c.smoothness, "weight of the frame-to-frame smoothness term", Range{0, 1e3});
  v.key("penetration", c.penetration, "weight of the penetration term: the whole hand's depth inside the object, every frame (0 = off)", Range{0, 1e6});
  v.key("clearance", c.clearance, "distance (m) the hand's collision geometry keeps from the object's surface", Range{0, 0.05});
  v.key("approach_clearance", c.approach_clearance,
        "distance (m) more the hand keeps while the human hand is as far clear of the object (the approach)",
        Range{0, 0.05});
  v.key("contact", c.contact,
        "weight of the contact term: where a human keypoint's digit touches the object, the robot's keypoint link keeps "
        "its gap, so that scaling the keypoints does not lift the fingers off what the human holds (0 = off; 100 keeps "
        "them on it)",
        Range{0, 1e6});
}

template <class V>
void visit(V& v, LearnerConfig& c) {
  v.key("plugin", c.plugin, "the learner plugin");
  v.key("options", c.options, "options passed to the plugin as text, e.g. {hidden: '256,128', c_sup: 0.0005}");
  v.key("seed", c.seed, "seeds the networks and the sampling", Range{0, 4e9});
}

template <class V>
void visit(V& v, TrainConfig& c) {
  v.key("mode", c.mode, "generalist: every world samples a reference | tracker: one reference",
        Choices{{"generalist", "tracker"}});
  v.key("split", c.split, "the references to train on");
  v.key("sequences", c.sequences, "by name; [] = the whole split (tracker: its first)");
  v.key("iterations", c.iterations, "PPO iterations (rollout + update)", Range{1, 1e9});
  v.key("horizon", c.horizon, "control steps per world per iteration", Range{1, 100000});
  v.key("random_start", c.random_start, "episodes start at a random frame (demonstrated references: frame 0)");
  v.key("demonstrations", c.demonstrations, "demonstrations (HDF5) that supervise the policy; '' = none");
  v.key("demonstration_threshold", c.demonstration_threshold,
        "the episode reward a demonstration needs to supervise (DexTrack: 50)", Range{-1e12, 1e12});
  v.key("expert_label", c.expert_label,
        "target: the residual that reproduces the demonstration's PD target from the policy's own cumulative residual "
        "(DexTrack's) | action: the demonstration's own residual action at that frame",
        Choices{{"target", "action"}});
  v.key("dagger_labels", c.dagger_labels,
        "states per iteration the sampling planner (track.*) relabels, DAgger-style, on any training reference; 0 = off",
        Range{0, 1e9});
  v.key("dagger_worlds", c.dagger_worlds,
        "worlds (the group's first) whose every step the planner relabels, keeping each one's plan between its "
        "steps (warm-started, as the tracker plans); 0 = off",
        Range{0, 1e9});
  v.key("dagger_weight", c.dagger_weight, "imitation weight of a relabelled state (a demonstration's frame: 1)",
        Range{0, 1e6});
  v.key("validation_split", c.validation_split,
        "held-out split the periodic validation uses to choose best.ckpt (val); never the training split");
  v.key("validation_count", c.validation_count, "how many of its references (the first n)", Range{1, 1e6});
  v.key("select_by", c.select_by,
        "what makes a validation the best: success (first threshold, ties by median T_err) | reward (mean per step)",
        Choices{{"success", "reward"}});
  v.key("eval_every", c.eval_every, "iterations between validations; the best checkpoint is kept",
        Range{1, 1e9});
  v.key("checkpoint_every", c.checkpoint_every, "iterations between checkpoints (last.ckpt)", Range{1, 1e9});
}

template <class V>
void visit(V& v, FeaturesConfig& c) {
  v.key("plugin", c.plugin, "the encoder plugin");
  v.key("options", c.options, "options passed to the encoder as text, e.g. {learning_rate: 0.001}");
  v.key("path", c.path, "the features file; '' = <references.path stem>.features.h5");
  v.key("points", c.points, "surface points per cloud", Range{8, 1e5});
  v.key("latent_dim", c.latent_dim, "feature size (DexTrack: 256)", Range{1, 1e5});
  v.key("steps", c.steps, "optimisation steps", Range{1, 1e8});
  v.key("resample_every", c.resample_every, "steps between fresh surface samples", Range{1, 1e8});
  v.key("seed", c.seed, "seeds the network and the samples", Range{0, 4e9});
}

template <class V>
void visit(V& v, FlywheelConfig& c) {
  v.key("samples", c.samples, "training references drawn uniformly, then tracked (track.tracker)",
        Range{1, 1e6});
  v.key("seed", c.seed, "seed of the draw", Range{0, 4e9});
  v.key("stages", c.stages, "1: sample, mine, train | 3: stage 2 adds error-weighted sampling, the tracking prior, "
                            "homotopy search and the generator; stage 3 mines with the prior and generator paths",
        Range{1, 3});
  v.key("later_samples", c.later_samples, "references drawn in stages 2 and 3 (weighted by the controller's T_err)",
        Range{1, 1e6});
  v.key("prior", c.prior, "stages 2-3 mine on the previous stage's controller (the tracking prior)");
  v.key("homotopy", c.homotopy, "stage 2 searches homotopy paths (homotopy.*) and trains the generator; stage 3 uses it");
}

template <class V>
void visit(V& v, DeployPluginConfig& c) {
  v.key("plugin", c.plugin, "the plugin's name");
  v.key("options", c.options, "options passed to the plugin as text");
}

template <class V>
void visit(V& v, DeployConfig& c) {
  v.section("robot", c.robot, "the robot plugin that drives the hand, e.g. {plugin: dextrack.robot.leap_dynamixel, "
                              "options: {port: /dev/ttyUSB0}}");
  v.section("arm", c.arm, "the robot plugin that carries the hand (the 6 wrist DoF); plugin '' = none");
  v.key("wrist", c.wrist, "arm: the controller's wrist targets go to the arm (or a robot with wrist DoF) | "
                          "fixed: the hand is mounted fixed, wrist targets are dropped",
        Choices{{"arm", "fixed"}});
  v.section("perception", c.perception, "the object pose source, e.g. dextrack.perception.udp {port: 5005}");
  v.key("dry_run_perception", c.dry_run_perception,
        "a dry run's pose source (a perception plugin fed the stand-in's true object pose), unless deploy.perception "
        "is already one that needs the truth");
  v.key("dry_run_arm", c.dry_run_arm, "a dry run's arm (a robot plugin with 6 wrist DoF) in place of deploy.arm.plugin");
  v.key("target", c.target, "what the real hand follows: sim_state: the sim-in-the-loop hand's state (DexTrack) | "
                            "command: the controller's PD targets",
        Choices{{"sim_state", "command"}});
  v.key("rate_hz", c.rate_hz, "control rate", Range{1, 1000});
  v.key("finger_max_velocity", c.finger_max_velocity, "host-enforced finger rate limit (rad/s)", Range{0, 100});
  v.key("wrist_max_speed", c.wrist_max_speed, "host-enforced wrist translation rate limit (m/s)", Range{0, 100});
  v.key("wrist_max_angular_speed", c.wrist_max_angular_speed, "host-enforced wrist rotation rate limit (rad/s)",
        Range{0, 100});
  v.key("watchdog_s", c.watchdog_s, "a cycle longer than this sends the robot to its safe state (s)", Range{1e-4, 10});
  v.key("hold_after_s", c.hold_after_s, "no valid object pose for this long: hold the hand (s)", Range{0, 100});
  v.key("abort_after_s", c.abort_after_s, "no valid object pose for this long: stop the sequence (s)", Range{0, 1000});
  v.key("approach_s", c.approach_s, "time allowed to reach the first frame at the rate limits (s)", Range{0, 1000});
  v.key("realtime", c.realtime, "pace the loop at rate_hz; false: a dry run as fast as it goes");
  v.key("sequences", c.sequences, "references to deploy, by name; [] = the first `count` of eval.splits");
  v.key("count", c.count, "how many", Range{1, 100000});
  v.key("seed", c.seed, "seed of the simulated perception's noise", Range{0, 4e9});
  v.key("sweep_position_noise", c.sweep_position_noise, "dry run robustness: perception position noise levels (m)");
  v.key("sweep_latency", c.sweep_latency, "dry run robustness: perception latency levels (s)");
  v.key("sweep_dropout", c.sweep_dropout, "dry run robustness: perception dropout probabilities");
}

template <class V>
void visit(V& v, HomotopyConfig& c) {
  v.key("neighbours", c.neighbours, "nearest tasks (geometry + trajectory) tried as parents", Range{1, 1000});
  v.key("iterations", c.iterations, "K: rounds of parent transfer", Range{1, 100});
  v.key("random_parents", c.random_parents, "also try as many random tasks as parents (first round), for comparison");
  v.key("seed", c.seed, "seed of the random parents and of the generator", Range{0, 4e9});
  v.key("generator", c.generator, "generator plugin that proposes parents (trained on the search's effective pairs); '' = none");
  v.key("generator_options", c.generator_options, "options passed to the generator as text, e.g. {hidden: '128'}");
  v.key("generator_steps", c.generator_steps, "generator training steps (unconditional, then conditional)", Range{1, 1e8});
}

template <class V>
void visit(V& v, Sim2SimConfig& c) {
  v.key("engines", c.engines, "physics plugins that replay the same references (the first is the baseline)");
}

template <class V>
void visit(V& v, ExperimentConfig& c) {
  v.key("experiment", c.experiment, "the experiment's name");
  v.key("run_dir", c.run_dir, "where results go; '' = runs/<experiment>");
  v.section("plugins", c.plugins, "which plugins the experiment uses");
  v.section("scene", c.scene, "the simulated scene");
  v.section("simulate", c.simulate, "the `simulate` stage");
  v.section("references", c.references, "the kinematic references");
  v.section("generate", c.generate, "the `generate` stage: a synthetic benchmark");
  v.section("env", c.env, "the batched tracking environment");
  v.section("eval", c.eval, "the `eval` stage");
  v.section("sim2sim", c.sim2sim, "the `sim2sim` stage: one controller, several engines");
  v.section("track", c.track, "the `track` stage: per-trajectory tracking into demonstrations");
  v.section("retarget", c.retarget, "the `retarget` stage: human keypoints to robot references");
  v.section("learner", c.learner, "the learner plugin (PPO + imitation)");
  v.section("train", c.train, "the `train` stage: PPO (+ imitation) in the batched environment");
  v.section("flywheel", c.flywheel, "the `flywheel` stage 1: sample, mine demonstrations, train");
  v.section("features", c.features, "the `features` stage: object geometry features (PointNet autoencoder)");
  v.section("homotopy", c.homotopy, "the `homotopy` stage: homotopy path search over track.* references");
  v.section("deploy", c.deploy, "the `deploy` stage: the 60 Hz loop on a real (or, --dry-run, simulated) hand");
}

// ============================================================================================
// Reading YAML.
// ============================================================================================
class Reader {
 public:
  // `overridden`: key path -> "override N" for the paths the command line set.
  Reader(YAML::Node node, std::string prefix, ExperimentConfig& root, const std::map<std::string, std::string>& overridden)
      : node_(std::move(node)), prefix_(std::move(prefix)), root_(root), overridden_(overridden) {}

  template <class T, class... Checks>
  void key(const char* name, T& field, const char* /*doc*/, const Checks&... checks) {
    known_.push_back(name);
    const YAML::Node n = child(name);
    if (!n) return;
    const std::string path = full(name);
    root_.source.locations[path] = mark(n, path);
    decode(n, field, path);
    (check(n, field, checks, path), ...);
  }

  template <class S>
  void section(const char* name, S& sub, const char* /*doc*/) {
    known_.push_back(name);
    const YAML::Node n = child(name);
    if (!n) return;
    const std::string path = full(name);
    root_.source.locations[path] = mark(n, path);
    if (n.IsNull()) return;
    if (!n.IsMap()) fail(n, path, "expected a mapping of keys");
    Reader r(n, path, root_, overridden_);
    visit(r, sub);
    r.finish();
  }

  void finish() const {
    std::vector<std::string> seen;
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (std::find(seen.begin(), seen.end(), k) != seen.end()) fail(kv.first, full(k), "duplicate key");
      seen.push_back(k);
      if (std::find(known_.begin(), known_.end(), k) == known_.end()) {
        const std::string near = closest_name(k, known_);
        fail(kv.first, full(k),
             "unknown key" + (near.empty() ? "" : " (did you mean '" + near + "'?)") + " (known here: " + join(known_) + ")");
      }
    }
  }

  [[noreturn]] void fail(const YAML::Node& n, const std::string& path, const std::string& what) const {
    throw ConfigError(mark(n, path) + ": " + path + ": " + what);
  }

 private:
  YAML::Node child(const char* name) const {
    for (const auto& kv : node_)
      if (kv.first.Scalar() == name) return kv.second;
    return YAML::Node(YAML::NodeType::Undefined);
  }
  std::string full(const std::string& name) const { return prefix_.empty() ? name : prefix_ + "." + name; }
  // Where the node at `path` came from: the file's line and column, or the override that set it
  // (or a section above it).
  std::string mark(const YAML::Node& n, const std::string& path) const {
    for (std::string p = path;;) {
      const auto it = overridden_.find(p);
      if (it != overridden_.end()) return it->second;
      const std::size_t dot = p.rfind('.');
      if (dot == std::string::npos) break;
      p.resize(dot);
    }
    const YAML::Mark m = n.Mark();
    return root_.source.file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
  std::string shown(const YAML::Node& n) const {
    if (n.IsScalar()) return "'" + n.Scalar() + "'";
    if (n.IsSequence()) return "a sequence";
    if (n.IsMap()) return "a mapping";
    return "nothing";
  }

  void decode(const YAML::Node& n, double& out, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "expected a number, got " + shown(n));
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, path, "expected a number, got " + shown(n));
    }
    if (!std::isfinite(v)) fail(n, path, "expected a finite number, got " + shown(n));
    out = v;
  }
  void decode(const YAML::Node& n, unsigned& out, const std::string& path) const {
    double v = 0;
    decode(n, v, path);
    if (v < 0 || v != std::floor(v) || v > 4e9) fail(n, path, "expected a non-negative integer, got " + shown(n));
    out = static_cast<unsigned>(v);
  }
  void decode(const YAML::Node& n, bool& out, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "expected true or false, got " + shown(n));
    try {
      out = n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, path, "expected true or false, got " + shown(n));
    }
  }
  void decode(const YAML::Node& n, std::string& out, const std::string& path) const {
    if (n.IsNull()) {
      out.clear();
      return;
    }
    if (!n.IsScalar()) fail(n, path, "expected a string, got " + shown(n));
    out = n.Scalar();
  }
  void decode(const YAML::Node& n, std::optional<double>& out, const std::string& path) const {
    if (n.IsNull()) {
      out.reset();
      return;
    }
    double v = 0;
    decode(n, v, path);
    out = v;
  }
  template <class T>
  void decode(const YAML::Node& n, std::vector<T>& out, const std::string& path) const {
    if (!n.IsSequence()) fail(n, path, "expected a sequence, got " + shown(n));
    out.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      T v{};
      decode(n[i], v, path + "[" + std::to_string(i) + "]");
      out.push_back(v);
    }
  }
  void decode(const YAML::Node& n, std::map<std::string, std::string>& out, const std::string& path) const {
    if (n.IsNull()) {
      out.clear();
      return;
    }
    if (!n.IsMap()) fail(n, path, "expected a mapping of option: value, got " + shown(n));
    out.clear();
    for (const auto& kv : n) {
      const std::string k = kv.first.Scalar();
      if (out.count(k)) fail(kv.first, path + "." + k, "duplicate key");
      if (!kv.second.IsScalar()) fail(kv.second, path + "." + k, "expected a scalar value, got " + shown(kv.second));
      out[k] = kv.second.Scalar();
    }
  }
  template <std::size_t N>
  void decode(const YAML::Node& n, std::array<double, N>& out, const std::string& path) const {
    if (!n.IsSequence() || n.size() != N)
      fail(n, path, "expected a sequence of " + std::to_string(N) + " numbers, got " +
                        (n.IsSequence() ? std::to_string(n.size()) + " values" : shown(n)));
    for (std::size_t i = 0; i < N; ++i) decode(n[i], out[i], path + "[" + std::to_string(i) + "]");
  }

  void in_range(const YAML::Node& n, double v, const Range& r, const std::string& path) const {
    if (v < r.lo || v > r.hi)
      fail(n, path, "expected a value in [" + number_text(r.lo) + ", " + number_text(r.hi) + "], got " +
                        number_text(v));
  }
  void check(const YAML::Node& n, double v, const Range& r, const std::string& path) const { in_range(n, v, r, path); }
  void check(const YAML::Node& n, unsigned v, const Range& r, const std::string& path) const {
    in_range(n, v, r, path);
  }
  void check(const YAML::Node& n, const std::optional<double>& v, const Range& r, const std::string& path) const {
    if (v) in_range(n, *v, r, path);
  }
  template <class Seq>
  void check(const YAML::Node& n, const Seq& v, const Range& r, const std::string& path) const {
    for (std::size_t i = 0; i < v.size(); ++i) in_range(n[i], v[i], r, path + "[" + std::to_string(i) + "]");
  }
  void check(const YAML::Node& n, const std::vector<double>& v, const Count& c, const std::string& path) const {
    if (v.size() < c.min || v.size() > c.max)
      fail(n, path, "expected " + std::to_string(c.min) + " to " + std::to_string(c.max) + " values, got " +
                        std::to_string(v.size()));
  }
  void check(const YAML::Node& n, const std::string& v, const Choices& c, const std::string& path) const {
    if (std::find(c.values.begin(), c.values.end(), v) == c.values.end())
      fail(n, path, "expected one of " + join(c.values, " | ") + ", got '" + v + "'");
  }

  YAML::Node node_;
  std::string prefix_;
  ExperimentConfig& root_;
  const std::map<std::string, std::string>& overridden_;
  std::vector<std::string> known_;
};

// ============================================================================================
// Printing: the schema (with docs) and a resolved config (values only).
// ============================================================================================
class Printer {
 public:
  explicit Printer(bool with_docs, int depth = 0) : docs_(with_docs), depth_(depth) {}

  template <class T, class... Checks>
  void key(const char* name, const T& field, const char* doc, const Checks&...) {
    line(std::string(name) + ": " + text(field), doc);
  }
  template <class S>
  void section(const char* name, S& sub, const char* doc) {
    line(std::string(name) + ":", doc);
    Printer p(docs_, depth_ + 1);
    visit(p, sub);
    out_ << p.str();
  }
  std::string str() const { return out_.str(); }

 private:
  void line(const std::string& s, const char* doc) {
    out_ << std::string(static_cast<std::size_t>(2 * depth_), ' ') << s;
    if (docs_) out_ << std::string(s.size() < 44 - 2 * static_cast<std::size_t>(depth_) ? 44 - 2 * depth_ - s.size() : 1, ' ')
                    << "# " << doc;
    out_ << "\n";
  }
  static std::string quoted(const std::string& s) {
    if (s.empty()) return "''";
    return s;
  }
  static std::string text(const std::string& s) { return quoted(s); }
  static std::string text(double v) { return number_text(v); }
  static std::string text(unsigned v) { return std::to_string(v); }
  static std::string text(bool v) { return v ? "true" : "false"; }
  static std::string text(const std::optional<double>& v) { return v ? number_text(*v) : "null"; }
  static std::string text(const std::map<std::string, std::string>& m) {
    std::string out = "{";
    for (const auto& [k, v] : m) out += (out.size() > 1 ? ", " : "") + k + ": '" + v + "'";  // quoted: a flow map splits at commas
    return out + "}";
  }
  template <class Seq>
  static std::string text(const Seq& v) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + text(v[i]);
    return out + "]";
  }

  bool docs_;
  int depth_;
  std::ostringstream out_;
};

// Checks that need more than one key.
void check_semantics(ExperimentConfig& c, const std::string& base_dir) {
  auto fail = [&](const std::string& key, const std::string& what) { throw ConfigError(c.where(key) + ": " + what); };
  ObjectConfig& o = c.scene.object;
  const std::size_t want = o.shape == "box" ? 3 : o.shape == "sphere" ? 1 : o.shape == "mesh" ? 0 : 2;
  if (want != 0 && o.size.size() != want)
    fail("scene.object.size", "a " + o.shape + " needs " + std::to_string(want) + " size value(s), got " +
                                  std::to_string(o.size.size()));
  if (o.shape == "mesh") {
    if (o.mesh.empty()) fail("scene.object.mesh", "shape: mesh needs a mesh file");
    const std::filesystem::path p(o.mesh);
    if (p.is_relative()) o.mesh = (std::filesystem::path(base_dir) / p).lexically_normal().string();
  }
  double norm = 0;
  for (double q : o.orientation) norm += q * q;
  if (std::abs(std::sqrt(norm) - 1.0) > 1e-3)
    fail("scene.object.orientation", "expected a unit quaternion (w, x, y, z), its norm is " +
                                         number_text(std::sqrt(norm)));
  if (c.simulate.threads > c.simulate.worlds) c.simulate.threads = c.simulate.worlds;
  for (const auto& [key, range] : {std::pair<const char*, const std::array<double, 2>*>{"generate.lift_m", &c.generate.lift_m},
                                   {"generate.carry_m", &c.generate.carry_m},
                                   {"generate.rotation_deg", &c.generate.rotation_deg}})
    if ((*range)[0] > (*range)[1]) fail(key, "expected [low, high] with low <= high");
  if (c.generate.frames_min > c.generate.frames_max)
    fail("generate.frames_min", "must not exceed generate.frames_max (" + std::to_string(c.generate.frames_max) + ")");
  if (c.generate.approach_frames + c.generate.close_frames + 30 > c.generate.frames_min)
    fail("generate.frames_min", "must leave at least 30 manipulation frames after the approach and the closing");
  if (c.train.mode == "generalist" && c.train.validation_split == c.train.split)
    fail("train.validation_split", "'" + c.train.split + "' is the training split; checkpoints are chosen on held-out "
                                   "references (the benchmark's 'val' split)");
  if (c.eval.controller == "demonstration" && c.eval.demonstrations.empty())
    fail("eval.demonstrations", "the demonstration controller replays a demonstrations file; name one");
  if (c.eval.perturbation == "finger_offset" && c.eval.controller != "demonstration")
    fail("eval.perturbation", "finger_offset perturbs a demonstration's targets: needs eval.controller demonstration");
  if (c.run_dir.empty()) c.run_dir = "runs/" + c.experiment;
  if (c.experiment.empty() || c.experiment.find('/') != std::string::npos)
    fail("experiment", "expected a non-empty name without '/'");
}

}  // namespace

std::string ConfigSource::where(const std::string& key) const {
  const auto it = locations.find(key);
  return (it != locations.end() ? it->second : file) + ": " + key;
}

namespace {

// Sets one key.path=value over the file's tree (sections on the way are made as needed); returns
// the key path.
std::string apply_override(YAML::Node& root, const std::string& setting, const std::string& label) {
  const std::size_t eq = setting.find('=');
  const std::string path = eq == std::string::npos ? "" : setting.substr(0, eq);
  if (path.empty() || path.front() == '.' || path.back() == '.' || path.find("..") != std::string::npos)
    throw ConfigError(label + ": '" + setting + "': expected key.path=value (e.g. env.worlds=8)");
  YAML::Node value;
  try {
    value = YAML::Load(setting.substr(eq + 1));
  } catch (const YAML::ParserException& e) {
    throw ConfigError(label + ": " + path + ": malformed value: " + e.msg);
  }
  YAML::Node node = root;
  std::size_t start = 0;
  for (std::size_t dot = path.find('.'); dot != std::string::npos; start = dot + 1, dot = path.find('.', start)) {
    const std::string part = path.substr(start, dot - start), above = path.substr(0, dot);
    YAML::Node next = node[part];
    if (!next.IsDefined() || next.IsNull()) {
      node[part] = YAML::Node(YAML::NodeType::Map);
      next.reset(node[part]);
    } else if (!next.IsMap()) {
      throw ConfigError(label + ": " + path + ": " + above + " is a value, not a section with keys");
    }
    node.reset(next);
  }
  node[path.substr(start)] = value;
  return path;
}

// Counts what a document holds, and where it starts.
class DocumentProbe : public YAML::EventHandler {
 public:
  YAML::Mark start;
  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The number of YAML documents in `text`. yaml-cpp 0.7's LoadAll never returns on a stray ','
// where a document could start (first in the file, after `---`, after a quoted scalar, on a line
// less indented than the document's first): its parser hands out empty documents at the same
// place forever, allocating (found by fuzz_config; `dextrack validate` used 14 GB in a minute).
// Walking the documents here, a document that starts where the previous one did is refused.
std::size_t count_documents(const std::string& text, const std::string& source_name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  std::size_t documents = 0;
  int last = -1;
  for (DocumentProbe probe; parser.HandleNextDocument(probe); probe = DocumentProbe()) {
    if (probe.start.pos == last)
      throw ConfigError(source_name + ":" + std::to_string(probe.start.line + 1) + ":" +
                        std::to_string(probe.start.column + 1) +
                        ": malformed YAML: the parser cannot go past this point (a stray ',' or a line less indented "
                        "than the document's first?)");
    last = probe.start.pos;
    ++documents;
  }
  return documents;
}

}  // namespace

ExperimentConfig parse_config(const std::string& text, const std::string& source_name,
                              const std::vector<std::string>& overrides, const RunVariant& variant) {
  ExperimentConfig c;
  c.source.file = source_name;
  c.overrides = overrides;
  YAML::Node root;
  try {
    // One document: a second one (after `---`) would otherwise be dropped without a word.
    const std::size_t documents = count_documents(text, source_name);
    if (documents > 1)
      throw ConfigError(source_name + ": holds " + std::to_string(documents) +
                        " YAML documents (separated by ---); an experiment is one document");
    if (documents == 1) root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                      ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap())
    throw ConfigError(source_name + ": expected a mapping of keys at the top level (see `dextrack schema`)");
  std::map<std::string, std::string> overridden;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const std::string label = "override " + std::to_string(i + 1);
    overridden[apply_override(root, overrides[i], label)] = label;
  }
  Reader r(root, "", c, overridden);
  visit(r, c);
  r.finish();
  std::string run_dir_suffix;
  if (variant.seed >= 0) {
    if (variant.seed > 4000000000L) throw ConfigError("--seed " + std::to_string(variant.seed) + ": expected 0 to 4e9");
    c.learner.seed = static_cast<unsigned>(variant.seed);
    run_dir_suffix += "_seed" + std::to_string(variant.seed);
  }
  if (!variant.controller.empty() && variant.controller != c.eval.controller) {
    c.eval.controller = variant.controller;
    run_dir_suffix += "_" + variant.controller;
  }
  const std::filesystem::path base = std::filesystem::path(source_name).parent_path();
  check_semantics(c, base.string());
  c.run_dir += run_dir_suffix;
  return c;
}

ExperimentConfig load_config(const std::string& path, const std::vector<std::string>& overrides,
                             const RunVariant& variant) {
  if (std::filesystem::is_directory(path)) throw ConfigError(path + ": is a directory, not a config file (an experiment YAML)");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the config file");
  std::stringstream s;
  s << in.rdbuf();
  return parse_config(s.str(), path, overrides, variant);
}

std::string config_schema() {
  ExperimentConfig defaults;
  Printer p(true);
  visit(p, defaults);
  return p.str();
}

std::string to_yaml(const ExperimentConfig& config) {
  ExperimentConfig copy = config;
  Printer p(false);
  visit(p, copy);
  std::string header = "# resolved from " + config.source.file + "\n";
  for (std::size_t i = 0; i < config.overrides.size(); ++i) {
    std::string setting = config.overrides[i];
    std::replace(setting.begin(), setting.end(), '\n', ' ');
    header += "# override " + std::to_string(i + 1) + ": " + setting + "\n";
  }
  return header + p.str();
}

namespace {

std::string flow(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "~";
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

void differences(const YAML::Node& before, const YAML::Node& after, const std::string& prefix, std::vector<std::string>& out) {
  if (after.IsMap() && before.IsMap()) {
    for (const auto& kv : after) {
      const std::string key = kv.first.as<std::string>();
      const YAML::Node old = before[key];
      if (!old.IsDefined()) continue;  // written before the key existed
      differences(old, kv.second, prefix.empty() ? key : prefix + "." + key, out);
    }
    return;
  }
  const std::string a = flow(before), b = flow(after);
  if (a != b) out.push_back(prefix + ": " + a + " -> " + b);
}

}  // namespace

std::vector<std::string> config_differences(const std::string& before_yaml, const std::string& after_yaml,
                                            const std::string& before_name) {
  YAML::Node before, after = YAML::Load(after_yaml);
  try {
    before = YAML::Load(before_yaml);
  } catch (const YAML::Exception& error) {
    throw ConfigError(before_name + ": not YAML (" + error.msg + ")");
  }
  std::vector<std::string> out;
  differences(before, after, "", out);
  return out;
}

std::string policy_checkpoint(const ExperimentConfig& c) {
  return c.eval.checkpoint.empty() ? (std::filesystem::path(c.run_dir) / "best.ckpt").string() : c.eval.checkpoint;
}

}  // namespace dt
