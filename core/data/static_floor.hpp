// The static-object floor of a reference: its metrics if the hand sat exactly on the reference
// and the object never left its first pose. Computed from the reference alone, no simulation;
// every results table carries it, and a method that does not clear it measures nothing.
#pragma once

#include <vector>

#include "core/data/reference.hpp"
#include "core/task/metrics.hpp"

namespace dt {

// The static-object floor of one reference (frames 1 .. T-1, as a rollout is scored).
SequenceMetrics static_object_metrics(const Reference& reference, const std::vector<SuccessThreshold>& thresholds);

}  // namespace dt
