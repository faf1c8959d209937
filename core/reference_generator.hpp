// The synthetic benchmark (`dextrack generate`): object instances from the catalogue, a grasp for
// each found in the physics engine (the fingers close on the object until they touch it; the
// engine's contact query must report at least two touching finger links and no penetration past
// generate.max_penetration), then kinematic references of 150-300 frames at 60 Hz: an approach, the
// fingers closing, and a manipulation in which the hand carries the object rigidly.
//
// Motions: lift, lift_move, lift_rotate, place (seen); pour, stir (novel). Splits after TACO's
// generalisation levels:
//   train  seen instances of seen categories, seen motions
//   S0     seen instances, seen motions (new trajectories)
//   S1     novel instances of seen categories, seen motions
//   S2     seen instances, novel motions
//   S3     novel categories, novel motions
#pragma once

#include <string>
#include <vector>

#include "core/experiment.hpp"
#include "core/reference.hpp"

namespace dt {

const std::vector<std::string>& seen_motions();
const std::vector<std::string>& novel_motions();

struct GraspResult {
  bool ok = false;
  std::vector<double> hand_qpos;  // the hand at the grasp (achieved joint values)
  Pose object;                    // the object at the grasp
  std::size_t touching_links = 0;
  double max_penetration = 0;     // m
  std::string why;                // when !ok
};

// Closes the hand on the object resting at `pose` in the experiment's engine.
GraspResult synthesise_grasp(const Experiment& experiment, const ObjectModel& object, const Pose& pose);

struct GenerateReport {
  std::size_t objects = 0, rejected_objects = 0, sequences = 0;
  double seconds = 0;
};

ReferenceSet generate_benchmark(const Experiment& experiment, GenerateReport* report = nullptr);

}  // namespace dt
