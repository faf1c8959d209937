#include "core/env/observation.hpp"

#include <algorithm>

#include "core/common/pose.hpp"
#include "core/data/object_features.hpp"

namespace dt {

std::size_t observation_size(std::size_t dofs, std::size_t fingertips) { return 6 * dofs + 13 * fingertips + 30; }

std::size_t observation_dim(const Experiment& e) {
  const std::size_t base = observation_size(e.scene.dof_count(), e.hand.fingertips.size());
  return e.config.env.object_features ? base + read_object_features(features_path(e.config)).latent_dim : base;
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
  for (std::size_t k = 0; k < in.feature_dim; ++k) put(in.feature[k]);
}

}  // namespace dt
