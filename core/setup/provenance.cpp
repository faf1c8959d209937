#include "core/setup/provenance.hpp"

#include "core/common/blas_kernels.hpp"
#include "core/common/build_info.hpp"

namespace dt {
namespace {

template <typename F>
void each_plugin(const Experiment& e, F&& f) {
  for (const auto& p : {e.physics, e.hand_plugin, e.learner, e.encoder})
    if (p) f(*p);
}

}  // namespace

nlohmann::json provenance(const Experiment& e) {
  nlohmann::json plugins = nlohmann::json::object();
  each_plugin(e, [&](const Plugin& p) { plugins[p.name] = p.version; });
  // The BLAS kernels change a learner's float sums in their last bits, and so a run's numbers.
  return {{"dextrack", build_version()}, {"commit", build_commit()}, {"seed", e.config.learner.seed},
          {"plugins", plugins}, {"blas_kernels", blas_kernels()}};
}

std::string plugin_versions(const Experiment& e) {
  std::string out;
  each_plugin(e, [&](const Plugin& p) { out += (out.empty() ? "" : " ") + p.name + "@" + p.version; });
  return out;
}

}  // namespace dt
