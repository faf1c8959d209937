/* dextrack plugin ABI: the part every plugin kind shares.
 *
 * Rules (see docs/plugin-abi.md):
 *  - A plugin library exports exactly one symbol, dt_plugin_negotiate, which the host calls
 *    explicitly after loading. Nothing registers itself in a static initialiser.
 *  - Every struct that crosses the boundary starts with struct_size and struct_version; fields
 *    are only ever appended. A reader treats a field beyond struct_size as absent (zero).
 *  - Vtables are structs of function pointers, each marked REQUIRED or OPTIONAL.
 *  - Instances are opaque; whoever allocates frees. Arrays are caller-owned buffers of doubles
 *    with explicit sizes, row-major.
 *  - No exception, longjmp or exit crosses the boundary: each call returns a dt_status and the
 *    message of the last failed call on the calling thread is read with the vtable's last_error.
 *
 * Prefixes: dt_ for types and functions, DT_ for constants and macros.
 */
#ifndef DEXTRACK_DT_ABI_H
#define DEXTRACK_DT_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ABI version: major changes break compatibility, minor ones only append. */
#define DT_ABI_VERSION_MAJOR 1u
#define DT_ABI_VERSION_MINOR 9u /* 1.1: dt_hand_description v2 (palm axes, motors); 1.2: learners, encoders;
                                  1.3: perception sources, robots, generators;
                                  1.4: physics renderer, robot stand-in (dry runs);
                                  1.5: robot probe and report, learner export;
                                  1.6: render view v2 (markers and lines, the hand hidden);
                                  1.7: learner spec v2 (a collective: data-parallel training);
                                  1.8: dt_geom v2 (the host's collision category and mask);
                                  1.9: host callbacks return a dt_status (DT_OK = go on) */
#define DT_MAKE_VERSION(major, minor) ((((uint32_t)(major)) << 16) | ((uint32_t)(minor) & 0xffffu))
#define DT_VERSION_MAJOR(v) (((uint32_t)(v)) >> 16)
#define DT_VERSION_MINOR(v) (((uint32_t)(v)) & 0xffffu)
#define DT_ABI_VERSION DT_MAKE_VERSION(DT_ABI_VERSION_MAJOR, DT_ABI_VERSION_MINOR)

/* The one symbol a plugin library exports. */
#define DT_NEGOTIATE_SYMBOL "dt_plugin_negotiate"

#if defined(_WIN32)
#define DT_PLUGIN_EXPORT __declspec(dllexport)
#else
#define DT_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

/* Status codes: 0 is success, everything else a failure whose text comes from last_error. */
typedef int32_t dt_status;
#define DT_OK 0
#define DT_ERROR_GENERIC 1          /* anything not covered below */
#define DT_ERROR_INVALID_ARGUMENT 2 /* a null pointer, a wrong buffer size, an unknown index */
#define DT_ERROR_UNSUPPORTED 3      /* the plugin lacks the capability that was asked for */
#define DT_ERROR_OUT_OF_MEMORY 4
#define DT_ERROR_NUMERIC 5          /* the simulation diverged (NaN, inf, exploding velocity) */
#define DT_ERROR_ENGINE 6           /* the wrapped engine reported an error */
#define DT_ERROR_ABI 7              /* version negotiation failed */

/* Log levels for dt_host_services.log. */
#define DT_LOG_DEBUG 0
#define DT_LOG_INFO 1
#define DT_LOG_WARNING 2
#define DT_LOG_ERROR 3

/* Plugin kinds. Each kind has its own header and vtable. */
typedef int32_t dt_plugin_kind;
#define DT_KIND_PHYSICS 1
#define DT_KIND_HAND 2
#define DT_KIND_LEARNER 3 /* dt_learner.h */
#define DT_KIND_ENCODER 4 /* dt_encoder.h */
#define DT_KIND_PERCEPTION 5 /* dt_perception.h */
#define DT_KIND_ROBOT 6 /* dt_robot.h */
#define DT_KIND_GENERATOR 7 /* dt_generator.h */

/* One option as text, e.g. {"hidden", "256,128"}: the plugin parses and checks it and refuses an
 * unknown key by name. Learners and encoders take their options this way. */
typedef struct dt_option {
  const char* key;
  const char* value;
} dt_option;

/* Receives a plugin's saved state, possibly in several calls. From ABI 1.9 it returns a dt_status,
 * as every entry point does: DT_OK to go on, an error to stop. A host older than 1.9 (its
 * host_abi_max below DT_ABI_STATUS_CALLBACKS) passes one that returns nonzero to go on and 0 to
 * stop, and a 1.9 host passes that one to a plugin built for an older ABI: the convention is the
 * negotiated one, never guessed from the value. dt::sdk::callback_ok reads both. */
typedef int32_t (*dt_write_fn)(void* context, const void* data, uint64_t size);
#define DT_ABI_STATUS_CALLBACKS DT_MAKE_VERSION(1, 9)

/* Services the host offers every plugin. Valid from negotiation until the library is unloaded. */
#define DT_HOST_SERVICES_VERSION 1u
typedef struct dt_host_services {
  uint32_t struct_size;
  uint32_t struct_version;
  void* host_context;
  /* REQUIRED (never null when given by the host). Thread-safe. */
  void (*log)(void* host_context, int32_t level, const char* plugin_name, const char* message);
} dt_host_services;

/* One plugin inside a library. A library may hold several (for example one per hand variant). */
#define DT_PLUGIN_DESCRIPTOR_VERSION 1u
typedef struct dt_plugin_descriptor {
  uint32_t struct_size;
  uint32_t struct_version;
  dt_plugin_kind kind;
  const char* name;        /* globally unique, dotted: "dextrack.physics.mujoco" */
  const char* version;     /* the plugin's own version, semver text: "1.2.0" */
  const char* description; /* one line for `dextrack plugins` */
  uint32_t abi_version;    /* DT_ABI_VERSION the plugin was built against */
  uint64_t capabilities;   /* kind-specific bits (DT_PHYSICS_CAP_*, ...) */
  const void* vtable;      /* points to the kind's vtable, e.g. dt_physics_vtable */
} dt_plugin_descriptor;

/* What the host offers at negotiation. */
#define DT_NEGOTIATE_REQUEST_VERSION 1u
typedef struct dt_negotiate_request {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t host_abi_min; /* oldest ABI the host still speaks */
  uint32_t host_abi_max; /* newest ABI the host speaks */
  const dt_host_services* services;
} dt_negotiate_request;

/* What the plugin answers. The arrays are owned by the plugin and live as long as the library. */
#define DT_NEGOTIATE_RESPONSE_VERSION 1u
typedef struct dt_negotiate_response {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t plugin_abi; /* the ABI the plugin speaks */
  uint32_t descriptor_count;
  const dt_plugin_descriptor* const* descriptors;
  const char* error; /* set when the plugin refuses the host's range; static text */
} dt_negotiate_response;

/* The exported entry point. Returns DT_OK, or DT_ERROR_ABI with response->error set. */
typedef dt_status (*dt_negotiate_fn)(const dt_negotiate_request* request,
                                     dt_negotiate_response* response);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_ABI_H */
