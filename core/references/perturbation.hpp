// Noisy references (DexTrack §4.3): perturb the hand trajectories of a reference set the way
// imperfect mocap or retargeting would, to measure a controller's robustness.
//   jitter       Gaussian noise of std `level` on every hand DoF, every frame (rad or m)
//   offset       a constant wrist offset of `level` m along world x
//   penetration  the wrist pushed `level` m along the palm normal (into what the hand holds)
//   outliers     each frame, with probability `level`, a hand state drawn uniformly in the limits
#pragma once

#include <string>
#include <vector>

#include "core/data/reference.hpp"
#include "core/scene/scene.hpp"

namespace dt {

const std::vector<std::string>& perturbation_kinds();

// Returns a perturbed copy; deterministic for a seed. `palm_normal` is in the palm frame.
ReferenceSet perturb(const ReferenceSet& references, const std::string& kind, double level, unsigned seed,
                     const Scene& scene, const Eigen::Vector3d& palm_normal);

}  // namespace dt
