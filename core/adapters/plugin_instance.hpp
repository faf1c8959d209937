// What every adapter shares. plugin_vtable: a plugin's vtable for its kind, read at the size the
// plugin declares (what an older plugin's vtable lacks reads as null: the ABI only appends), and a
// plugin of another kind (or none) refused by name. PluginInstance: one instance a plugin created
// — its handle destroyed with it, every status checked against the plugin's last error, its state
// saved and loaded through the host's writer. The five kinds whose life is create → calls →
// destroy (learner, encoder, generator, perception, robot) are a PluginInstance with their own
// calls on top; physics (a model that creates worlds and renderers) and the hand (one describe
// call, no instance) use plugin_vtable alone.
#pragma once

#include <dextrack/sdk.hpp>

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/adapters/host_callbacks.hpp"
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

// A spec's options as the ABI's pairs; the strings stay owned by `options`, which must outlive them.
inline std::vector<dt_option> option_pairs(const std::map<std::string, std::string>& options) {
  std::vector<dt_option> pairs;
  pairs.reserve(options.size());
  for (const auto& [key, value] : options) pairs.push_back({key.c_str(), value.c_str()});
  return pairs;
}

template <class Vtable, class Handle>
class PluginInstance {
 public:
  PluginInstance(std::shared_ptr<const Plugin> plugin, dt_plugin_kind kind)
      : vt_(plugin_vtable<Vtable>(plugin.get(), kind)), plugin_(std::move(plugin)) {}
  ~PluginInstance() {
    if (handle_ != nullptr) vt_.destroy(handle_);
  }
  PluginInstance(const PluginInstance&) = delete;
  PluginInstance& operator=(const PluginInstance&) = delete;

  // The plugin's create(&spec, &handle); PluginError with its message when it refuses.
  template <class Spec>
  void create(const Spec& spec) {
    check(vt_.create(&spec, &handle_), "create");
  }
  void check(int32_t status, const char* what) const { check_status(status, *plugin_, what, vt_.last_error); }
  // The vtable's `entry` on this instance, checked: call("train", &dt_encoder_vtable::train, ...).
  template <class Entry, class... Args>
  void call(const char* what, Entry Vtable::*entry, Args&&... args) const {
    check((vt_.*entry)(handle_, std::forward<Args>(args)...), what);
  }

  const Plugin& plugin() const { return *plugin_; }
  const Vtable& vt() const { return vt_; }
  Handle* handle() const { return handle_; }

  // For the kinds with a state (learner, encoder, generator).
  std::string save() const {
    std::string bytes;
    check(vt_.save(handle_, string_writer(*plugin_), &bytes), "save");
    return bytes;
  }
  void load(const std::string& bytes) { check(vt_.load(handle_, bytes.data(), bytes.size()), "load"); }

 private:
  Vtable vt_;
  std::shared_ptr<const Plugin> plugin_;
  Handle* handle_ = nullptr;
};

}  // namespace dt
