#include "core/mining/tracking_prior.hpp"

#include <filesystem>

namespace dt {

std::unique_ptr<LoadedPolicy> load_tracking_prior(const Experiment& e) {
  if (e.config.track.prior.empty()) return nullptr;
  return std::make_unique<LoadedPolicy>(e, e.config.track.prior,
                                        "prior " + std::filesystem::path(e.config.track.prior).filename().string());
}

}  // namespace dt
