// The plugin host: the only place that knows how plugins are found, loaded and checked.
// It searches directories for shared libraries, negotiates the ABI with each, checks every
// descriptor (kind, dotted unique name, ABI major, required vtable functions) and records why a
// library or plugin was refused. A refused library never stops the others from loading.
#pragma once

#include <dextrack/dt_abi.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace boost::dll {
class shared_library;
}

namespace dt {

// One plugin, as found. `library` keeps the shared library loaded for as long as anything made
// from this plugin (an adapter, a model, a world) holds a copy of the pointer.
struct Plugin {
  std::string name;
  std::string version;
  std::string description;
  dt_plugin_kind kind = 0;
  uint32_t abi_version = 0;
  uint64_t capabilities = 0;
  const void* vtable = nullptr;
  std::filesystem::path path;
  std::shared_ptr<boost::dll::shared_library> library;

  bool has(uint64_t capability) const { return (capabilities & capability) == capability; }
};

struct Refusal {
  std::filesystem::path path;
  std::string name;  // empty when the library itself was refused
  std::string reason;
};

const char* kind_name(dt_plugin_kind kind);
// Capability bit names of a kind, joined with ",", e.g. "contacts,save_restore".
std::string capability_names(dt_plugin_kind kind, uint64_t capabilities);
std::string abi_text(uint32_t version);  // "1.0"

class PluginHost {
 public:
  // The default search path: <exe dir>/../lib/dextrack/plugins (the build tree and an install
  // prefix share this layout), then each directory in DEXTRACK_PLUGIN_PATH (':'-separated).
  static std::vector<std::filesystem::path> default_search_path();

  PluginHost();
  ~PluginHost();
  PluginHost(const PluginHost&) = delete;
  PluginHost& operator=(const PluginHost&) = delete;

  // Loads every library in each directory, in order (a file path loads that file alone).
  void load_from(const std::vector<std::filesystem::path>& search_path);
  void load_library(const std::filesystem::path& path);

  const std::vector<std::filesystem::path>& searched() const { return searched_; }
  const std::vector<std::shared_ptr<const Plugin>>& plugins() const { return plugins_; }
  const std::vector<Refusal>& refusals() const { return refusals_; }

  // The plugin of that name and kind; throws ConfigError naming what was found instead.
  std::shared_ptr<const Plugin> get(const std::string& name, dt_plugin_kind kind) const;
  std::shared_ptr<const Plugin> find(const std::string& name) const;  // null if absent
  std::vector<std::string> names_of_kind(dt_plugin_kind kind) const;

 private:
  void refuse(const std::filesystem::path& path, const std::string& name, const std::string& reason);

  std::vector<std::filesystem::path> searched_;
  std::vector<std::filesystem::path> loaded_paths_;
  std::vector<std::shared_ptr<const Plugin>> plugins_;
  std::vector<Refusal> refusals_;
};

// Throws PluginError "<plugin>: <what>: <message>" when status is not DT_OK.
void check_status(int32_t status, const Plugin& plugin, const char* what, const char* (*last_error)(void));

}  // namespace dt
