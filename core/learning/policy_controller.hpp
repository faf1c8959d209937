// A trained policy as a controller: the one place a checkpoint becomes one.
#pragma once

#include <memory>
#include <string>

#include "core/adapters/learner.hpp"
#include "core/env/controller.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

// The policy's mean action, clamped to [-1, 1].
class PolicyController : public Controller {
 public:
  explicit PolicyController(Learner& learner, std::string name = "policy") : learner_(learner), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void act(const double* observations, std::size_t worlds, std::size_t observation_dim, double* actions,
           std::size_t dofs) override;

 private:
  Learner& learner_;
  std::string name_;
};

// A checkpoint's learner; the checkpoint must fit the experiment's learner and dimensions
// (InputError naming the file otherwise).
std::unique_ptr<Learner> load_policy(const Experiment& experiment, const std::string& path, std::size_t observation_dim,
                                     std::size_t dofs, const Collective* group = nullptr);

// A checkpoint's policy as a controller that owns its learner. The sizes come from the experiment
// (observation_dim), so no environment is built to learn them.
class LoadedPolicy : public Controller {
 public:
  LoadedPolicy(const Experiment& experiment, const std::string& checkpoint, std::string name);
  std::string name() const override { return controller_.name(); }
  void act(const double* observations, std::size_t worlds, std::size_t observation_dim, double* actions,
           std::size_t dofs) override {
    controller_.act(observations, worlds, observation_dim, actions, dofs);
  }
  Learner& learner() { return *learner_; }

 private:
  std::unique_ptr<Learner> learner_;
  PolicyController controller_;
};

}  // namespace dt
