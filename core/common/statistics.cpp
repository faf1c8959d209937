#include "core/common/statistics.hpp"

#include <algorithm>
#include <cmath>

#include "core/common/error.hpp"

namespace dt {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double upper_median(std::vector<double> v) {
  if (v.empty()) throw Error("upper_median of no values");
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::vector<std::size_t> weighted_sample(const std::vector<double>& weights, std::size_t n, std::mt19937_64& rng) {
  const bool uniform = std::all_of(weights.begin(), weights.end(), [](double w) { return w <= 0; });
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::pair<double, std::size_t>> keys;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const double w = uniform ? 1.0 : weights[i];
    if (!(w >= 0) || !std::isfinite(w)) throw Error("weighted sample: weight " + std::to_string(i) + " is not a finite number >= 0");
    const double r = u(rng);
    keys.push_back({w > 0 ? std::log(std::max(r, 1e-300)) / w : -INFINITY, i});  // log(u^(1/w))
  }
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < keys.size() && out.size() < n; ++k)
    if (keys[k].first > -INFINITY || uniform) out.push_back(keys[k].second);
  return out;
}

}  // namespace dt
