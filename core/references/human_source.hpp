// The synthetic human source: a 21-keypoint right hand (manopth/MediaPipe order) of average adult
// proportions performs the synthetic benchmark's motions on its objects, so that the whole path
// from human references (keypoints -> `dextrack retarget` -> robot references -> track) runs on
// built-in data. For each generated robot reference:
//   - the human wrist frame follows the robot's palm frame (hand palm_normal and finger_axis), its
//     palm centre on the robot's palm centre;
//   - the fingers close with the robot's closing phase (the finger joints' progress from the first
//     frame to the last) to the human grasp: each finger (and the thumb) curls until its
//     phalanges touch the object at the grasp frame, within the joint ranges of a human hand;
//   - the object's trajectory is kept, so during the manipulation the hand carries it rigidly.
// Like mocap, the result is kinematic: human proportions, human contacts, no physics.
#pragma once

#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// Human references (hand kHumanHand) from robot references of the experiment's hand.
ReferenceSet human_references(const Experiment& experiment, const ReferenceSet& robot);

// The human skeleton's keypoints (21 x 3, metres) in its wrist frame (x along the fingers, z out
// of the palm, thumb towards -y) for a closure in [0, 1] per digit (thumb, index, middle, ring, pinky).
std::vector<double> human_hand_keypoints(const double closure[5]);

// Length from the wrist to the middle fingertip of the open human hand (m).
double human_hand_length();

}  // namespace dt
