#include "core/stages/demonstration_replay.hpp"

#include "core/common/error.hpp"
#include "core/task/finger_offset.hpp"

namespace dt {

std::vector<const Reference*> demonstrated(const std::vector<const Reference*>& sequences,
                                           const DemonstrationSet& demonstrations) {
  std::vector<const Reference*> out;
  for (const Reference* r : sequences)
    if (demonstrations.by_reference.count(r->name)) out.push_back(r);
  return out;
}

Baselines demonstration_baselines(const std::vector<const Reference*>& sequences,
                                  const DemonstrationSet& demonstrations, double finger_offset_rad, unsigned seed) {
  Baselines out;
  std::mt19937_64 rng(seed);
  for (const Reference* r : demonstrated(sequences, demonstrations)) {
    const Demonstration& d = demonstrations.by_reference.at(r->name);
    const std::size_t D = r->dofs;
    if (d.dofs != D)
      throw InputError("demonstration '" + r->name + "': " + std::to_string(d.dofs) + " DoF, its reference " +
                       std::to_string(D));
    if (d.frames() + 1 > r->frames())
      throw InputError("demonstration '" + r->name + "': " + std::to_string(d.frames()) +
                       " control steps, its reference has " + std::to_string(r->frames()) + " frames");
    std::vector<double> b(r->hand_qpos.begin(), r->hand_qpos.end());
    std::copy(d.targets.begin(), d.targets.end(), b.begin() + static_cast<std::ptrdiff_t>(D));  // step f's target is frame f + 1's
    offset_fingers(b.data() + D, r->frames() - 1, D, finger_offset_rad, rng);
    out[r->name] = std::move(b);
  }
  return out;
}

}  // namespace dt
