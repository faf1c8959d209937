#include "core/references/perturbation.hpp"

#include <algorithm>
#include <random>

#include "core/common/error.hpp"

namespace dt {

const std::vector<std::string>& perturbation_kinds() {
  static const std::vector<std::string> k = {"jitter", "offset", "penetration", "outliers"};
  return k;
}

ReferenceSet perturb(const ReferenceSet& in, const std::string& kind, double level, unsigned seed, const Scene& scene,
                     const Eigen::Vector3d& palm_normal) {
  ReferenceSet out = in;
  if (level == 0) return out;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::vector<double> lower = scene.dof_lower(), upper = scene.dof_upper();
  // An outlier's wrist rotation is drawn from one turn: that already covers every orientation.
  std::vector<double> draw_lower = lower, draw_upper = upper;
  for (std::size_t d = 3; d < 6 && d < lower.size(); ++d) {
    draw_lower[d] = std::max(lower[d], -3.14);
    draw_upper[d] = std::min(upper[d], 3.14);
  }
  for (Reference& r : out.sequences) {
    const std::size_t D = r.dofs;
    for (std::size_t t = 0; t < r.frames(); ++t) {
      double* q = r.hand_qpos.data() + t * D;
      if (kind == "jitter") {
        for (std::size_t d = 0; d < D; ++d) q[d] += level * gauss(rng);
      } else if (kind == "offset") {
        q[0] += level;
      } else if (kind == "penetration") {
        const Eigen::Vector3d n = quat_from_wrist_euler(q[3], q[4], q[5]) * palm_normal.normalized();
        for (int k = 0; k < 3; ++k) q[k] += level * n[k];
      } else if (kind == "outliers") {
        if (unit(rng) < level)
          for (std::size_t d = 0; d < D; ++d) q[d] = draw_lower[d] + unit(rng) * (draw_upper[d] - draw_lower[d]);
      } else {
        throw ConfigError("unknown perturbation '" + kind + "'");
      }
      for (std::size_t d = 0; d < D; ++d) q[d] = std::clamp(q[d], lower[d], upper[d]);
    }
  }
  return out;
}

}  // namespace dt
