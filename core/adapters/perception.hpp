// The host's side of a perception plugin (dt_perception.h), and the object state the controller
// sees: the newest valid estimate, with velocities by finite differences between the last two
// (as the paper does with FoundationPose's poses).
#pragma once

#include <dextrack/dt_perception.h>

#include <map>
#include <memory>
#include <string>

#include "core/adapters/plugin_instance.hpp"

namespace dt {

class Perception {
 public:
  Perception(std::shared_ptr<const Plugin> plugin, const std::map<std::string, std::string>& options, uint64_t seed);

  const std::string& name() const { return instance_.plugin().name; }
  bool needs_truth() const { return instance_.plugin().has(DT_PERCEPTION_CAP_NEEDS_TRUTH); }
  void feed_truth(double now_s, const double* pose7);
  dt_pose_estimate poll(double now_s);  // throws PluginError when the source fails

 private:
  PluginInstance<dt_perception_vtable, dt_perception> instance_;
};

class ObjectTracker {
 public:
  // Starts from a known pose (the reference's first frame: the object is placed there) at rest.
  void reset(const double* pose7, double now_s);
  // Takes a valid estimate newer than the last one (in sequence and in time); returns whether it did.
  bool update(const dt_pose_estimate& estimate);
  const double* pose() const { return pose_; }          // position, quaternion w x y z
  const double* velocity() const { return velocity_; }  // linear (m/s), angular (rad/s), world frame
  double age(double now_s) const { return now_s - stamp_; }  // since the image of the newest estimate

 private:
  double pose_[7] = {0, 0, 0, 1, 0, 0, 0};
  double velocity_[6] = {0, 0, 0, 0, 0, 0};
  double stamp_ = 0;
  uint64_t sequence_ = 0;
};

}  // namespace dt
