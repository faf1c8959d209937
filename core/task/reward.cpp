#include "core/task/reward.hpp"

#include <algorithm>
#include <cmath>

#include "core/task/metrics.hpp"

namespace dt {
namespace {

double wrap_angle(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

RewardTerms tracking_reward(const RewardConfig& c, const RewardInput& in) {
  RewardTerms r;
  double wrist_pos = 0, wrist_rot = 0, finger = 0;
  for (std::size_t d = 0; d < in.dofs; ++d) {
    const double e = in.hand_qpos[d] - in.reference_qpos[d];
    if (d < 3) wrist_pos += std::abs(e);
    else if (d < 6) wrist_rot += std::abs(wrap_angle(e));
    else finger += std::abs(e);
  }
  r.hand = -c.hand_weight * (c.wrist_position_weight * wrist_pos + c.wrist_rotation_weight * wrist_rot +
                             c.finger_weight * finger);

  const Eigen::Vector3d& p = in.object.position;
  const double hand_dist = std::min((in.palm - p).norm(), c.palm_cap);
  double finger_dist = 0;
  for (std::size_t i = 0; i < in.fingertip_count; ++i) finger_dist += std::min((in.fingertips[i] - p).norm(), c.fingertip_cap);
  if (hand_dist > c.contact_palm_distance) finger_dist = 0;
  r.affinity = -c.affinity_weight * (finger_dist + 2.0 * hand_dist);
  r.in_contact = finger_dist <= c.contact_finger_distance && hand_dist <= c.contact_palm_distance;

  r.object_error = (p - in.object_reference.position).norm();
  if (r.in_contact || !c.object_position_gated) r.object = -c.object_position_weight * r.object_error;
  r.rotation = -c.object_rotation_weight * symmetric_rotation_angle(in.object.rotation, in.object_reference.rotation, in.object_symmetry);
  if (r.in_contact && r.object_error <= c.bonus_distance) r.bonus = 1.0 / (1.0 + 10.0 * r.object_error);
  return r;
}

}  // namespace dt
