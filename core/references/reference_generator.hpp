// The synthetic benchmark (`dextrack generate`): object instances from the catalogue, a grasp for
// each found in the physics engine (generate.grasp: the palm-down fingers swept onto the object,
// or a pinch, thumb opposite the fingers, placed by inverse kinematics; the engine's contact query
// must report at least two touching hand links, no penetration past generate.max_penetration, and
// the grasp must hold the object as the wrist rises), then kinematic references of 3-10 s at 60 Hz:
// an approach, the fingers closing, and a manipulation in which the hand carries the object rigidly.
//
// Motions at the scale of real captures (generate.lift_m, carry_m, rotation_deg; 3-10 s): lift,
// carry, turn (in-hand, about the vertical), place (carried and turned to a new resting pose),
// chain (a lift, then carries and turns) are seen; pour, flip, stir are novel. A motion the hand
// cannot follow within its joint limits, or that the static-object floor would pass, is redrawn.
// Splits after TACO's generalisation levels:
//   train  seen instances of seen categories, seen motions
//   val    held-out instances of seen categories, seen motions: selects checkpoints
//   S0     seen instances, seen motions (new trajectories)
//   S1     novel instances of seen categories, seen motions
//   S2     seen instances, novel motions
//   S3     novel categories, novel motions
#pragma once

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

const std::vector<std::string>& seen_motions();
const std::vector<std::string>& novel_motions();

struct GraspResult {
  bool ok = false;
  std::vector<double> hand_qpos;  // the hand at the grasp (achieved joint values, squeezing)
  std::vector<double> touching_qpos;  // the hand relaxed onto the surface: targets = position, no squeeze
  Pose object;                    // the object at the grasp
  std::size_t touching_links = 0;
  double max_penetration = 0;     // m
  double shove_m = 0;             // how far the closing slid the object across the table
  double turn_deg = 0;            // how far the object turned in the hand when the lifted grasp turned 60 deg
  std::string kind;               // sweep | pinch: how it was found
  std::string why;                // when !ok
};

// Closes the hand on the object resting at `pose` in the experiment's engine, as generate.grasp
// says; with pinch, also sweeps where no pinch holds if sweep_after_pinch.
GraspResult synthesise_grasp(const Experiment& experiment, const ObjectModel& object, const Pose& pose,
                             bool sweep_after_pinch = true);

// How far synthesis turns a lifted grasp (deg, about each horizontal axis) to measure how far the
// object then turns in the hand (GraspResult::turn_deg, generate.max_grasp_turn_deg).
inline constexpr double kGraspTurnTestDeg = 60;

struct GenerateReport {
  std::size_t objects = 0, rejected_objects = 0, sequences = 0;
  std::map<std::string, std::size_t> redrawn_motions;  // motions drawn again, by reason
  std::vector<double> grasp_shove_m;  // per object kept: how far its grasp's closing slid it
  std::vector<double> grasp_turn_deg;  // per object kept: how far it turned in the hand under the grasp's turn test
  std::map<std::string, std::vector<std::string>> grasp_kinds;  // ids of the objects kept, by how their grasp was found
  double seconds = 0;
};

ReferenceSet generate_benchmark(const Experiment& experiment, GenerateReport* report = nullptr);

// How far each split's objects travel, over its sequences: duration, the maximum and mean distance
// from the first frame's position and the maximum and mean rotation from the first frame's
// orientation; and the static-object floor's success. The numbers that say whether a benchmark can
// tell tracking from leaving the object where it was.
struct MotionStatistics {
  std::string split;
  std::size_t sequences = 0;
  std::vector<double> duration_s, max_distance_m, mean_distance_m, max_rotation_rad, mean_rotation_rad;
  std::vector<double> floor_success;  // percent, per threshold
};
std::vector<MotionStatistics> motion_statistics(const ReferenceSet& references);
void print_motion_statistics(const std::vector<MotionStatistics>& statistics, std::ostream& out);

}  // namespace dt
