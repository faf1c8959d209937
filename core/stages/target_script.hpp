// Scripted PD targets for `dextrack simulate`: zero, hold, or a grasp-and-lift.
#pragma once

#include <vector>

#include "core/config/config.hpp"
#include "core/scene/scene.hpp"

namespace dt {

class TargetScript {
 public:
  TargetScript(const SimulateConfig& config, const Scene& scene);
  // Targets at time t (s) into out (scene.dof_count() values). Allocates nothing.
  void targets(double t, double* out) const;

 private:
  std::string kind_;
  GraspScriptConfig grasp_;
  std::vector<double> initial_, closed_, lower_, upper_;
};

}  // namespace dt
