/* The public headers compile as C11 with -Wall -Wextra -pedantic -Werror, and the layout of every
 * struct that crosses the ABI is pinned: a change here is an ABI change and needs a version bump. */
#include <dextrack/dt_abi.h>
#include <dextrack/dt_encoder.h>
#include <dextrack/dt_generator.h>
#include <dextrack/dt_hand.h>
#include <dextrack/dt_learner.h>
#include <dextrack/dt_perception.h>
#include <dextrack/dt_robot.h>
#include <dextrack/dt_physics.h>
#include <dextrack/dt_scene.h>

#include <stddef.h>
#include <stdio.h>

#define SIZE_PREFIXED(T)                                              \
  _Static_assert(offsetof(T, struct_size) == 0, #T ": size first");   \
  _Static_assert(offsetof(T, struct_version) == 4, #T ": version second")

SIZE_PREFIXED(dt_host_services);
SIZE_PREFIXED(dt_plugin_descriptor);
SIZE_PREFIXED(dt_negotiate_request);
SIZE_PREFIXED(dt_negotiate_response);
SIZE_PREFIXED(dt_geom);
SIZE_PREFIXED(dt_body);
SIZE_PREFIXED(dt_scene);
SIZE_PREFIXED(dt_contact);
SIZE_PREFIXED(dt_state_view);
SIZE_PREFIXED(dt_physics_vtable);
SIZE_PREFIXED(dt_joint_gains);
SIZE_PREFIXED(dt_link_point);
SIZE_PREFIXED(dt_mano_correspondence);
SIZE_PREFIXED(dt_hand_description);
SIZE_PREFIXED(dt_hand_vtable);
SIZE_PREFIXED(dt_perception_spec);
SIZE_PREFIXED(dt_pose_estimate);
SIZE_PREFIXED(dt_perception_vtable);
SIZE_PREFIXED(dt_robot_spec);
SIZE_PREFIXED(dt_robot_info);
SIZE_PREFIXED(dt_robot_vtable);
SIZE_PREFIXED(dt_render_view);
SIZE_PREFIXED(dt_generator_spec);
SIZE_PREFIXED(dt_generator_vtable);

#if defined(__x86_64__) || defined(__aarch64__)
/* LP64 layouts of ABI 1.1. */
_Static_assert(sizeof(dt_host_services) == 24, "dt_host_services layout");
_Static_assert(sizeof(dt_plugin_descriptor) == 64, "dt_plugin_descriptor layout");
_Static_assert(sizeof(dt_negotiate_request) == 24, "dt_negotiate_request layout");
_Static_assert(sizeof(dt_negotiate_response) == 32, "dt_negotiate_response layout");
_Static_assert(sizeof(dt_geom) == 128, "dt_geom layout");  /* 120 in version 1 */
_Static_assert(offsetof(dt_geom, collision_category) == 120, "dt_geom v2 appends after v1");
_Static_assert(sizeof(dt_joint) == 104, "dt_joint layout");
_Static_assert(sizeof(dt_body) == 272, "dt_body layout");
_Static_assert(sizeof(dt_scene) == 128, "dt_scene layout");
_Static_assert(sizeof(dt_contact) == 80, "dt_contact layout");
_Static_assert(sizeof(dt_state_view) == 96, "dt_state_view layout");
_Static_assert(sizeof(dt_physics_vtable) == 136, "dt_physics_vtable layout");
_Static_assert(offsetof(dt_physics_vtable, export_native) == 104, "version 1 ends with export_native");
_Static_assert(sizeof(dt_render_view) == 136, "dt_render_view layout");  /* 104 in version 1 */
_Static_assert(offsetof(dt_render_view, flags) == 104, "dt_render_view v2 appends after v1");
_Static_assert(sizeof(dt_joint_gains) == 64, "dt_joint_gains layout");
_Static_assert(sizeof(dt_hand_description) == 376, "dt_hand_description layout");
_Static_assert(sizeof(dt_hand_vtable) == 24, "dt_hand_vtable layout");
_Static_assert(sizeof(dt_option) == 16, "dt_option layout");
_Static_assert(sizeof(dt_learner_spec) == 48, "dt_learner_spec layout");
_Static_assert(sizeof(dt_collective) == 32, "dt_collective layout");
_Static_assert(sizeof(dt_learner_batch) == 88, "dt_learner_batch layout");
_Static_assert(sizeof(dt_learner_stats) == 72, "dt_learner_stats layout");
_Static_assert(sizeof(dt_learner_vtable) == 72, "dt_learner_vtable layout");
_Static_assert(sizeof(dt_encoder_spec) == 40, "dt_encoder_spec layout");
_Static_assert(sizeof(dt_encoder_vtable) == 72, "dt_encoder_vtable layout");
_Static_assert(sizeof(dt_perception_spec) == 32, "dt_perception_spec layout");
_Static_assert(sizeof(dt_pose_estimate) == 112, "dt_pose_estimate layout");
_Static_assert(sizeof(dt_perception_vtable) == 48, "dt_perception_vtable layout");
_Static_assert(sizeof(dt_robot_spec) == 48, "dt_robot_spec layout");
_Static_assert(sizeof(dt_robot_info) == 16, "dt_robot_info layout");
_Static_assert(sizeof(dt_robot_vtable) == 144, "dt_robot_vtable layout");
_Static_assert(offsetof(dt_robot_vtable, write) == 88, "version 1 ends with write");
_Static_assert(offsetof(dt_robot_vtable, stand_in_inject) == 120, "version 2 ends with stand_in_inject");
_Static_assert(sizeof(dt_generator_spec) == 40, "dt_generator_spec layout");
_Static_assert(sizeof(dt_generator_vtable) == 64, "dt_generator_vtable layout");
#endif

int main(void) {
  printf("ABI %u.%u: headers compile as C11\n", DT_VERSION_MAJOR(DT_ABI_VERSION), DT_VERSION_MINOR(DT_ABI_VERSION));
  return DT_VERSION_MAJOR(DT_ABI_VERSION) == DT_ABI_VERSION_MAJOR ? 0 : 1;
}
