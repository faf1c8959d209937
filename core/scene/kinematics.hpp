// Forward kinematics of the neutral scene: the world pose of every body for a hand
// configuration. Engine-free, so tests can check what an engine simulated against it.
#pragma once

#include <vector>

#include "core/scene/scene.hpp"

namespace dt {

// hand_qpos in the hand DoF order; the object sits at its scene pose unless object_pose is given.
std::vector<Pose> forward_kinematics(const Scene& scene, const std::vector<double>& hand_qpos,
                                     const Pose* object_pose = nullptr);

// World position of a point fixed to a hand link, from body world poses.
Eigen::Vector3d link_point(const Scene& scene, const std::vector<Pose>& body_poses, const std::string& link,
                           const Eigen::Vector3d& offset);

// Body world poses from a 7-per-body buffer (as read from an engine).
std::vector<Pose> poses_from_buffer(const std::vector<double>& buffer);

}  // namespace dt
