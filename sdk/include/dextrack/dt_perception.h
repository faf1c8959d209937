/* Perception plugin kind: a source of object pose estimates (an external estimator such as
 * FoundationPose publishing over the network, or a simulated source for rehearsals). The host
 * polls it once per control cycle, keeps the newest valid estimate, computes velocities by finite
 * differences and decides what to do when estimates stop coming (deploy.hold_after_s).
 *
 * Time is the host's control clock, in seconds (monotonic; virtual in a dry run).
 * Poses are world frame: position (m) then quaternion w, x, y, z.
 * Threading: one source is used from one thread at a time.
 */
#ifndef DEXTRACK_DT_PERCEPTION_H
#define DEXTRACK_DT_PERCEPTION_H

#include "dt_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dt_perception dt_perception; /* opaque, owned by the plugin */

/* Capability: the source wants the true object pose each cycle (feed_truth): a simulated source. */
#define DT_PERCEPTION_CAP_NEEDS_TRUTH (1ull << 0)

#define DT_PERCEPTION_SPEC_VERSION 1u
typedef struct dt_perception_spec {
  uint32_t struct_size;
  uint32_t struct_version;
  uint64_t seed; /* for sources that draw noise */
  uint32_t option_count;
  uint32_t reserved;
  const dt_option* options; /* refused by name when unknown */
} dt_perception_spec;

#define DT_POSE_ESTIMATE_VERSION 1u
typedef struct dt_pose_estimate {
  uint32_t struct_size;
  uint32_t struct_version;
  int32_t valid;       /* 0: no estimate this poll (nothing arrived, dropped, or the estimator lost it) */
  uint32_t reserved;
  uint64_t sequence;   /* increases with every new estimate; the host ignores repeats */
  double stamp_s;      /* when the image it came from was taken, host clock */
  double pose[7];      /* position, quaternion w x y z */
  double confidence;   /* in [0, 1]; the estimator's own score (1 when it has none) */
  double position_std; /* m, 1-sigma, isotropic; 0 = unknown */
  double rotation_std; /* rad, 1-sigma; 0 = unknown */
} dt_pose_estimate;

#define DT_PERCEPTION_VTABLE_VERSION 1u
typedef struct dt_perception_vtable {
  uint32_t struct_size;
  uint32_t struct_version;
  /* REQUIRED. Message of the last failed call on this thread; never null. */
  const char* (*last_error)(void);
  /* REQUIRED. */
  dt_status (*create)(const dt_perception_spec* spec, dt_perception** out);
  /* REQUIRED. */
  void (*destroy)(dt_perception* source);
  /* REQUIRED. The newest estimate available at host time now_s (valid = 0 when there is none
   * newer than the last one returned). A failure (a closed socket) is an error, not valid = 0. */
  dt_status (*poll)(dt_perception* source, double now_s, dt_pose_estimate* out);
  /* OPTIONAL (required with DT_PERCEPTION_CAP_NEEDS_TRUTH). The true pose at host time now_s. */
  dt_status (*feed_truth)(dt_perception* source, double now_s, const double* pose7);
} dt_perception_vtable;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_PERCEPTION_H */
