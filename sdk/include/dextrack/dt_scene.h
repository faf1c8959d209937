/* The engine-neutral scene description the host builds once and every physics plugin compiles.
 *
 * A scene is a forest of rigid bodies. Each body hangs from its parent (or the world) by exactly
 * one joint; the hand's 22 DoF are the joints listed in hand_dof_bodies (3 wrist translations,
 * 3 wrist rotations, then the finger joints in the hand plugin's order). Units are SI; quaternions
 * are w, x, y, z. Arrays of structs are walked with their stride (body_stride, geom_stride), so a
 * plugin built against an older header still steps correctly over a newer host's elements.
 */
#ifndef DEXTRACK_DT_SCENE_H
#define DEXTRACK_DT_SCENE_H

#include "dt_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DT_GEOM_SPHERE 1      /* size[0] = radius */
#define DT_GEOM_BOX 2         /* size = half extents x, y, z */
#define DT_GEOM_CAPSULE 3     /* size[0] = radius, size[1] = half-length of the cylinder part (z) */
#define DT_GEOM_CYLINDER 4    /* size[0] = radius, size[1] = half-length (z) */
#define DT_GEOM_CONVEX_MESH 5 /* mesh_vertices: the hull's points in the geom frame */
#define DT_GEOM_PLANE 6       /* infinite plane through pos with normal +z of quat; size unused */

/* Which other groups a geom collides with is fixed: hand-object, hand-table, object-table, and
 * hand-hand only when dt_scene.hand_self_collision is set (minus contact_excludes). The host
 * writes it into each geom as a category and mask (version 2); physics_sdk.hpp's
 * collision_filter() reads them, or works them out for an older host. */
#define DT_COLLISION_HAND 1
#define DT_COLLISION_OBJECT 2
#define DT_COLLISION_TABLE 3

#define DT_GEOM_VERSION 2u /* 2: collision_category, collision_mask (ABI 1.8) */
typedef struct dt_geom {
  uint32_t struct_size;
  uint32_t struct_version;
  int32_t type;
  int32_t collision_group;
  double size[3];
  double pos[3];  /* in the body frame */
  double quat[4]; /* in the body frame */
  const double* mesh_vertices; /* CONVEX_MESH only: mesh_vertex_count x 3, row-major */
  uint32_t mesh_vertex_count;
  double friction; /* sliding friction coefficient */
  /* Version 2. Two geoms may touch when each one's category has a bit in the other's mask
   * (contact_excludes aside); symmetric, so an engine testing either way agrees. */
  uint32_t collision_category;
  uint32_t collision_mask;
} dt_geom;

#define DT_JOINT_FIXED 0
#define DT_JOINT_REVOLUTE 1
#define DT_JOINT_PRISMATIC 2
#define DT_JOINT_FREE 3 /* 6-DoF: position + orientation, unactuated (the object) */

/* A joint between a body and its parent, located at the body frame's origin. PD control is
 * torque = clamp(kp * (target - q) - kd * qdot, -effort_limit, effort_limit); damping and
 * armature are passive (not clamped). A joint with kp == 0 and kd == 0 is unactuated. */
typedef struct dt_joint {
  int32_t type;
  int32_t dof_index;    /* position in the hand DoF order, or -1 */
  double axis[3];       /* unit axis in the body frame (REVOLUTE, PRISMATIC) */
  double range[2];      /* lower, upper (rad or m) */
  double kp;            /* N m/rad or N/m */
  double kd;            /* N m s/rad or N s/m */
  double effort_limit;  /* N m or N */
  double velocity_limit;/* rad/s or m/s; informational for engines without a velocity cap */
  double damping;       /* passive viscous damping */
  double armature;      /* reflected rotor inertia added to the joint, kg m^2 or kg */
  double frictionloss;  /* dry joint friction, N m or N */
} dt_joint;

#define DT_BODY_HAND 1
#define DT_BODY_OBJECT 2
#define DT_BODY_STATIC 3 /* welded to the world: the table */

#define DT_BODY_VERSION 1u
typedef struct dt_body {
  uint32_t struct_size;
  uint32_t struct_version;
  const char* name;
  int32_t parent; /* index of the parent body; -1 = the world. Parents come before children. */
  int32_t role;   /* DT_BODY_* */
  double pos[3];  /* body frame in the parent frame at q = 0 */
  double quat[4];
  dt_joint joint;
  double mass;        /* kg; 0 only for STATIC bodies */
  double com[3];      /* in the body frame */
  double inertia[6];  /* about com, body axes: ixx, iyy, izz, ixy, ixz, iyz */
  uint32_t geom_begin;/* this body's geoms are geoms[geom_begin .. geom_begin + geom_count) */
  uint32_t geom_count;
} dt_body;

#define DT_SCENE_VERSION 1u
typedef struct dt_scene {
  uint32_t struct_size;
  uint32_t struct_version;
  double timestep_s;   /* one physics step */
  uint32_t substeps;   /* physics steps per control step (informational: step() takes a count) */
  double gravity[3];
  int32_t hand_gravity;       /* 0: hand bodies are gravity compensated (DexTrack's setting) */
  int32_t hand_self_collision;/* 0: hand geoms never collide with each other */
  uint32_t body_count;
  uint32_t body_stride;       /* sizeof(dt_body) as the host built it */
  const dt_body* bodies;
  uint32_t geom_count;
  uint32_t geom_stride;
  const dt_geom* geoms;
  uint32_t hand_dof_count;
  const int32_t* hand_dof_bodies; /* body index whose joint is hand DoF i */
  const double* hand_initial_qpos;/* hand_dof_count: the configuration a new world starts in */
  int32_t object_body;            /* index of the object's body, or -1 */
  uint32_t contact_exclude_count;
  const int32_t* contact_excludes;/* pairs of body indices, 2 x count */
} dt_scene;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_SCENE_H */
