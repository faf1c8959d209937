// The C++ adapter over a hand plugin: its description as a value (hand_description.hpp).
#pragma once

#include <memory>

#include "core/host/plugin_host.hpp"
#include "core/scene/hand_description.hpp"

namespace dt {

// Asks the plugin (a hand plugin) for its description.
HandDescription describe_hand(const std::shared_ptr<const Plugin>& plugin);

}  // namespace dt
