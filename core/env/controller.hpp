// What acts in the environment: a controller maps observations to actions.
#pragma once

#include <cstddef>
#include <string>
#include <utility>

namespace dt {

// A controller maps observations to actions in [-1, 1] (worlds x dofs). Replay is the open-loop
// baseline; a trained policy is train.hpp's PolicyController.
class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  virtual void act(const double* observations, std::size_t worlds, std::size_t observation_dim, double* actions,
                   std::size_t dofs) = 0;
};

// Zero residual: the PD targets are the reference itself (or the baseline the environment was
// given in its place: "demonstration" replays a demonstration's targets that way).
class ReplayController : public Controller {
 public:
  explicit ReplayController(std::string name = "replay") : name_(std::move(name)) {}
  std::string name() const override { return name_; }
  void act(const double*, std::size_t worlds, std::size_t, double* actions, std::size_t dofs) override;

 private:
  std::string name_;
};

}  // namespace dt
