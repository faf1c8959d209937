// The `eval` stage: a controller tracks every sequence of the chosen splits in the batched
// environment; the paper's metrics per sequence and per split go to metrics.json and a table.
#pragma once

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "core/data/reference.hpp"
#include "core/data/static_floor.hpp"
#include "core/env/controller.hpp"
#include "core/setup/experiment.hpp"
#include "core/setup/experiment_references.hpp"
#include "core/task/metrics.hpp"

namespace dt {

// What the controller made of one sequence, frame by frame (frames 1 .. T-1).
struct Trajectory {
  std::vector<double> object;  // frames x 7: position, quaternion w, x, y, z
  std::vector<double> qpos;    // frames x dofs
  std::vector<double> contacts;  // frames: hand-object contacts the engine reported
  std::vector<double> actions;   // frames x dofs: the actions the controller stepped with (or empty)
  std::vector<double> rewards;   // frames: the reward of each step (or empty)
};

struct EvalResult {
  std::string controller;
  std::vector<SequenceMetrics> sequences;
  std::vector<SplitMetrics> splits;
  std::vector<SplitMetrics> floor;  // the static-object floor of the same sequences, split by split
  std::map<std::string, Trajectory> trajectories;  // by sequence name, when recorded
};

// PD-target baselines by reference name (frames x dofs), for references the controller's residual
// should sit on something other than the reference itself (a tracking prior, a homotopy parent).
using Baselines = std::map<std::string, std::vector<double>>;

EvalResult evaluate(const Experiment& experiment, const ReferenceSet& references,
                    const std::vector<const Reference*>& sequences, Controller& controller, bool record = false,
                    bool show_progress = true, const Baselines* baselines = nullptr);

// The static-object floor (metrics.hpp) of these sequences, per split and "all", as an evaluation
// of its own; no simulation.
EvalResult static_object_floor(const std::vector<const Reference*>& sequences);
// Per-split summaries (each split in first-seen order, then "all" when there are several).
std::vector<SplitMetrics> summarise_splits(const std::vector<const Reference*>& sequences,
                                           const std::vector<SequenceMetrics>& metrics);

std::string metrics_json(const EvalResult& result, const Experiment& experiment);
// One row per split for the controller and one for the static-object floor beneath it.
void print_metrics_table(const EvalResult& result, std::ostream& out);

}  // namespace dt
