#include "core/env/hand_points.hpp"

namespace dt {

HandPoints::HandPoints(const Scene& scene, const HandDescription& hand) {
  for (const LinkPoint& p : hand.fingertips) {
    const LinkFrame& f = scene.link(p.link);
    tips_.push_back({f.body, f.in_body * Pose{p.offset, Eigen::Quaterniond::Identity()}});
  }
  const LinkFrame& pf = scene.link(hand.palm_center.link);
  palm_ = {pf.body, pf.in_body * Pose{hand.palm_center.offset, Eigen::Quaterniond::Identity()}};
}

void HandPoints::compute(const WorldState& s, Eigen::Vector3d* tips, Eigen::Quaterniond* rotations,
                         Eigen::Vector3d& palm) const {
  for (std::size_t k = 0; k < tips_.size(); ++k) {
    const Pose p = pose_from7(s.body_poses.data() + 7 * tips_[k].body) * tips_[k].in_body;
    tips[k] = p.position;
    if (rotations) rotations[k] = p.rotation;
  }
  palm = (pose_from7(s.body_poses.data() + 7 * palm_.body) * palm_.in_body).position;
}

}  // namespace dt
