/* Hand plugin kind: describes a robot hand. The host adds the 6 floating-base wrist joints
 * (x, y, z translations, then x, y, z rotations, DexTrack's layout) in front of the palm link;
 * the hand's DoF order is those 6 followed by finger_joints.
 */
#ifndef DEXTRACK_DT_HAND_H
#define DEXTRACK_DT_HAND_H

#include "dt_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

/* PD gains and passive properties of one joint (see dt_joint for their meaning). */
#define DT_JOINT_GAINS_VERSION 1u
typedef struct dt_joint_gains {
  uint32_t struct_size;
  uint32_t struct_version;
  double kp;
  double kd;
  double effort_limit;
  double velocity_limit;
  double damping;
  double armature;
  double frictionloss;
} dt_joint_gains;

/* A point fixed to a link: a fingertip, a keypoint. */
#define DT_LINK_POINT_VERSION 1u
typedef struct dt_link_point {
  uint32_t struct_size;
  uint32_t struct_version;
  const char* name; /* "thumb", "index", ... */
  const char* link; /* URDF link name */
  double offset[3]; /* in the link frame, m */
} dt_link_point;

/* A robot point that corresponds to one of the 21 MANO keypoints (manopth/MediaPipe order:
 * 0 wrist, 1-4 thumb, 5-8 index, 9-12 middle, 13-16 ring, 17-20 pinky). */
#define DT_MANO_CORRESPONDENCE_VERSION 1u
typedef struct dt_mano_correspondence {
  uint32_t struct_size;
  uint32_t struct_version;
  int32_t mano_keypoint;
  const char* link;
  double offset[3];
  double weight;
} dt_mano_correspondence;

#define DT_HAND_DESCRIPTION_VERSION 2u
typedef struct dt_hand_description {
  uint32_t struct_size;
  uint32_t struct_version;
  const char* urdf_xml;      /* the hand without floating base; its root link is the palm */
  const char* palm_link;     /* the link the wrist joints move */
  uint32_t finger_dof_count;
  const char* const* finger_joints;    /* URDF joint names, in DoF order */
  const dt_joint_gains* finger_gains;  /* finger_dof_count entries, same order */
  dt_joint_gains wrist_translation_gains;
  dt_joint_gains wrist_rotation_gains;
  double wrist_translation_range[2];   /* m, each axis */
  double wrist_rotation_range[2];      /* rad, each axis */
  dt_link_point palm_center;           /* the palm point the reward's hand distance uses */
  uint32_t fingertip_count;
  const dt_link_point* fingertips;     /* the fingertip points, thumb first */
  uint32_t mano_count;
  const dt_mano_correspondence* mano;
  uint32_t contact_exclude_count;
  const char* const* contact_excludes; /* pairs of link names that never collide, 2 x count */
  /* --- version 2 (ABI 1.1) --- */
  double palm_normal[3];  /* palm frame: unit vector out of the palm's inner (palmar) face */
  double finger_axis[3];  /* palm frame: unit vector along which the straight fingers point */
  uint32_t motor_count;   /* the real hand's motors, one per finger joint in DoF order; 0 = none */
  const int32_t* motor_ids;
  double motor_angle_offset_rad; /* motor angle = simulated joint angle + this offset */
} dt_hand_description;

#define DT_HAND_VTABLE_VERSION 1u
typedef struct dt_hand_vtable {
  uint32_t struct_size;
  uint32_t struct_version;
  /* REQUIRED. Message of the last failed call on this thread; never null. */
  const char* (*last_error)(void);
  /* REQUIRED. The description; owned by the plugin, valid while the library is loaded. */
  dt_status (*describe)(const dt_hand_description** out);
} dt_hand_vtable;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_HAND_H */
