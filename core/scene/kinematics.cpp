#include "core/scene/kinematics.hpp"

#include "core/common/error.hpp"

namespace dt {

std::vector<Pose> forward_kinematics(const Scene& scene, const std::vector<double>& q, const Pose* object_pose) {
  if (q.size() != scene.dof_count())
    throw Error("forward_kinematics: expected " + std::to_string(scene.dof_count()) + " joint values, got " +
                std::to_string(q.size()));
  std::vector<Pose> world(scene.bodies.size());
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const Body& b = scene.bodies[i];
    Pose local = b.pose;
    const Joint& j = b.joint;
    if (j.dof_index >= 0) {
      const double v = q[static_cast<std::size_t>(j.dof_index)];
      if (j.type == DT_JOINT_REVOLUTE) local.rotation = (local.rotation * Eigen::Quaterniond(Eigen::AngleAxisd(v, j.axis))).normalized();
      if (j.type == DT_JOINT_PRISMATIC) local.position += local.rotation * (v * j.axis);
    }
    if (static_cast<int>(i) == scene.object_body && object_pose != nullptr) local = *object_pose;
    world[i] = b.parent < 0 ? local : world[static_cast<std::size_t>(b.parent)] * local;
  }
  return world;
}

Eigen::Vector3d link_point(const Scene& scene, const std::vector<Pose>& body_poses, const std::string& link,
                           const Eigen::Vector3d& offset) {
  const LinkFrame& f = scene.link(link);
  return body_poses.at(static_cast<std::size_t>(f.body)) * (f.in_body * offset);
}

std::vector<Pose> poses_from_buffer(const std::vector<double>& buffer) {
  std::vector<Pose> out(buffer.size() / 7);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = pose_from7(buffer.data() + 7 * i);
  return out;
}

}  // namespace dt
