#include "core/env/controller.hpp"

#include <algorithm>

namespace dt {

void ReplayController::act(const double*, std::size_t worlds, std::size_t, double* actions, std::size_t dofs) {
  std::fill(actions, actions + worlds * dofs, 0.0);
}

}  // namespace dt
