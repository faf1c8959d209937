// The `simulate` stage: step the experiment's scene under scripted targets in B worlds and
// summarise what happened (object rise, contacts, tracking of the targets, speed).
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

#include "core/setup/experiment.hpp"

namespace dt {

struct SimulateSummary {
  std::string physics, hand;
  unsigned worlds = 0, threads = 0;
  long control_steps = 0;
  double simulated_s = 0;
  double wall_s = 0;
  double physics_steps_per_s = 0;  // all worlds together
  double object_start_z = 0, object_end_z = 0, object_max_z = 0;
  std::size_t final_contacts = 0;  // hand-object contacts at the end (world 0)
  double max_target_error = 0;     // |target - q| over the hand DoF at the end (world 0)
  std::vector<std::string> fingertip_names;
  std::vector<std::array<double, 3>> fingertips;  // world positions at the end (world 0)
};

SimulateSummary run_simulate(const Experiment& experiment);

// A small table for the terminal, and the JSON written to run_dir/simulate.json.
void print_summary(const SimulateSummary& s, std::ostream& out);
std::string summary_json(const SimulateSummary& s);

}  // namespace dt
