// Header-only C++ helper for plugin authors: exceptions become statuses at the boundary, the
// thread-local last error, the host's log service, and the negotiate entry point.
//
//   dt_physics_vtable v = dt::sdk::init_struct<dt_physics_vtable>(DT_PHYSICS_VTABLE_VERSION);
//   v.step = dt::sdk::guarded<&step>;                 // every entry guarded, each set by name
//   static const dt_plugin_descriptor mine = dt::sdk::descriptor(DT_KIND_PHYSICS, "x.physics.y",
//                                                                 "1.0.0", "...", caps, &vtable);
//   DT_DEFINE_PLUGIN(&mine)
#ifndef DEXTRACK_SDK_HPP
#define DEXTRACK_SDK_HPP

#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include "dt_abi.h"

namespace dt::sdk {

// Throw this (or any std::exception) from plugin code; guard() turns it into a status.
class Error : public std::runtime_error {
 public:
  Error(dt_status status, const std::string& message) : std::runtime_error(message), status_(status) {}
  dt_status status() const noexcept { return status_; }

 private:
  dt_status status_;
};

inline std::string& last_error_storage() {
  thread_local std::string message;
  return message;
}

// Suitable as the vtable's last_error: valid until the next failing call on this thread.
inline const char* last_error() noexcept { return last_error_storage().c_str(); }

inline dt_status fail(dt_status status, const char* message) noexcept {
  try {
    last_error_storage() = message;
  } catch (...) {
  }
  return status;
}

// Runs f; any exception becomes a status with its message stored as the last error.
template <class F>
dt_status guard(F&& f) noexcept {
  try {
    f();
    return DT_OK;
  } catch (const Error& e) {
    return fail(e.status(), e.what());
  } catch (const std::bad_alloc&) {
    return fail(DT_ERROR_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return fail(DT_ERROR_GENERIC, e.what());
  } catch (...) {
    return fail(DT_ERROR_GENERIC, "unknown exception");
  }
}

// For void functions in a vtable (destroy): swallow everything, there is no status to return.
template <class F>
void guard_void(F&& f) noexcept {
  try {
    f();
  } catch (...) {
  }
}

// Vtable entries from plain C++ functions that may throw, so that no exception can cross the C
// boundary: dt::sdk::guarded<&f> has f's parameters and returns a dt_status (f's own when f returns
// one, DT_OK when it returns void); an exception becomes its status (Error's, out of memory or
// DT_ERROR_GENERIC) with its message as the last error. dt::sdk::guarded_void<&f> is for the void
// entries (destroy), which have no status to return: an exception is swallowed.
template <auto F>
struct GuardedEntry;
template <class... A, void (*F)(A...)>
struct GuardedEntry<F> {
  static dt_status call(A... a) noexcept { return guard([&] { F(a...); }); }
};
template <class... A, dt_status (*F)(A...)>
struct GuardedEntry<F> {
  static dt_status call(A... a) noexcept {
    dt_status status = DT_OK;
    const dt_status caught = guard([&] { status = F(a...); });
    return caught != DT_OK ? caught : status;
  }
};
template <auto F>
inline constexpr auto guarded = &GuardedEntry<F>::call;

template <auto F>
struct GuardedVoidEntry;
template <class... A, void (*F)(A...)>
struct GuardedVoidEntry<F> {
  static void call(A... a) noexcept { guard_void([&] { F(a...); }); }
};
template <auto F>
inline constexpr auto guarded_void = &GuardedVoidEntry<F>::call;

// Runs f; a std::invalid_argument from it (how plugin cores written without the SDK say "bad input")
// becomes an Error with DT_ERROR_INVALID_ARGUMENT.
template <class F>
void invalid_argument_as_status(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    throw Error(DT_ERROR_INVALID_ARGUMENT, e.what());
  }
}

// The newest ABI the host speaks, captured at negotiation (this plugin's own before it).
inline uint32_t& host_abi() {
  static uint32_t abi = DT_ABI_VERSION;
  return abi;
}

// Whether a host callback (a dt_write_fn, a collective's sum) succeeded, by the negotiated
// convention: a dt_status from ABI 1.9 (DT_OK), nonzero before.
inline bool callback_ok(int32_t result) {
  return host_abi() >= DT_ABI_STATUS_CALLBACKS ? result == DT_OK : result != 0;
}

// A vtable's save: hands the state to the host's writer; throws when there is none or it refuses.
inline void write_state(dt_write_fn write, void* context, const std::string& bytes) {
  if (write == nullptr || !callback_ok(write(context, bytes.data(), bytes.size())))
    throw Error(DT_ERROR_GENERIC, "the host's writer failed");
}

inline void require(bool condition, dt_status status, const std::string& message) {
  if (!condition) throw Error(status, message);
}

template <class T>
T* require_ptr(T* p, const char* what) {
  if (p == nullptr) throw Error(DT_ERROR_INVALID_ARGUMENT, std::string(what) + " is null");
  return p;
}

// The host's services, captured at negotiation.
inline dt_host_services& host_services() {
  static dt_host_services services{};
  return services;
}

inline void log(int32_t level, const char* plugin_name, const std::string& message) noexcept {
  const dt_host_services& s = host_services();
  if (s.log != nullptr) s.log(s.host_context, level, plugin_name, message.c_str());
}

// Element i of an array of size-prefixed structs whose producer may know an older or newer
// layout: copies what both sides know and zero-fills the rest.
template <class T>
T element(const void* array, uint32_t stride, uint32_t i) {
  T out{};
  const uint32_t n = stride < sizeof(T) ? stride : static_cast<uint32_t>(sizeof(T));
  std::memcpy(&out, static_cast<const char*>(array) + static_cast<size_t>(i) * stride, n);
  return out;
}

// Same, for one struct: reads min(struct_size, sizeof(T)) bytes.
template <class T>
T read_struct(const T* p) {
  T out{};
  uint32_t size = 0;
  std::memcpy(&size, p, sizeof(size));
  std::memcpy(&out, p, size < sizeof(T) ? size : sizeof(T));
  return out;
}

template <class T>
T init_struct(uint32_t version) {
  T out{};
  out.struct_size = sizeof(T);
  out.struct_version = version;
  return out;
}

inline dt_plugin_descriptor descriptor(dt_plugin_kind kind, const char* name, const char* version,
                                       const char* description, uint64_t capabilities,
                                       const void* vtable) {
  dt_plugin_descriptor d{};
  d.struct_size = sizeof(d);
  d.struct_version = DT_PLUGIN_DESCRIPTOR_VERSION;
  d.kind = kind;
  d.name = name;
  d.version = version;
  d.description = description;
  d.abi_version = DT_ABI_VERSION;
  d.capabilities = capabilities;
  d.vtable = vtable;
  return d;
}

// The body of dt_plugin_negotiate: checks the host's range and answers with the descriptors.
inline dt_status negotiate(const dt_negotiate_request* request, dt_negotiate_response* response,
                           const dt_plugin_descriptor* const* descriptors, uint32_t count) noexcept {
  if (request == nullptr || response == nullptr || response->struct_size < sizeof(dt_negotiate_response))
    return DT_ERROR_INVALID_ARGUMENT;
  response->plugin_abi = DT_ABI_VERSION;
  response->descriptor_count = 0;
  response->descriptors = nullptr;
  response->error = nullptr;
  if (DT_VERSION_MAJOR(request->host_abi_min) > DT_ABI_VERSION_MAJOR ||
      DT_VERSION_MAJOR(request->host_abi_max) < DT_ABI_VERSION_MAJOR) {
    response->error = "the host's ABI range does not include this plugin's major version";
    return DT_ERROR_ABI;
  }
  if (request->services != nullptr) {
    host_services() = read_struct(request->services);
  }
  host_abi() = request->host_abi_max;
  response->descriptor_count = count;
  response->descriptors = descriptors;
  return DT_OK;
}

}  // namespace dt::sdk

// Defines the library's one exported symbol. Arguments: pointers to dt_plugin_descriptor.
#define DT_DEFINE_PLUGIN(...)                                                                   \
  extern "C" DT_PLUGIN_EXPORT dt_status dt_plugin_negotiate(const dt_negotiate_request* request, \
                                                            dt_negotiate_response* response) {   \
    static const dt_plugin_descriptor* const descriptors[] = {__VA_ARGS__};                     \
    return dt::sdk::negotiate(request, response, descriptors,                                   \
                              static_cast<uint32_t>(sizeof(descriptors) / sizeof(descriptors[0]))); \
  }

#endif  // DEXTRACK_SDK_HPP
