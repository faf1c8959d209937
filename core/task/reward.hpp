// DexTrack's per-step tracking reward, the one place it is computed. Every weight is a config key
// (reward.*). Terms, with the defaults:
//   hand      -0.5 (0.6 |d wrist_pos|_1 + 0.1 |d wrist_rot|_1 + 0.1 |d finger|_1)
//   affinity  -0.3 (finger_dist + 2 hand_dist); finger_dist = sum of fingertip-object distances,
//             each capped at 0.6, zeroed unless hand_dist <= 0.12; hand_dist = palm-object
//             distance capped at 0.5
//   object    -2 |p_obj - p_ref| when in contact (finger_dist <= 0.48 and hand_dist <= 0.12), or
//             always with object_position_gated false (then letting go of the object cannot pay)
//   rotation  -w_rot angle(q_obj, q_ref) (w_rot = 0 by default), over the object's symmetries
//   bonus     1 / (1 + 10 |p_obj - p_ref|) when |p_obj - p_ref| <= 0.05 and in contact
#pragma once

#include <cstddef>

#include "core/common/pose.hpp"
#include "core/common/symmetry.hpp"
#include "core/config/config.hpp"

namespace dt {


// What the reward reads at one step (after physics), against the reference's next frame.
struct RewardInput {
  const double* hand_qpos;      // dofs
  const double* reference_qpos; // dofs
  std::size_t dofs;
  const Eigen::Vector3d* fingertips;  // fingertip_count world positions
  std::size_t fingertip_count;
  Eigen::Vector3d palm;
  Pose object, object_reference;
  const RotationSymmetry& object_symmetry;  // the rotation term ignores the turns it says are invisible
};

struct RewardTerms {
  double hand = 0, affinity = 0, object = 0, rotation = 0, bonus = 0;
  bool in_contact = false;
  double object_error = 0;  // |p_obj - p_ref|
  double total() const { return hand + affinity + object + rotation + bonus; }
};

RewardTerms tracking_reward(const RewardConfig& config, const RewardInput& in);

}  // namespace dt
