#include "core/host/plugin_host.hpp"

#define BOOST_DLL_USE_STD_FS 1
#include <dextrack/dt_encoder.h>
#include <dextrack/dt_generator.h>
#include <dextrack/dt_hand.h>
#include <dextrack/dt_learner.h>
#include <dextrack/dt_perception.h>
#include <dextrack/dt_physics.h>
#include <dextrack/dt_robot.h>

#include <algorithm>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <sstream>

#include "core/common/error.hpp"
#include "core/common/log.hpp"

namespace dt {
namespace fs = std::filesystem;

namespace {

// The ABI majors this host speaks.
constexpr uint32_t kHostAbiMin = DT_MAKE_VERSION(1, 0);
constexpr uint32_t kHostAbiMax = DT_ABI_VERSION;

void host_log(void*, int32_t level, const char* plugin_name, const char* message) {
  const log::Level l = level <= DT_LOG_DEBUG ? log::Level::debug
                       : level == DT_LOG_INFO ? log::Level::info
                       : level == DT_LOG_WARNING ? log::Level::warning
                                                  : log::Level::error;
  log::write(l, plugin_name ? plugin_name : "plugin", message ? message : "");
}

const dt_host_services kServices = {sizeof(dt_host_services), DT_HOST_SERVICES_VERSION, nullptr, host_log};

struct RequiredFunction {
  const char* name;
  size_t offset;
};

#define DT_REQUIRED(type, member) \
  RequiredFunction { #member, offsetof(type, member) }

const std::vector<RequiredFunction>& required_functions(dt_plugin_kind kind) {
  static const std::vector<RequiredFunction> physics = {
      DT_REQUIRED(dt_physics_vtable, last_error),    DT_REQUIRED(dt_physics_vtable, model_create),
      DT_REQUIRED(dt_physics_vtable, model_destroy), DT_REQUIRED(dt_physics_vtable, world_create),
      DT_REQUIRED(dt_physics_vtable, world_destroy), DT_REQUIRED(dt_physics_vtable, world_reset),
      DT_REQUIRED(dt_physics_vtable, set_targets),   DT_REQUIRED(dt_physics_vtable, step),
      DT_REQUIRED(dt_physics_vtable, read_state)};
  static const std::vector<RequiredFunction> hand = {DT_REQUIRED(dt_hand_vtable, last_error),
                                                     DT_REQUIRED(dt_hand_vtable, describe)};
  static const std::vector<RequiredFunction> learner = {
      DT_REQUIRED(dt_learner_vtable, last_error), DT_REQUIRED(dt_learner_vtable, create),
      DT_REQUIRED(dt_learner_vtable, destroy),    DT_REQUIRED(dt_learner_vtable, act),
      DT_REQUIRED(dt_learner_vtable, update),     DT_REQUIRED(dt_learner_vtable, save),
      DT_REQUIRED(dt_learner_vtable, load)};
  static const std::vector<RequiredFunction> encoder = {
      DT_REQUIRED(dt_encoder_vtable, last_error), DT_REQUIRED(dt_encoder_vtable, create),
      DT_REQUIRED(dt_encoder_vtable, destroy),    DT_REQUIRED(dt_encoder_vtable, train),
      DT_REQUIRED(dt_encoder_vtable, encode),     DT_REQUIRED(dt_encoder_vtable, reconstruct),
      DT_REQUIRED(dt_encoder_vtable, save),       DT_REQUIRED(dt_encoder_vtable, load)};
  static const std::vector<RequiredFunction> perception = {
      DT_REQUIRED(dt_perception_vtable, last_error), DT_REQUIRED(dt_perception_vtable, create),
      DT_REQUIRED(dt_perception_vtable, destroy), DT_REQUIRED(dt_perception_vtable, poll)};
  static const std::vector<RequiredFunction> robot = {
      DT_REQUIRED(dt_robot_vtable, last_error), DT_REQUIRED(dt_robot_vtable, create),
      DT_REQUIRED(dt_robot_vtable, destroy),    DT_REQUIRED(dt_robot_vtable, info),
      DT_REQUIRED(dt_robot_vtable, configure),  DT_REQUIRED(dt_robot_vtable, activate),
      DT_REQUIRED(dt_robot_vtable, deactivate), DT_REQUIRED(dt_robot_vtable, cleanup),
      DT_REQUIRED(dt_robot_vtable, safe_stop),  DT_REQUIRED(dt_robot_vtable, read),
      DT_REQUIRED(dt_robot_vtable, write)};
  static const std::vector<RequiredFunction> generator = {
      DT_REQUIRED(dt_generator_vtable, last_error), DT_REQUIRED(dt_generator_vtable, create),
      DT_REQUIRED(dt_generator_vtable, destroy),    DT_REQUIRED(dt_generator_vtable, train),
      DT_REQUIRED(dt_generator_vtable, sample),     DT_REQUIRED(dt_generator_vtable, save),
      DT_REQUIRED(dt_generator_vtable, load)};
  static const std::vector<RequiredFunction> none;
  switch (kind) {
    case DT_KIND_GENERATOR: return generator;
    case DT_KIND_PERCEPTION: return perception;
    case DT_KIND_ROBOT: return robot;
    case DT_KIND_ENCODER: return encoder;
    case DT_KIND_PHYSICS: return physics;
    case DT_KIND_HAND: return hand;
    case DT_KIND_LEARNER: return learner;
    default: return none;
  }
}

// Optional functions a capability bit promises.
struct CapabilityFunction {
  uint64_t capability;
  const char* name;
  size_t offset;
};

const std::vector<CapabilityFunction>& capability_functions(dt_plugin_kind kind) {
  static const std::vector<CapabilityFunction> physics = {
      {DT_PHYSICS_CAP_SAVE_RESTORE, "state_size", offsetof(dt_physics_vtable, state_size)},
      {DT_PHYSICS_CAP_SAVE_RESTORE, "save_state", offsetof(dt_physics_vtable, save_state)},
      {DT_PHYSICS_CAP_SAVE_RESTORE, "restore_state", offsetof(dt_physics_vtable, restore_state)},
      {DT_PHYSICS_CAP_EXPORT_NATIVE, "export_native", offsetof(dt_physics_vtable, export_native)},
      {DT_PHYSICS_CAP_RENDER, "renderer_create", offsetof(dt_physics_vtable, renderer_create)},
      {DT_PHYSICS_CAP_RENDER, "renderer_destroy", offsetof(dt_physics_vtable, renderer_destroy)},
      {DT_PHYSICS_CAP_RENDER, "renderer_draw", offsetof(dt_physics_vtable, renderer_draw)}};
  static const std::vector<CapabilityFunction> perception = {
      {DT_PERCEPTION_CAP_NEEDS_TRUTH, "feed_truth", offsetof(dt_perception_vtable, feed_truth)}};
  static const std::vector<CapabilityFunction> robot = {
      {DT_ROBOT_CAP_STAND_IN, "stand_in_follow", offsetof(dt_robot_vtable, stand_in_follow)},
      {DT_ROBOT_CAP_STAND_IN, "stand_in_set_present", offsetof(dt_robot_vtable, stand_in_set_present)},
      {DT_ROBOT_CAP_STAND_IN, "stand_in_goals", offsetof(dt_robot_vtable, stand_in_goals)},
      {DT_ROBOT_CAP_STAND_IN, "stand_in_inject", offsetof(dt_robot_vtable, stand_in_inject)},
      {DT_ROBOT_CAP_PROBE, "probe", offsetof(dt_robot_vtable, probe)}};
  static const std::vector<CapabilityFunction> learner = {
      {DT_LEARNER_CAP_EXPORT, "export_policy", offsetof(dt_learner_vtable, export_policy)}};
  static const std::vector<CapabilityFunction> none;
  return kind == DT_KIND_PHYSICS      ? physics
         : kind == DT_KIND_PERCEPTION ? perception
         : kind == DT_KIND_ROBOT      ? robot
         : kind == DT_KIND_LEARNER    ? learner
                                      : none;
}

// A function pointer inside a vtable whose struct_size says how much of it the plugin filled.
bool vtable_has(const void* vtable, size_t offset) {
  uint32_t size = 0;
  std::memcpy(&size, vtable, sizeof(size));
  if (offset + sizeof(void (*)()) > size) return false;
  void (*fn)() = nullptr;
  std::memcpy(&fn, static_cast<const char*>(vtable) + offset, sizeof(fn));
  return fn != nullptr;
}

bool is_library_name(const fs::path& p) { return p.extension() == ".so"; }

const std::regex& dotted_name() {
  static const std::regex re("[a-z0-9_]+(\\.[a-z0-9_]+)+");
  return re;
}

}  // namespace

const char* kind_name(dt_plugin_kind kind) {
  switch (kind) {
    case DT_KIND_PHYSICS: return "physics";
    case DT_KIND_HAND: return "hand";
    case DT_KIND_LEARNER: return "learner";
    case DT_KIND_ENCODER: return "encoder";
    case DT_KIND_PERCEPTION: return "perception";
    case DT_KIND_ROBOT: return "robot";
    case DT_KIND_GENERATOR: return "generator";
    default: return "unknown";
  }
}

std::string capability_names(dt_plugin_kind kind, uint64_t caps) {
  static const std::vector<std::pair<uint64_t, const char*>> physics = {
      {DT_PHYSICS_CAP_CONTACTS, "contacts"},
      {DT_PHYSICS_CAP_SAVE_RESTORE, "save_restore"},
      {DT_PHYSICS_CAP_CONVEX_MESH, "convex_mesh"},
      {DT_PHYSICS_CAP_CONCURRENT_WORLDS, "concurrent_worlds"},
      {DT_PHYSICS_CAP_EXPORT_NATIVE, "export_native"},
      {DT_PHYSICS_CAP_BITWISE_RESTORE, "bitwise_restore"},
      {DT_PHYSICS_CAP_RENDER, "render"}};
  std::string out;
  uint64_t known = 0;
  static const std::vector<std::pair<uint64_t, const char*>> perception = {
      {DT_PERCEPTION_CAP_NEEDS_TRUTH, "needs_truth"}};
  static const std::vector<std::pair<uint64_t, const char*>> robot = {{DT_ROBOT_CAP_STAND_IN, "stand_in"},
                                                                      {DT_ROBOT_CAP_PROBE, "probe"}};
  static const std::vector<std::pair<uint64_t, const char*>> learner = {{DT_LEARNER_CAP_EXPORT, "export"},
                                                                         {DT_LEARNER_CAP_COLLECTIVE, "collective"}};
  static const std::vector<std::pair<uint64_t, const char*>> none;
  const auto& names = kind == DT_KIND_PHYSICS      ? physics
                      : kind == DT_KIND_PERCEPTION ? perception
                      : kind == DT_KIND_ROBOT      ? robot
                      : kind == DT_KIND_LEARNER    ? learner
                                                   : none;
  {
    for (const auto& [bit, name] : names) {
      known |= bit;
      if (caps & bit) out += (out.empty() ? "" : ",") + std::string(name);
    }
  }
  if (caps & ~known) {
    std::ostringstream s;
    s << std::hex << "0x" << (caps & ~known);
    out += (out.empty() ? "" : ",") + s.str();
  }
  return out.empty() ? "-" : out;
}

std::string abi_text(uint32_t v) {
  return std::to_string(DT_VERSION_MAJOR(v)) + "." + std::to_string(DT_VERSION_MINOR(v));
}

std::vector<fs::path> PluginHost::default_search_path() {
  std::vector<fs::path> out;
  const fs::path exe = boost::dll::program_location();
  out.push_back((exe.parent_path() / ".." / "lib" / "dextrack" / "plugins").lexically_normal());
  if (const char* env = std::getenv("DEXTRACK_PLUGIN_PATH")) {
    std::stringstream s(env);
    std::string item;
    while (std::getline(s, item, ':'))
      if (!item.empty()) out.emplace_back(item);
  }
  return out;
}

PluginHost::PluginHost() = default;
PluginHost::~PluginHost() = default;

void PluginHost::refuse(const fs::path& path, const std::string& name, const std::string& reason) {
  refusals_.push_back({path, name, reason});
  log::write(log::Level::debug, "plugin host", path.string() + ": refused: " + reason);
}

void PluginHost::load_from(const std::vector<fs::path>& search_path) {
  for (const fs::path& dir : search_path) {
    searched_.push_back(dir);
    std::error_code ec;
    if (fs::is_regular_file(dir, ec)) {
      load_library(dir);
      continue;
    }
    if (!fs::is_directory(dir, ec)) continue;  // a missing search directory is not an error
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      // Symlinks count (is_regular_file follows them); versioned names like .so.1 are skipped,
      // their unversioned link is the one loaded.
      if (is_library_name(e.path()) && fs::is_regular_file(e.path(), ec)) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) load_library(f);
  }
}

void PluginHost::load_library(const fs::path& path) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(path, ec);
  const fs::path key = ec ? path : canonical;
  if (std::find(loaded_paths_.begin(), loaded_paths_.end(), key) != loaded_paths_.end()) return;
  loaded_paths_.push_back(key);

  auto library = std::make_shared<boost::dll::shared_library>();
  std::error_code load_error;  // std::error_code: Boost.DLL is built on std::filesystem here
  library->load(path, boost::dll::load_mode::rtld_now | boost::dll::load_mode::rtld_local, load_error);
  if (load_error) {
    refuse(path, "", "not a loadable shared library (" + load_error.message() + ")");
    return;
  }
  if (!library->has(DT_NEGOTIATE_SYMBOL)) {
    refuse(path, "", std::string("exports no ") + DT_NEGOTIATE_SYMBOL + " (not a dextrack plugin)");
    return;
  }
  auto negotiate = library->get<dt_status(const dt_negotiate_request*, dt_negotiate_response*)>(DT_NEGOTIATE_SYMBOL);

  dt_negotiate_request request{sizeof(request), DT_NEGOTIATE_REQUEST_VERSION, kHostAbiMin, kHostAbiMax, &kServices};
  dt_negotiate_response response{};
  response.struct_size = sizeof(response);
  response.struct_version = DT_NEGOTIATE_RESPONSE_VERSION;
  dt_status status = DT_ERROR_GENERIC;
  try {
    status = negotiate(&request, &response);
  } catch (const std::exception& e) {
    refuse(path, "", std::string(DT_NEGOTIATE_SYMBOL) + " threw an exception across the C ABI: " + e.what());
    return;
  } catch (...) {
    refuse(path, "", std::string(DT_NEGOTIATE_SYMBOL) + " threw an exception across the C ABI");
    return;
  }
  const std::string host_range = abi_text(kHostAbiMin) + " to " + abi_text(kHostAbiMax);
  if (DT_VERSION_MAJOR(response.plugin_abi) != DT_ABI_VERSION_MAJOR) {
    refuse(path, "", "built for ABI " + abi_text(response.plugin_abi) + ", this host speaks ABI " + host_range);
    return;
  }
  if (status != DT_OK) {
    refuse(path, "", "negotiation failed (status " + std::to_string(status) +
                         (response.error ? std::string("): ") + response.error : std::string(")")));
    return;
  }
  if (response.descriptor_count > 0 && response.descriptors == nullptr) {
    refuse(path, "", "negotiation returned no descriptor array");
    return;
  }
  if (response.descriptor_count == 0) {
    refuse(path, "", "the library declares no plugins");
    return;
  }

  for (uint32_t i = 0; i < response.descriptor_count; ++i) {
    const dt_plugin_descriptor* raw = response.descriptors[i];
    if (raw == nullptr || raw->struct_size < offsetof(dt_plugin_descriptor, vtable) + sizeof(void*)) {
      refuse(path, "", "descriptor " + std::to_string(i) + " is null or too small");
      continue;
    }
    dt_plugin_descriptor d{};
    std::memcpy(&d, raw, std::min<size_t>(raw->struct_size, sizeof(d)));
    const std::string name = d.name ? d.name : "";
    if (!std::regex_match(name, dotted_name())) {
      refuse(path, name, "plugin name '" + name + "' is not a dotted lower-case name like 'vendor.kind.name'");
      continue;
    }
    if (DT_VERSION_MAJOR(d.abi_version) != DT_ABI_VERSION_MAJOR) {
      refuse(path, name, "built for ABI " + abi_text(d.abi_version) + ", this host speaks ABI " + host_range);
      continue;
    }
    if (d.kind != DT_KIND_PHYSICS && d.kind != DT_KIND_HAND && d.kind != DT_KIND_LEARNER &&
        d.kind != DT_KIND_ENCODER && d.kind != DT_KIND_PERCEPTION && d.kind != DT_KIND_ROBOT &&
        d.kind != DT_KIND_GENERATOR) {
      refuse(path, name, "unknown plugin kind " + std::to_string(d.kind));
      continue;
    }
    if (d.vtable == nullptr) {
      refuse(path, name, "no vtable");
      continue;
    }
    std::string missing;
    for (const RequiredFunction& f : required_functions(d.kind))
      if (!vtable_has(d.vtable, f.offset)) missing += (missing.empty() ? "" : ", ") + std::string(f.name);
    if (!missing.empty()) {
      refuse(path, name, std::string("the ") + kind_name(d.kind) + " vtable lacks required function(s): " + missing);
      continue;
    }
    for (const CapabilityFunction& f : capability_functions(d.kind))
      if ((d.capabilities & f.capability) && !vtable_has(d.vtable, f.offset))
        missing += (missing.empty() ? "" : ", ") + std::string(f.name);
    if (!missing.empty()) {
      refuse(path, name, "declares capabilities it does not implement (missing: " + missing + ")");
      continue;
    }
    if (const auto existing = find(name)) {
      refuse(path, name, "duplicate plugin name '" + name + "' (already loaded from " + existing->path.string() + ")");
      continue;
    }
    auto plugin = std::make_shared<Plugin>();
    plugin->name = name;
    plugin->version = d.version ? d.version : "?";
    plugin->description = d.description ? d.description : "";
    plugin->kind = d.kind;
    plugin->abi_version = d.abi_version;
    plugin->capabilities = d.capabilities;
    plugin->vtable = d.vtable;
    plugin->path = path;
    plugin->library = library;
    plugins_.push_back(std::move(plugin));
  }
}

std::shared_ptr<const Plugin> PluginHost::find(const std::string& name) const {
  for (const auto& p : plugins_)
    if (p->name == name) return p;
  return nullptr;
}

std::vector<std::string> PluginHost::names_of_kind(dt_plugin_kind kind) const {
  std::vector<std::string> out;
  for (const auto& p : plugins_)
    if (p->kind == kind) out.push_back(p->name);
  return out;
}

std::shared_ptr<const Plugin> PluginHost::get(const std::string& name, dt_plugin_kind kind) const {
  const auto p = find(name);
  if (p && p->kind == kind) return p;
  std::string known;
  for (const std::string& n : names_of_kind(kind)) known += (known.empty() ? "" : ", ") + n;
  if (p)
    throw ConfigError("plugin '" + name + "' is a " + kind_name(p->kind) + " plugin, not a " + kind_name(kind) +
                      " plugin (" + kind_name(kind) + " plugins found: " + (known.empty() ? "none" : known) + ")");
  for (const Refusal& r : refusals_)
    if (r.name == name) throw ConfigError("plugin '" + name + "' was refused: " + r.reason + " (" + r.path.string() + ")");
  throw ConfigError("unknown " + std::string(kind_name(kind)) + " plugin '" + name + "' (found: " +
                    (known.empty() ? "none" : known) + "; run `dextrack plugins` to see the search path)");
}

void check_status(int32_t status, const Plugin& plugin, const char* what, const char* (*last_error)(void)) {
  if (status == DT_OK) return;
  const char* message = last_error ? last_error() : nullptr;
  throw PluginError(status, plugin.name + ": " + what + ": " + (message && *message ? message : "failed") +
                                " (status " + std::to_string(status) + ")");
}

}  // namespace dt
