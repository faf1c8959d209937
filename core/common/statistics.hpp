// Small statistics the stages share: one definition each.
#pragma once

#include <cstddef>
#include <random>
#include <vector>

namespace dt {

// The median (the mean of the two middle values of an even count); 0 for none.
double median(std::vector<double> values);
// The upper median: the value at index n / 2 once sorted (no averaging); values must not be empty.
double upper_median(std::vector<double> values);

// n distinct indices drawn with probability proportional to `weights` (>= 0; all zero = uniform),
// sequentially without replacement (Efraimidis-Spirakis keys); n >= size draws everything.
std::vector<std::size_t> weighted_sample(const std::vector<double>& weights, std::size_t n, std::mt19937_64& rng);

}  // namespace dt
