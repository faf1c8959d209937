#include "core/env/observation.hpp"

#include <algorithm>

#include "core/common/pose.hpp"
#include "core/data/object_features.hpp"

namespace dt {

std::size_t observation_size(std::size_t dofs, std::size_t fingertips, bool goal_rotation) {
  return 6 * dofs + 13 * fingertips + 30 + (goal_rotation ? 4 : 0);
}

std::size_t observation_dim(const Experiment& e) {
  const std::size_t base = observation_size(e.scene.dof_count(), e.hand.fingertips.size(), e.config.env.goal_rotation);
  return e.config.env.object_features ? base + read_object_features(features_path(e.config.features, e.config.references)).latent_dim : base;
}

void write_observation(const ObservationInput& in, double* o) {
  const Reference& ref = in.reference;
  const WorldState& st = in.state;
  const std::size_t next = in.next;
  const std::size_t dofs = ref.dofs;
  const double* ref_next = ref.qpos(next);
  const double inv_dt = 1.0 / in.control_dt;
  auto put = [&](double v) { *o++ = v; };
  auto put3 = [&](const Eigen::Vector3d& v) {
    put(v.x());
    put(v.y());
    put(v.z());
  };
  auto put4 = [&](const Eigen::Quaterniond& q) {
    put(q.w());
    put(q.x());
    put(q.y());
    put(q.z());
  };
  for (std::size_t d = 0; d < dofs; ++d) put(st.hand_qpos[d]);
  for (std::size_t d = 0; d < dofs; ++d) put(0.2 * st.hand_qvel[d]);
  for (std::size_t k = 0; k < in.fingertips; ++k) {
    put3(in.tips[k]);
    put4(in.tip_rotations[k]);
    put3((in.tips[k] - in.previous_tips[k]) * inv_dt);
    put3(2.0 * inv_dt * (in.tip_rotations[k] * in.previous_tip_rotations[k].conjugate()).vec());
  }
  put3(in.palm);
  for (int k = 3; k < 6; ++k) put(st.hand_qpos[static_cast<std::size_t>(k)]);
  for (std::size_t d = 0; d < dofs; ++d) put(in.previous_action[d]);
  const double* object_velocity = in.object_velocity;
  const Pose object = pose_from7(in.object_pose);
  put3(object.position);
  put4(object.rotation);
  put3(Eigen::Vector3d(object_velocity[0], object_velocity[1], object_velocity[2]));
  put3(0.2 * Eigen::Vector3d(object_velocity[3], object_velocity[4], object_velocity[5]));
  put3(ref.object_pose(next).position - object.position);
  put3(Eigen::Vector3d(ref_next[0] - st.hand_qpos[0], ref_next[1] - st.hand_qpos[1], ref_next[2] - st.hand_qpos[2]));
  put4(quat_from_wrist_euler(ref_next[3], ref_next[4], ref_next[5]) *
       quat_from_wrist_euler(st.hand_qpos[3], st.hand_qpos[4], st.hand_qpos[5]).conjugate());
  for (std::size_t d = 0; d < dofs; ++d) put(ref_next[d] - st.hand_qpos[d]);
  for (std::size_t d = 0; d < dofs; ++d) put(ref_next[d]);
  for (std::size_t d = 0; d < dofs; ++d) put(in.cum[d]);
  put(static_cast<double>(ref.frames() - 1 - next) * in.control_dt);
  if (in.goal_rotation) {
    // One sign of the double cover, so that a small turn owed reads near (1, 0, 0, 0) whichever
    // sign the poses carry.
    Eigen::Quaterniond q = ref.object_pose(next).rotation * object.rotation.conjugate();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    put4(q);
  }
  for (std::size_t k = 0; k < in.feature_dim; ++k) put(in.feature[k]);
}

std::vector<ObservationSlice> observation_layout(std::size_t dofs, std::size_t fingertips, bool goal_rotation,
                                               std::size_t feature_dim) {
  const std::string qpos_units = "m (x, y, z), rad (wrist roll, pitch, yaw; finger joints)";
  std::vector<ObservationSlice> out;
  std::size_t at = 0;
  const auto add = [&](const char* name, std::size_t size, const char* meaning, const std::string& units) {
    out.push_back({name, at, size, meaning, units});
    at += size;
  };
  add("hand_qpos", dofs, "the hand's joint positions, wrist DoF first (x, y, z, roll, pitch, yaw), then the fingers", qpos_units);
  add("hand_qvel", dofs, "0.2 x the hand's joint velocities", "0.2 m/s, 0.2 rad/s");
  add("fingertips", 13 * fingertips,
      "per fingertip: position 3, quaternion (w, x, y, z) 4, linear velocity 3, angular velocity 3 (finite differences over a control step)",
      "m, -, m/s, rad/s (world frame)");
  add("palm_position", 3, "the palm centre", "m (world)");
  add("palm_euler", 3, "the wrist's roll, pitch, yaw (hand_qpos 3..5)", "rad");
  add("previous_action", dofs, "the action of the previous step", "[-1, 1]");
  add("object_position", 3, "the object's position", "m (world)");
  add("object_quaternion", 4, "the object's orientation (w, x, y, z)", "-");
  add("object_linear_velocity", 3, "the object's linear velocity", "m/s");
  add("object_angular_velocity", 3, "0.2 x the object's angular velocity", "0.2 rad/s");
  add("goal_minus_object_position", 3, "the reference object position at the next frame minus the object's", "m");
  add("delta_wrist_position", 3, "the reference wrist position at the next frame minus the wrist's", "m");
  add("delta_wrist_rotation", 4, "q_ref_next * q_wrist^-1 (w, x, y, z), the wrist's rotations from its Euler angles", "-");
  add("delta_qpos", dofs, "the reference qpos at the next frame minus hand_qpos", qpos_units);
  add("next_reference_qpos", dofs, "the reference qpos at the next frame", qpos_units);
  add("cumulative_residual", dofs, "the action rule's cumulative residual (PD target minus baseline)", qpos_units);
  add("time_left", 1, "time until the reference's last frame", "s");
  if (goal_rotation)
    add("goal_rotation", 4, "q_ref_next * q_object^-1 (w, x, y, z; w >= 0): the reference object's orientation at the next frame relative to the object's (env.goal_rotation)", "-");
  if (feature_dim > 0) add("object_feature", feature_dim, "the object encoder's latent (env.object_features)", "-");
  return out;
}

}  // namespace dt
