/* Physics plugin kind: compiles a dt_scene into a model and makes independent worlds from it.
 *
 * Threading: worlds of one model must be safe to step concurrently from different threads (one
 * thread per world at a time). model_create/model_destroy are called from one thread.
 * last_error returns the message of the last failed call made on the calling thread.
 */
#ifndef DEXTRACK_DT_PHYSICS_H
#define DEXTRACK_DT_PHYSICS_H

#include "dt_abi.h"
#include "dt_scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Capability bits (dt_plugin_descriptor.capabilities). */
#define DT_PHYSICS_CAP_CONTACTS (1ull << 0)          /* read_state fills contacts */
#define DT_PHYSICS_CAP_SAVE_RESTORE (1ull << 1)      /* state_size/save_state/restore_state */
#define DT_PHYSICS_CAP_CONVEX_MESH (1ull << 2)       /* DT_GEOM_CONVEX_MESH geoms */
#define DT_PHYSICS_CAP_CONCURRENT_WORLDS (1ull << 3) /* worlds step safely in parallel */
#define DT_PHYSICS_CAP_EXPORT_NATIVE (1ull << 4)     /* export_native writes the engine's file */
#define DT_PHYSICS_CAP_BITWISE_RESTORE (1ull << 5)   /* restore + step reproduces bit for bit */
#define DT_PHYSICS_CAP_RENDER (1ull << 6)            /* renderer_*: offscreen pictures (ABI 1.4) */

typedef struct dt_physics_model dt_physics_model; /* opaque, owned by the plugin */
typedef struct dt_physics_world dt_physics_world; /* opaque, owned by the plugin */
typedef struct dt_physics_renderer dt_physics_renderer; /* opaque, owned by the plugin */

/* A hand-object contact: one element of dt_state_view.contacts. */
#define DT_CONTACT_VERSION 1u
typedef struct dt_contact {
  uint32_t struct_size;
  uint32_t struct_version;
  int32_t hand_body;   /* scene body index of the hand link */
  int32_t other_body;  /* scene body index of the object */
  double position[3];  /* world frame */
  double normal[3];    /* unit, world frame, pointing from the hand link to the object */
  double distance;     /* signed; negative = penetration depth */
  double normal_force; /* N, >= 0 */
} dt_contact;

/* Caller-owned buffers for read_state. A null pointer means "not wanted". */
#define DT_STATE_VIEW_VERSION 1u
typedef struct dt_state_view {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t hand_dof_count; /* must equal the scene's, when hand_qpos or hand_qvel is given */
  double* hand_qpos;       /* hand_dof_count, in the hand DoF order */
  double* hand_qvel;       /* hand_dof_count */
  double* object_pose;     /* 7: x, y, z, qw, qx, qy, qz (world) */
  double* object_velocity; /* 6: linear then angular velocity, world frame */
  uint32_t body_pose_count;/* must equal the scene's body count, when body_poses is given */
  double* body_poses;      /* body_pose_count x 7: world pose of each body frame */
  uint32_t contact_capacity;
  uint32_t contact_stride; /* sizeof(dt_contact) as the caller knows it */
  dt_contact* contacts;    /* up to contact_capacity hand-object contacts */
  uint32_t contact_count;  /* out: hand-object contacts found (may exceed contact_capacity) */
  double time_s;           /* out: simulated time */
} dt_state_view;

/* What one picture shows: configurations (not a world's state), so recorded rollouts and
 * references of any engine can be drawn. Bodies are coloured by role: the hand blue, the object
 * orange, everything else sand; the ghost (optional) is drawn translucent green over it. */
#define DT_RENDER_VIEW_VERSION 2u /* 2: markers, segments, flags (ABI 1.6) */
typedef struct dt_render_view {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t hand_dof_count;         /* must equal the scene's */
  uint32_t reserved;
  const double* hand_qpos;         /* hand_dof_count */
  const double* object_pose;       /* 7: x, y, z, qw, qx, qy, qz */
  const double* ghost_hand_qpos;   /* null: no ghost */
  const double* ghost_object_pose; /* 7; with ghost_hand_qpos */
  double lookat[3];                /* the camera orbits this point (world frame, m) */
  double distance;                 /* m */
  double azimuth_deg;
  double elevation_deg;
  const char* label;               /* drawn top-left; null or "" for none */
  /* struct_version 2 (ABI 1.6); a plugin reading a version-1 view sees them zero. */
  uint32_t flags;                  /* DT_RENDER_HIDE_HAND: draw no hand (markers stand for it) */
  uint32_t marker_count;
  const double* markers;           /* marker_count x 3 (world, m): small spheres, e.g. human keypoints */
  uint32_t segment_count;
  const uint32_t* segments;        /* segment_count x 2 marker indices: lines between them (bones) */
} dt_render_view;
#define DT_RENDER_HIDE_HAND 1u

#define DT_PHYSICS_VTABLE_VERSION 2u /* 2: the renderer (ABI 1.4) */
typedef struct dt_physics_vtable {
  uint32_t struct_size;
  uint32_t struct_version;
  /* REQUIRED. Message of the last failed call on this thread; never null. */
  const char* (*last_error)(void);
  /* REQUIRED. Compile the scene. The scene is only read during the call. */
  dt_status (*model_create)(const dt_scene* scene, dt_physics_model** out);
  /* REQUIRED. Called after every world of the model has been destroyed. */
  void (*model_destroy)(dt_physics_model* model);
  /* REQUIRED. A new world at the scene's initial state. */
  dt_status (*world_create)(dt_physics_model* model, dt_physics_world** out);
  /* REQUIRED. */
  void (*world_destroy)(dt_physics_world* world);
  /* REQUIRED. Zero velocities and time; set hand joints (hand_dof_count) and the object pose (7,
   * may be null to keep the scene's). PD targets are set to the new hand configuration. */
  dt_status (*world_reset)(dt_physics_world* world, const double* hand_qpos, uint32_t hand_dof_count,
                           const double* object_pose);
  /* REQUIRED. PD position targets for the hand DoF; they hold until set again. */
  dt_status (*set_targets)(dt_physics_world* world, const double* targets, uint32_t hand_dof_count);
  /* REQUIRED. Advance by substeps physics steps. Fails with DT_ERROR_NUMERIC on divergence. */
  dt_status (*step)(dt_physics_world* world, uint32_t substeps);
  /* REQUIRED. Fill the buffers the view points to. */
  dt_status (*read_state)(dt_physics_world* world, dt_state_view* view);
  /* OPTIONAL (DT_PHYSICS_CAP_SAVE_RESTORE): the number of doubles a saved state takes. */
  dt_status (*state_size)(const dt_physics_model* model, uint32_t* out);
  /* OPTIONAL (DT_PHYSICS_CAP_SAVE_RESTORE): the complete engine state, warm starts included. */
  dt_status (*save_state)(dt_physics_world* world, double* buffer, uint32_t size);
  dt_status (*restore_state)(dt_physics_world* world, const double* buffer, uint32_t size);
  /* OPTIONAL (DT_PHYSICS_CAP_EXPORT_NATIVE): write the engine's own model file (for inspection). */
  dt_status (*export_native)(const dt_physics_model* model, const char* path);
  /* OPTIONAL (DT_PHYSICS_CAP_RENDER), vtable version 2. An offscreen renderer of the model's
   * scene, width x height pixels; the model outlives it. One thread uses a renderer at a time. */
  dt_status (*renderer_create)(dt_physics_model* model, uint32_t width, uint32_t height, dt_physics_renderer** out);
  void (*renderer_destroy)(dt_physics_renderer* renderer);
  /* One picture into rgb: width x height x 3 bytes, rows from the top. */
  dt_status (*renderer_draw)(dt_physics_renderer* renderer, const dt_render_view* view, uint8_t* rgb, uint64_t size);
} dt_physics_vtable;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_PHYSICS_H */
