#include "core/host/plugin_host.hpp"

#define BOOST_DLL_USE_STD_FS 1
#include <dextrack/dt_encoder.h>
#include <dextrack/dt_generator.h>
#include <dextrack/dt_hand.h>
#include <dextrack/dt_learner.h>
#include <dextrack/dt_perception.h>
#include <dextrack/dt_physics.h>
#include <dextrack/dt_robot.h>

#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/dll/runtime_symbol_info.hpp>
#include <boost/dll/shared_library.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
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

// What a plugin may declare: more is refused (a count or string past these is a broken plugin).
constexpr uint32_t kMaxDescriptors = 64;
constexpr std::size_t kMaxNameLength = 128, kMaxVersionLength = 64, kMaxDescriptionLength = 1024;

// A plugin's string, null allowed; nullopt-like: false when it runs past `bound` characters.
bool bounded_text(const char* s, std::size_t bound, std::string& out) {
  if (s == nullptr) return true;
  const std::size_t n = strnlen(s, bound + 1);
  if (n > bound) return false;
  out.assign(s, n);
  return true;
}

// The file name's claim: libdextrack_physics_mujoco.so is named for dextrack.physics.mujoco, and
// a library named for a prefix of a plugin's name (libdextrack_perception.so) may hold it.
std::size_t claim(const fs::path& library, const std::string& plugin) {
  std::string stem = library.stem().string();
  if (stem.rfind("lib", 0) == 0) stem = stem.substr(3);
  std::string name = plugin;
  std::replace(name.begin(), name.end(), '.', '_');
  if (stem.empty() || name.rfind(stem, 0) != 0) return 0;
  return name.size() == stem.size() || name[stem.size()] == '_' ? stem.size() : 0;
}

// The probe's wire format: one record a line, fields apart by the unit separator.
constexpr char kField = '\x1f';
std::string clean(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == kField) c = ' ';
  return s;
}

std::string signal_text(int signal) {
  const char* name = sigabbrev_np(signal);
  return "signal " + std::to_string(signal) + (name ? std::string(" (SIG") + name + ")" : std::string());
}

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

void PluginHost::refuse(const fs::path& path, const std::string& name, const std::string& reason) const {
  refusals_.push_back({path, name, reason});
  log::write(log::Level::debug, "plugin host", path.string() + ": refused: " + reason);
}

void PluginHost::load_from(const std::vector<fs::path>& search_path) {
  search(search_path);
  load_all();
}

void PluginHost::load_all() {
  for (const fs::path& f : libraries_) load(f);
}

void PluginHost::search(const std::vector<fs::path>& search_path) {
  for (const fs::path& dir : search_path) {
    searched_.push_back(dir);
    std::error_code ec;
    if (fs::is_regular_file(dir, ec)) {
      libraries_.push_back(dir);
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
    libraries_.insert(libraries_.end(), files.begin(), files.end());
  }
}

void PluginHost::load_library(const fs::path& path) { load(path); }

namespace {
fs::path library_key(const fs::path& path) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(path, ec);
  return ec ? path : canonical;
}

// A descriptor's texts, as far as they could be read (name "" until it is known to be sound).
struct DescriptorText {
  std::string name, version = "?", description;
};

// Why descriptor i cannot be admitted, or "" when it can: its size, texts, name, ABI, kind, vtable
// and the functions its kind and capabilities require. Copies it into `d` (at the size it declares).
std::string descriptor_refusal(const dt_plugin_descriptor* raw, uint32_t i, const std::string& host_range,
                               dt_plugin_descriptor& d, DescriptorText& text) {
  if (raw == nullptr || raw->struct_size < offsetof(dt_plugin_descriptor, vtable) + sizeof(void*))
    return "descriptor " + std::to_string(i) + " is null or too small";
  std::memcpy(&d, raw, std::min<size_t>(raw->struct_size, sizeof(d)));
  std::string name;
  if (!bounded_text(d.name, kMaxNameLength, name))
    return "descriptor " + std::to_string(i) + ": a name longer than " + std::to_string(kMaxNameLength) + " characters";
  text.name = name;
  if (!bounded_text(d.version, kMaxVersionLength, text.version) ||
      !bounded_text(d.description, kMaxDescriptionLength, text.description))
    return "a version or description longer than " + std::to_string(kMaxVersionLength) + " / " +
           std::to_string(kMaxDescriptionLength) + " characters";
  if (!std::regex_match(name, dotted_name()))
    return "plugin name '" + name + "' is not a dotted lower-case name like 'vendor.kind.name'";
  if (DT_VERSION_MAJOR(d.abi_version) != DT_ABI_VERSION_MAJOR)
    return "built for ABI " + abi_text(d.abi_version) + ", this host speaks ABI " + host_range;
  if (d.kind != DT_KIND_PHYSICS && d.kind != DT_KIND_HAND && d.kind != DT_KIND_LEARNER && d.kind != DT_KIND_ENCODER &&
      d.kind != DT_KIND_PERCEPTION && d.kind != DT_KIND_ROBOT && d.kind != DT_KIND_GENERATOR)
    return "unknown plugin kind " + std::to_string(d.kind);
  if (d.vtable == nullptr) return "no vtable";
  std::string missing;
  for (const RequiredFunction& f : required_functions(d.kind))
    if (!vtable_has(d.vtable, f.offset)) missing += (missing.empty() ? "" : ", ") + std::string(f.name);
  if (!missing.empty()) return std::string("the ") + kind_name(d.kind) + " vtable lacks required function(s): " + missing;
  for (const CapabilityFunction& f : capability_functions(d.kind))
    if ((d.capabilities & f.capability) && !vtable_has(d.vtable, f.offset))
      missing += (missing.empty() ? "" : ", ") + std::string(f.name);
  if (!missing.empty()) return "declares capabilities it does not implement (missing: " + missing + ")";
  return "";
}
}  // namespace

bool PluginHost::is_loaded(const fs::path& path) const {
  return std::find(loaded_paths_.begin(), loaded_paths_.end(), library_key(path)) != loaded_paths_.end();
}

void PluginHost::load(const fs::path& path) const {
  if (is_loaded(path)) return;
  loaded_paths_.push_back(library_key(path));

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
  if (response.descriptor_count > kMaxDescriptors) {
    refuse(path, "", "the library declares " + std::to_string(response.descriptor_count) + " plugins (at most " +
                         std::to_string(kMaxDescriptors) + ")");
    return;
  }

  for (uint32_t i = 0; i < response.descriptor_count; ++i) {
    dt_plugin_descriptor d{};
    DescriptorText text;
    const std::string refusal = descriptor_refusal(response.descriptors[i], i, host_range, d, text);
    if (!refusal.empty()) {
      refuse(path, text.name, refusal);
      continue;
    }
    const std::string& name = text.name;
    if (const auto existing = loaded(name)) {
      refuse(path, name, "duplicate plugin name '" + name + "' (already loaded from " + existing->path.string() + ")");
      continue;
    }
    auto plugin = std::make_shared<Plugin>();
    plugin->name = name;
    plugin->version = text.version.empty() ? "?" : text.version;
    plugin->description = text.description;
    plugin->kind = d.kind;
    plugin->abi_version = d.abi_version;
    plugin->capabilities = d.capabilities;
    plugin->vtable = d.vtable;
    plugin->path = path;
    plugin->library = library;
    plugins_.push_back(std::move(plugin));
  }
}

std::shared_ptr<const Plugin> PluginHost::loaded(const std::string& name) const {
  for (const auto& p : plugins_)
    if (p->name == name) return p;
  return nullptr;
}

std::shared_ptr<const Plugin> PluginHost::find(const std::string& name) const {
  if (auto p = loaded(name)) return p;
  // 1. The libraries whose file names claim it, the longest claim first.
  std::vector<std::pair<std::size_t, fs::path>> claims;
  for (const fs::path& f : libraries_)
    if (const std::size_t c = claim(f, name); c > 0 && !is_loaded(f)) claims.emplace_back(c, f);
  std::stable_sort(claims.begin(), claims.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [length, f] : claims) {
    load(f);
    if (auto p = loaded(name)) return p;
  }
  // 2. Any other library, probed in a child first: loaded here only when it declares the name.
  for (const fs::path& f : libraries_) {
    if (is_loaded(f)) continue;
    const Listing& listing = probed(f);
    const bool declares = std::any_of(listing.plugins.begin(), listing.plugins.end(),
                                      [&](const auto& p) { return p->name == name; });
    if (!declares) continue;
    load(f);
    if (auto p = loaded(name)) return p;
  }
  return nullptr;
}

const PluginHost::Listing& PluginHost::probed(const fs::path& path) const {
  for (const auto& [p, listing] : probes_)
    if (p == path) return listing;
  probes_.emplace_back(path, probe_library(path));
  return probes_.back().second;
}

PluginHost::Listing PluginHost::probe() const {
  Listing out;
  for (const fs::path& f : libraries_) {
    if (is_loaded(f)) {  // as loaded here
      for (const auto& p : plugins_)
        if (p->path == f) out.plugins.push_back(p);
      for (const Refusal& r : refusals_)
        if (r.path == f) out.refusals.push_back(r);
      continue;
    }
    const Listing& l = probed(f);
    out.refusals.insert(out.refusals.end(), l.refusals.begin(), l.refusals.end());
    for (const auto& p : l.plugins) {  // each child saw its library alone: duplicates are found here
      const auto first = std::find_if(out.plugins.begin(), out.plugins.end(), [&](const auto& q) { return q->name == p->name; });
      if (first == out.plugins.end()) out.plugins.push_back(p);
      else out.refusals.push_back({f, p->name, "duplicate plugin name '" + p->name + "' (already in " + (*first)->path.string() + ")"});
    }
  }
  return out;
}

PluginHost::Listing probe_library(const fs::path& path) {
  PluginHost::Listing out;
  const auto refused = [&](const std::string& reason) {
    out.refusals.push_back({path, "", reason});
    return out;
  };
  int fds[2];
  if (pipe(fds) != 0) return refused(std::string("cannot probe: pipe: ") + std::strerror(errno));
  // What the child says on stderr (a terminate message, say) ends its refusal's reason.
  std::FILE* said = std::tmpfile();
  const pid_t child = fork();
  if (child < 0) {
    close(fds[0]);
    close(fds[1]);
    if (said) std::fclose(said);
    return refused(std::string("cannot probe: fork: ") + std::strerror(errno));
  }
  if (child == 0) {  // the child: load, report, and leave without running the parent's exit handlers
    close(fds[0]);
    if (said) dup2(fileno(said), STDERR_FILENO);
    std::string report;
    {
      PluginHost host;
      host.load_library(path);
      for (const auto& p : host.plugins())
        report += "plugin" + std::string(1, kField) + clean(p->name) + kField + clean(p->version) + kField +
                  std::to_string(p->kind) + kField + std::to_string(p->abi_version) + kField +
                  std::to_string(p->capabilities) + kField + clean(p->description) + "\n";
      for (const Refusal& r : host.refusals()) report += "refused" + std::string(1, kField) + clean(r.name) + kField + clean(r.reason) + "\n";
      report += "end\n";
    }
    for (std::size_t at = 0; at < report.size();) {
      const ssize_t n = write(fds[1], report.data() + at, report.size() - at);
      if (n <= 0) break;
      at += static_cast<std::size_t>(n);
    }
    _exit(0);
  }
  close(fds[1]);
  // Read until the child closes its end, for at most 30 s (a library that hangs while loading).
  std::string text;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool hung = false;
  for (char buffer[4096];;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      hung = true;
      break;
    }
    pollfd pfd{fds[0], POLLIN, 0};
    if (poll(&pfd, 1, static_cast<int>(left.count())) <= 0) continue;
    const ssize_t n = read(fds[0], buffer, sizeof(buffer));
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  if (hung) kill(child, SIGKILL);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  std::string last_words;  // the child's last line on stderr
  if (said) {
    std::rewind(said);
    char line[512];
    while (std::fgets(line, sizeof(line), said))
      if (std::string l = clean(line); l.find_first_not_of(" \t") != std::string::npos)
        last_words = l.substr(l.find_first_not_of(" \t"), l.find_last_not_of(" \t") - l.find_first_not_of(" \t") + 1);
    std::fclose(said);
  }
  const std::string tail = last_words.empty() ? "" : ": " + last_words.substr(0, 300);
  if (hung) return refused("did not finish loading in 30 s (probed in a child process, killed)" + tail);
  if (WIFSIGNALED(status))
    return refused("crashed while loading: " + signal_text(WTERMSIG(status)) + " (probed in a child process)" + tail);
  if (text.size() < 4 || text.compare(text.size() - 4, 4, "end\n") != 0)
    return refused("exited with status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                   " while loading (a plugin must not end the process; probed in a child process)" + tail);
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, kField);) f.push_back(cell);
    if (f.size() == 7 && f[0] == "plugin") {
      auto p = std::make_shared<Plugin>();
      p->name = f[1];
      p->version = f[2];
      p->kind = static_cast<dt_plugin_kind>(std::stoul(f[3]));
      p->abi_version = static_cast<uint32_t>(std::stoul(f[4]));
      p->capabilities = std::stoull(f[5]);
      p->description = f[6];
      p->path = path;
      out.plugins.push_back(std::move(p));
    } else if (f.size() >= 2 && f[0] == "refused") {
      out.refusals.push_back({path, f[1], f.size() > 2 ? f[2] : ""});
    }
  }
  return out;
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
  // What there is, without loading anything more here.
  const Listing all = probe();
  std::string known;
  for (const auto& q : all.plugins)
    if (q->kind == kind) known += (known.empty() ? "" : ", ") + q->name;
  if (p)
    throw ConfigError("plugin '" + name + "' is a " + kind_name(p->kind) + " plugin, not a " + kind_name(kind) +
                      " plugin (" + kind_name(kind) + " plugins found: " + (known.empty() ? "none" : known) + ")");
  for (const Refusal& r : all.refusals)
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
