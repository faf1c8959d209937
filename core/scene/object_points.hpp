// Points sampled uniformly (by area) on an object's surface, in the object frame: the input of
// the geometry encoder. Primitive parts and convex meshes; deterministic for a seed.
#pragma once

#include <cstdint>
#include <vector>

#include "core/scene/object_model.hpp"

namespace dt {

// n x 3 values.
std::vector<double> sample_surface(const ObjectModel& object, std::size_t n, uint64_t seed);

}  // namespace dt
