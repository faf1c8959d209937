#include "core/adapters/perception.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/common/error.hpp"

namespace dt {

Perception::Perception(std::shared_ptr<const Plugin> plugin, const std::map<std::string, std::string>& options,
                       uint64_t seed)
    : instance_(std::move(plugin), DT_KIND_PERCEPTION) {
  const std::vector<dt_option> opts = option_pairs(options);
  dt_perception_spec spec{};
  spec.struct_size = sizeof(spec);
  spec.struct_version = DT_PERCEPTION_SPEC_VERSION;
  spec.seed = seed;
  spec.option_count = static_cast<uint32_t>(opts.size());
  spec.options = opts.data();
  instance_.create(spec);
}

void Perception::feed_truth(double now_s, const double* pose7) {
  if (instance_.vt().feed_truth) instance_.call("feed_truth", &dt_perception_vtable::feed_truth, now_s, pose7);
}

dt_pose_estimate Perception::poll(double now_s) {
  dt_pose_estimate e{};
  e.struct_size = sizeof(e);
  e.struct_version = DT_POSE_ESTIMATE_VERSION;
  instance_.call("poll", &dt_perception_vtable::poll, now_s, &e);
  return e;
}

void ObjectTracker::reset(const double* pose7, double now_s) {
  std::copy(pose7, pose7 + 7, pose_);
  std::fill(velocity_, velocity_ + 6, 0.0);
  stamp_ = now_s;
  sequence_ = 0;
}

bool ObjectTracker::update(const dt_pose_estimate& e) {
  // Not a repeat, and not older than what is known (an image from before the object was placed).
  if (!e.valid || (sequence_ != 0 && e.sequence <= sequence_) || e.stamp_s < stamp_) return false;
  const double dt = e.stamp_s - stamp_;
  if (dt > 1e-6) {
    for (int k = 0; k < 3; ++k) velocity_[k] = (e.pose[k] - pose_[k]) / dt;
    const Eigen::Quaterniond q0(pose_[3], pose_[4], pose_[5], pose_[6]), q1(e.pose[3], e.pose[4], e.pose[5], e.pose[6]);
    const Eigen::AngleAxisd delta(q1 * q0.conjugate());
    double angle = delta.angle();
    if (angle > M_PI) angle -= 2 * M_PI;  // the short way round
    const Eigen::Vector3d w = delta.axis() * angle / dt;
    for (int k = 0; k < 3; ++k) velocity_[3 + k] = w[k];
  }
  std::copy(e.pose, e.pose + 7, pose_);
  stamp_ = e.stamp_s;
  sequence_ = e.sequence;
  return true;
}

}  // namespace dt
