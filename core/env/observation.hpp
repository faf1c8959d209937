// The policy's observation of one world: the one place its layout is written.
//
// Observation of one world (D = hand DoF, F = fingertips; 214 values for Allegro, D = 22, F = 4),
// in this order:
//   hand qpos                        D
//   0.2 * hand qvel                  D
//   fingertip states                 13 F  (per tip: position 3, quaternion 4, linear velocity 3,
//                                           angular velocity 3; velocities by finite differences)
//   palm centre position             3
//   palm Euler angles (the wrist's)  3
//   previous action                  D
//   object position                  3
//   object quaternion                4
//   object linear velocity           3
//   0.2 * object angular velocity    3
//   goal - object position           3     (reference object position at t+1)
//   delta target wrist position      3     (reference wrist at t+1 - wrist)
//   delta target wrist rotation      4     (quaternion q_ref * q^-1)
//   delta qpos                       D     (reference qpos at t+1 - qpos)
//   next reference qpos              D
//   cumulative residual              D
//   time left                        1     (s until the reference's last frame: an episode ends
//                                           there, so what is still to be earned depends on it;
//                                           without it PPO's critic cannot learn the returns)
//   goal rotation                    0, or 4 with env.goal_rotation (q_ref_next * q_object^-1,
//                                           w >= 0: the turn still owed to the reference object)
//   object feature                   0, or the encoder's latent (256) with env.object_features
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "core/adapters/physics.hpp"
#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// Without the object feature; goal_rotation: env.goal_rotation.
std::size_t observation_size(std::size_t dofs, std::size_t fingertips, bool goal_rotation);
// The environment's observation size for an experiment, without building one (with
// env.object_features, the latent size of the object features file).
std::size_t observation_dim(const Experiment& experiment);

// What one world's observation is made of (all caller-owned, fingertips entries per tip array).
struct ObservationInput {
  const WorldState& state;
  const Eigen::Vector3d* tips;
  const Eigen::Quaterniond* tip_rotations;
  const Eigen::Vector3d* previous_tips;  // a control step ago: the tips' velocities
  const Eigen::Quaterniond* previous_tip_rotations;
  std::size_t fingertips;
  const Eigen::Vector3d& palm;
  const double* previous_action;  // dofs
  const double* object_pose;      // 7: the simulated object's, or perception's estimate (deployment)
  const double* object_velocity;  // 6
  const Reference& reference;
  std::size_t next;  // the reference frame the controller is asked to reach
  const double* cum;  // dofs: the cumulative residual
  const double* feature;  // feature_dim values (env.object_features), or null
  std::size_t feature_dim;
  double control_dt;
  bool goal_rotation;  // env.goal_rotation
};

// Writes observation_size(dofs, fingertips, goal_rotation) + feature_dim values. Allocates nothing.
void write_observation(const ObservationInput& in, double* out);

// The layout above as data, for programs that rebuild the observation outside dextrack (export's
// spec): one slice per line of the table, in order, contiguous.
struct ObservationSlice {
  std::string name;
  std::size_t offset = 0, size = 0;
  std::string meaning, units;
};
std::vector<ObservationSlice> observation_layout(std::size_t dofs, std::size_t fingertips, bool goal_rotation,
                                               std::size_t feature_dim);

}  // namespace dt
