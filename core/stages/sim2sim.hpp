// The `sim2sim` stage: the same controller over the same references in two or more engines. Per
// engine the paper's metrics; per sequence and engine pair the divergence of what they simulated.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "core/host/plugin_host.hpp"
#include "core/stages/evaluate.hpp"

namespace dt {

struct Divergence {
  std::string sequence, engine_a, engine_b;
  double object_position_m = 0;    // mean over frames of |p_a - p_b|
  double object_rotation_rad = 0;  // mean over frames of the angle between the orientations
  double hand_qpos = 0;            // mean over frames of (1/d) |q_a - q_b|_1
};

struct Sim2SimResult {
  std::vector<std::string> engines;
  std::vector<EvalResult> evals;        // one per engine
  std::vector<Divergence> divergences;  // every sequence, every pair of engines
};

Sim2SimResult run_sim2sim(const ExperimentConfig& config, const PluginHost& host);
void print_sim2sim(const Sim2SimResult& result, std::ostream& out);
std::string sim2sim_json(const Sim2SimResult& result);

}  // namespace dt
