// A constant shift of every finger joint's target along a trajectory: how exactly a
// demonstration's targets must be met (eval's finger_offset) and the sampling planner's robust
// scoring (track.robust_draws).
#pragma once

#include <cstddef>
#include <random>

namespace dt {

// The hand's DoF order: wrist x, y, z, its 3 rotations, then the finger joints.
constexpr std::size_t kWristDofs = 3 + 3;

// Adds to each finger joint of `frames` rows (frames x dofs) one constant drawn from N(0, stddev^2).
inline void offset_fingers(double* rows, std::size_t frames, std::size_t dofs, double stddev, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  for (std::size_t d = kWristDofs; d < dofs; ++d) {
    const double shift = stddev * unit(rng);
    for (std::size_t f = 0; f < frames; ++f) rows[f * dofs + d] += shift;
  }
}

}  // namespace dt
