#include "core/data/static_floor.hpp"

namespace dt {

SequenceMetrics static_object_metrics(const Reference& ref, const std::vector<SuccessThreshold>& thresholds) {
  MetricsAccumulator acc;
  const Pose first = ref.object_pose(0);
  for (std::size_t t = 1; t < ref.frames(); ++t) acc.add(first, ref.object_pose(t), ref.object_symmetry, ref.qpos(t), ref.qpos(t), ref.dofs);
  SequenceMetrics m = acc.finish(thresholds);
  m.name = ref.name;
  m.split = ref.split;
  m.object = ref.object_id;
  m.motion = ref.motion;
  return m;
}

}  // namespace dt
