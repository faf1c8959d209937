#include "core/setup/experiment_references.hpp"

#include <algorithm>

#include "core/common/error.hpp"
#include "core/scene/scene_builder.hpp"

namespace dt {

ReferenceSet load_experiment_references(const Experiment& e) {
  const JointLimits limits{e.scene.dof_lower(), e.scene.dof_upper()};
  ReadOptions options;
  options.fps = 1.0 / (e.scene.timestep_s * e.scene.substeps);
  options.limits = &limits;
  options.expected_hand = e.hand.plugin_name;
  options.expected_dof_names = dof_names(e.hand);
  ReferenceSet refs = read_references(e.config.references.path, options);
  for (const Reference& r : refs.sequences)
    if (refs.object(r.object_id).none())
      throw InputError(e.config.references.path + ": sequence '" + r.name +
                       "' has no object (a hand-only capture, object category 'none'): it can be retargeted and "
                       "rendered, but the experiment's stages track an object");
  return refs;
}

std::vector<const Reference*> sequences_named(const ReferenceSet& refs, const std::vector<std::string>& names,
                                              const std::string& where) {
  std::vector<const Reference*> out;
  for (const std::string& name : names) {
    const Reference* r = refs.find(name);
    if (!r)
      throw ConfigError(where + ": no sequence '" + name + "' in " + refs.origin());
    out.push_back(r);
  }
  return out;
}

std::vector<const Reference*> select_splits(const ReferenceSet& refs, const EvalConfig& eval, const ConfigSource& source) {
  std::vector<const Reference*> out = sequences_named(refs, eval.sequences, source.where("eval.sequences"));
  if (!out.empty()) return out;
  if (eval.splits.empty()) {
    for (const Reference& r : refs.sequences) out.push_back(&r);
    return out;
  }
  const std::vector<std::string> known = refs.split_names();
  for (const std::string& split : eval.splits) {
    if (std::find(known.begin(), known.end(), split) == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ConfigError(source.where("eval.splits") + ": no split '" + split + "' in " + refs.origin() +
                        " (it has: " + list + ")");
    }
    for (const Reference* r : refs.split(split)) out.push_back(r);
  }
  return out;
}

}  // namespace dt
