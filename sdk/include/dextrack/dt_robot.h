/* Robot plugin kind: a real (or simulated) hand, optionally on an arm, behind the lifecycle of
 * ros2_control's hardware components:
 *
 *   unconfigured --configure--> inactive --activate--> active
 *        ^  <--cleanup--  inactive  <--deactivate--  active
 *   any --shutdown--> finalized;  a failed call in any state --> the host calls safe_stop
 *
 * configure opens the device and checks it (state readable from here on); activate enables the
 * actuators (commands accepted only now); deactivate disables commanding and holds; safe_stop puts
 * the hardware into its safe state (hold where it is, or torque off) after an error — it must be
 * callable in any state and after a failed call. The host owns the state machine: it never calls
 * write unless the robot is active, and it clamps every command to the joint limits and rate
 * limits before write — a plugin need not trust nor re-check them, but may refuse out-of-range
 * values with DT_ERROR_INVALID_ARGUMENT.
 *
 * Joints: the hand's finger joints in the hand plugin's DoF order, in the simulated hand's
 * radians (the plugin converts to motor units with its offsets), then, when wrist_dof is 6, the
 * floating base the controller drives (x, y, z in m, roll, pitch, yaw in rad, world frame) —
 * the arm that carries the hand.
 * Threading: one robot is used from one thread at a time.
 */
#ifndef DEXTRACK_DT_ROBOT_H
#define DEXTRACK_DT_ROBOT_H

#include "dt_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct dt_robot dt_robot; /* opaque, owned by the plugin */

/* Capability (ABI 1.4): the plugin can stand in for its own hardware in a dry run. Created with
 * DT_ROBOT_STAND_IN in dt_robot_spec.flags, it opens a simulated device that speaks the real wire
 * protocol (for Dynamixel motors, a pseudo-terminal that answers like them) instead of the port
 * in its options, and the host's simulated hand plays the motors through the stand_in_* calls. */
#define DT_ROBOT_CAP_STAND_IN (1ull << 0)
#define DT_ROBOT_STAND_IN 1u /* dt_robot_spec.flags */

/* Capability (ABI 1.5): probe, a first contact with the hardware that changes and moves nothing. */
#define DT_ROBOT_CAP_PROBE (1ull << 1)

#define DT_ROBOT_SPEC_VERSION 1u
typedef struct dt_robot_spec {
  uint32_t struct_size;
  uint32_t struct_version;
  /* The hand's hardware facts, from the hand plugin (dt_hand_description): */
  uint32_t joint_count;        /* finger joints */
  uint32_t flags;              /* DT_ROBOT_STAND_IN, only to a plugin with DT_ROBOT_CAP_STAND_IN; else 0 */
  const int32_t* motor_ids;    /* joint_count ids, DoF order; null when the hand has none */
  double motor_angle_offset_rad;
  uint32_t option_count;
  uint32_t reserved2;
  const dt_option* options;    /* refused by name when unknown */
} dt_robot_spec;

#define DT_ROBOT_INFO_VERSION 1u
typedef struct dt_robot_info {
  uint32_t struct_size;
  uint32_t struct_version;
  uint32_t joint_count; /* finger joints it drives */
  uint32_t wrist_dof;   /* 0: no arm (the wrist is fixed) | 6: it also drives the floating base */
} dt_robot_info;

#define DT_ROBOT_VTABLE_VERSION 3u /* 2: the stand-in (ABI 1.4); 3: probe, report (ABI 1.5) */
typedef struct dt_robot_vtable {
  uint32_t struct_size;
  uint32_t struct_version;
  /* REQUIRED. Message of the last failed call on this thread; never null. */
  const char* (*last_error)(void);
  /* REQUIRED. Checks the spec and options; touches no hardware. */
  dt_status (*create)(const dt_robot_spec* spec, dt_robot** out);
  /* REQUIRED. Releases the device (after safe_stop when it was active). */
  void (*destroy)(dt_robot* robot);
  /* REQUIRED. */
  dt_status (*info)(dt_robot* robot, dt_robot_info* out);
  /* REQUIRED. The lifecycle transitions (see above). */
  dt_status (*configure)(dt_robot* robot);
  dt_status (*activate)(dt_robot* robot);
  dt_status (*deactivate)(dt_robot* robot);
  dt_status (*cleanup)(dt_robot* robot);
  /* REQUIRED. Best effort, any state; a plugin that cannot reach its device returns an error. */
  dt_status (*safe_stop)(dt_robot* robot);
  /* REQUIRED. Present positions: joint_count + wrist_dof values. Inactive or active. */
  dt_status (*read)(dt_robot* robot, double* positions, uint32_t count);
  /* REQUIRED. Position targets: joint_count + wrist_dof values. Active only. */
  dt_status (*write)(dt_robot* robot, const double* targets, uint32_t count);
  /* OPTIONAL (DT_ROBOT_CAP_STAND_IN), vtable version 2; callable only on a robot created with
   * DT_ROBOT_STAND_IN. follow = 1 (the default): ideal actuators, at their goal at once; 0: the
   * host reports the present positions with stand_in_set_present. */
  dt_status (*stand_in_follow)(dt_robot* robot, int32_t follow);
  /* Where the simulated joints are (joint_count + wrist_dof values): what the device reports
   * next, at its own resolution (whole motor ticks). */
  dt_status (*stand_in_set_present)(dt_robot* robot, const double* positions, uint32_t count);
  /* The goals last sent to the simulated device over its wire: what the actuators were given, at
   * their resolution (joint_count + wrist_dof values). An error before any was sent. */
  dt_status (*stand_in_goals)(dt_robot* robot, double* goals, uint32_t count);
  /* A fault drill: "none", "silent" (the device stops answering), "corrupt" (answers fail their
   * checksum) or "vanish" (the device disappears); a plugin may take drills of its own. */
  dt_status (*stand_in_inject)(dt_robot* robot, const char* fault);
  /* OPTIONAL (DT_ROBOT_CAP_PROBE), vtable version 3. Unconfigured only, and leaves it so: opens the
   * device, checks that every actuator answers and reads how each is set up, writing nothing and
   * moving nothing; what it found is in report(). An error when one does not answer. */
  dt_status (*probe)(dt_robot* robot);
  /* OPTIONAL, vtable version 3. What the last configure, activate or probe checked, set and
   * measured (the adapter, each motor's settings, the bus's round trip), as lines of text for the
   * user; never null, "" when there is nothing to say. Valid until the next call on this robot. */
  const char* (*report)(dt_robot* robot);
} dt_robot_vtable;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEXTRACK_DT_ROBOT_H */
