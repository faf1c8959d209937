// The plugin host: the only place that knows how plugins are found, loaded and checked.
// It searches directories for shared libraries, negotiates the ABI with each, checks every
// descriptor (kind, dotted unique name, ABI major, required vtable functions, bounded counts and
// strings) and records why a library or plugin was refused. A refused library never stops the
// others from loading.
//
// Commands load only what they name: search() lists the libraries without running any of their
// code, and find() loads the library whose file name is the plugin's (dextrack.physics.mujoco in
// libdextrack_physics_mujoco.so, or a library named for a prefix of it, as libdextrack_perception.so
// holds dextrack.perception.udp). A name no file name claims is looked up by probing the other
// libraries in child processes, so a library that crashes, aborts or exits while loading becomes a
// refusal naming it and its signal, never the end of the command; `dextrack plugins` probes
// every library that way.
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

  // Lists the libraries of each directory, in order (a file path: that file alone), loading none.
  void search(const std::vector<std::filesystem::path>& search_path);
  // Loads every library listed so far, in this process.
  void load_all();
  // search() then load_all().
  void load_from(const std::vector<std::filesystem::path>& search_path);
  void load_library(const std::filesystem::path& path);

  // Every library listed so far, each loaded in a child process (loads nothing here): what it
  // declares, or why it was refused. Libraries already loaded here are reported as loaded.
  struct Listing {
    std::vector<std::shared_ptr<const Plugin>> plugins;  // vtable and library null when probed
    std::vector<Refusal> refusals;
  };
  Listing probe() const;

  const std::vector<std::filesystem::path>& searched() const { return searched_; }
  const std::vector<std::shared_ptr<const Plugin>>& plugins() const { return plugins_; }
  const std::vector<Refusal>& refusals() const { return refusals_; }

  // The plugin of that name and kind, its library loaded when it was not; throws ConfigError naming
  // what was found instead.
  std::shared_ptr<const Plugin> get(const std::string& name, dt_plugin_kind kind) const;
  std::shared_ptr<const Plugin> find(const std::string& name) const;  // null if absent
  std::vector<std::string> names_of_kind(dt_plugin_kind kind) const;  // of the libraries loaded

 private:
  void refuse(const std::filesystem::path& path, const std::string& name, const std::string& reason) const;
  std::shared_ptr<const Plugin> loaded(const std::string& name) const;
  bool is_loaded(const std::filesystem::path& path) const;
  void load(const std::filesystem::path& path) const;
  const Listing& probed(const std::filesystem::path& path) const;

  std::vector<std::filesystem::path> searched_;
  std::vector<std::filesystem::path> libraries_;  // listed by search(), in order
  // What find() loads on demand: a lookup changes what is loaded, not what the host answers.
  mutable std::vector<std::filesystem::path> loaded_paths_;
  mutable std::vector<std::shared_ptr<const Plugin>> plugins_;
  mutable std::vector<Refusal> refusals_;
  mutable std::vector<std::pair<std::filesystem::path, Listing>> probes_;
};

// One library loaded in a child process (PluginHost::probe): its plugins, or why it was refused,
// a crash (with its signal), an abort, an exit or a hang while loading included.
PluginHost::Listing probe_library(const std::filesystem::path& path);

// Throws PluginError "<plugin>: <what>: <message>" when status is not DT_OK.
void check_status(int32_t status, const Plugin& plugin, const char* what, const char* (*last_error)(void));

}  // namespace dt
