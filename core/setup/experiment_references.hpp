// An experiment's references: the file of references.path, checked against the experiment's
// hand, frame rate and joint limits, and the sequences of its eval.splits.
#pragma once

#include <vector>

#include "core/config/config.hpp"
#include "core/data/reference.hpp"
#include "core/setup/experiment.hpp"

namespace dt {

ReferenceSet load_experiment_references(const Experiment& experiment);

// The sequences of `names`, in that order; ConfigError at `where` (the key that lists them, e.g.
// source.where("train.sequences")) naming one the set lacks.
std::vector<const Reference*> sequences_named(const ReferenceSet& references, const std::vector<std::string>& names,
                                              const std::string& where);

// eval.sequences by name, else the sequences of eval.splits (all when empty); throws naming an
// unknown sequence or split.
std::vector<const Reference*> select_splits(const ReferenceSet& references, const EvalConfig& eval,
                                            const ConfigSource& source);

}  // namespace dt
