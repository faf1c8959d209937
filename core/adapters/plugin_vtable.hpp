// The front every adapter shares: a plugin's vtable for its kind, read at the size the plugin
// declares (what an older plugin's vtable lacks reads as null: the ABI only appends), and a plugin
// of another kind (or none) refused by name.
#pragma once

#include <dextrack/sdk.hpp>

#include <string>

#include "core/common/error.hpp"
#include "core/host/plugin_host.hpp"

namespace dt {

template <class Vtable>
Vtable plugin_vtable(const Plugin* plugin, dt_plugin_kind kind) {
  if (plugin == nullptr) throw ConfigError(std::string("no ") + kind_name(kind) + " plugin given");
  if (plugin->kind != kind)
    throw ConfigError("plugin '" + plugin->name + "' is a " + kind_name(plugin->kind) + " plugin, not a " +
                      kind_name(kind) + " plugin");
  return sdk::read_struct(static_cast<const Vtable*>(plugin->vtable));
}

}  // namespace dt
