// Where a result came from, recorded in metrics.json and train.csv: dextrack's version and commit,
// the seed, and every plugin the experiment loaded with its version.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/setup/experiment.hpp"

namespace dt {

// {"dextrack": "0.1.0", "commit": "…", "seed": 1, "plugins": {"dextrack.physics.mujoco": "1.0.0", …}};
// the seed is the run's (learner.seed, which --seed N sets).
nlohmann::json provenance(const Experiment& experiment);
// The plugins as one CSV-safe field: "dextrack.physics.mujoco@1.0.0 dextrack.hand.allegro@1.0.0 …"
std::string plugin_versions(const Experiment& experiment);

}  // namespace dt
