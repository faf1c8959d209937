// The hand points the reward and the observation use: fingertip poses and the palm centre, in the
// world, from a world's body poses. Computed alike by the environment and the trackers.
#pragma once

#include <vector>

#include "core/adapters/physics.hpp"
#include "core/scene/hand_description.hpp"
#include "core/scene/scene.hpp"

namespace dt {

class HandPoints {
 public:
  HandPoints(const Scene& scene, const HandDescription& hand);
  std::size_t fingertips() const { return tips_.size(); }
  // tips and tip_rotations hold fingertips() entries; tip_rotations may be null. No allocation.
  void compute(const WorldState& state, Eigen::Vector3d* tips, Eigen::Quaterniond* tip_rotations,
               Eigen::Vector3d& palm) const;

 private:
  struct Point {
    int body;
    Pose in_body;
  };
  std::vector<Point> tips_;
  Point palm_;
};

}  // namespace dt
