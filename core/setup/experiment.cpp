#include "core/setup/experiment.hpp"

#include <dextrack/dt_physics.h>

#include "core/common/error.hpp"
#include "core/scene/scene_builder.hpp"

namespace dt {

std::vector<std::filesystem::path> plugin_search_path(const PluginsConfig& plugins, const ConfigSource& source) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path base = std::filesystem::path(source.file).parent_path();
  for (const std::string& p : plugins.search_path) {
    const std::filesystem::path path(p);
    out.push_back(path.is_relative() ? base / path : path);
  }
  for (const auto& p : PluginHost::default_search_path()) out.push_back(p);
  return out;
}

namespace {

std::shared_ptr<const Plugin> plugin_for(const ExperimentConfig& c, const PluginHost& host, const std::string& key,
                                         const std::string& name, dt_plugin_kind kind) {
  try {
    return host.get(name, kind);
  } catch (const ConfigError& e) {
    throw ConfigError(c.where(key) + ": " + e.what());
  }
}

void require_capability(const ExperimentConfig& c, const Plugin& p, uint64_t capability, const std::string& key,
                        const std::string& why) {
  if (p.has(capability)) return;
  throw ConfigError(c.where(key) + ": " + why + " needs the physics capability '" +
                    capability_names(DT_KIND_PHYSICS, capability) + "', which " + p.name + " lacks (it has: " +
                    capability_names(p.kind, p.capabilities) + ")");
}

}  // namespace

Experiment prepare_experiment(const ExperimentConfig& config, const PluginHost& host) {
  Experiment e;
  e.config = config;
  e.physics = plugin_for(config, host, "plugins.physics", config.plugins.physics, DT_KIND_PHYSICS);
  e.hand_plugin = plugin_for(config, host, "plugins.hand", config.plugins.hand, DT_KIND_HAND);
  // Only the learning stages need a learner; they call require_learner().
  if (host.find(config.learner.plugin))
    e.learner = plugin_for(config, host, "learner.plugin", config.learner.plugin, DT_KIND_LEARNER);
  if (host.find(config.features.plugin))
    e.encoder = plugin_for(config, host, "features.plugin", config.features.plugin, DT_KIND_ENCODER);
  if (config.scene.object.shape == "mesh")
    require_capability(config, *e.physics, DT_PHYSICS_CAP_CONVEX_MESH, "scene.object.shape", "a mesh object");
  if (config.simulate.threads > 1)
    require_capability(config, *e.physics, DT_PHYSICS_CAP_CONCURRENT_WORLDS, "simulate.threads",
                       "stepping worlds on several threads");
  if (!config.simulate.export_native.empty())
    require_capability(config, *e.physics, DT_PHYSICS_CAP_EXPORT_NATIVE, "simulate.export_native",
                       "exporting the native model");
  e.hand = with_overrides(describe_hand(e.hand_plugin), config.scene.hand);
  if (config.simulate.grasp.closed_fingers.size() != 0 &&
      config.simulate.grasp.closed_fingers.size() != e.hand.finger_joints.size())
    throw ConfigError(config.where("simulate.grasp.closed_fingers") + ": expected " +
                      std::to_string(e.hand.finger_joints.size()) + " values for " + e.hand.plugin_name + ", got " +
                      std::to_string(config.simulate.grasp.closed_fingers.size()));
  try {
    e.scene = build_scene(e.hand, config.scene);
  } catch (const ConfigError& err) {
    throw ConfigError(config.source.file + ": " + err.what());
  }
  return e;
}

const Plugin& require_learner(const Experiment& e) {
  if (!e.learner)
    throw ConfigError(e.config.where("learner.plugin") + ": unknown learner plugin '" + e.config.learner.plugin +
                      "' (run `dextrack plugins` to see the search path)");
  return *e.learner;
}

}  // namespace dt
