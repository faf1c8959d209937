// An experiment resolved against the plugins: the config checked against what the plugins can
// do, the hand described, the scene built. Everything a stage needs before it runs anything.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "core/adapters/hand.hpp"
#include "core/config/config.hpp"
#include "core/host/plugin_host.hpp"
#include "core/scene/scene.hpp"

namespace dt {

struct Experiment {
  ExperimentConfig config;
  std::shared_ptr<const Plugin> physics;
  std::shared_ptr<const Plugin> hand_plugin;
  std::shared_ptr<const Plugin> learner;  // null when learner.plugin is not found
  std::shared_ptr<const Plugin> encoder;  // null when features.plugin is not found
  HandDescription hand;  // with the config's overrides
  Scene scene;
};

// The config's plugins.search_path (relative to the config file), then the default path.
std::vector<std::filesystem::path> plugin_search_path(const PluginsConfig& plugins, const ConfigSource& source);

// Throws ConfigError (unknown plugin, missing capability: named with the key that asked for it)
// or InputError (bad URDF or mesh).
Experiment prepare_experiment(const ExperimentConfig& config, const PluginHost& host);

// The experiment's learner plugin; throws ConfigError naming learner.plugin when it was not found.
const Plugin& require_learner(const Experiment& experiment);

}  // namespace dt
