#include "core/env/reference_baseline.hpp"

#include <algorithm>

#include "core/common/error.hpp"
#include "core/references/retarget.hpp"
#include "core/scene/object_sdf.hpp"
#include "core/task/grasp_offset.hpp"

namespace dt {

bool has_default_baseline(const ResidualActionConfig& c) { return has_grasp_offset(c) || c.squeeze > 0; }

void default_baseline(const Experiment& e, const ObjectModel& object, const Reference& ref, std::vector<double>& out) {
  const ResidualActionConfig& c = e.config.env.action;
  const std::size_t T = ref.frames(), D = ref.dofs;
  if (has_grasp_offset(c)) {
    grasp_offset_baseline(c, ref.hand_qpos.data(), T, D, out);
  } else {
    out = ref.hand_qpos;
  }
  if (!(c.squeeze > 0) || object.none()) return;
  std::vector<double> squeezed;
  try {
    const Retargeter fingers(e.scene, e.hand);
    const ObjectSdf sdf(object);
    squeezed = fingers.squeeze_targets(ref.hand_qpos, RetargetObject{&sdf, ref.object_pos.data(), ref.object_quat.data()},
                                       c.squeeze, c.squeeze_touch);
  } catch (const Error& error) {
    throw ConfigError(e.config.where("env.action.squeeze") + ": " + error.what());
  }
  // The squeeze's change, a leading mean over squeeze_frames: it grows over the frames before the
  // touch begins, so that the hand grips by the time the reference moves the object (a human
  // digit reaches the surface as the lift starts), and fades before the touch ends (a release).
  const std::size_t window = std::max<std::size_t>(1, static_cast<std::size_t>(c.squeeze_frames));
  std::vector<double> sum(D, 0.0);
  for (std::size_t k = T; k-- > 0;) {
    for (std::size_t d = 0; d < D; ++d) {
      sum[d] += squeezed[k * D + d] - ref.hand_qpos[k * D + d];
      if (k + window < T) sum[d] -= squeezed[(k + window) * D + d] - ref.hand_qpos[(k + window) * D + d];
      out[k * D + d] += sum[d] / static_cast<double>(window);
    }
  }
}

}  // namespace dt
