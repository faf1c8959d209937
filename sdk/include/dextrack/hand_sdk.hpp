// Header-only helpers for hand plugin authors: the small structs of dt_hand.h, filled in one call.
#ifndef DEXTRACK_HAND_SDK_HPP
#define DEXTRACK_HAND_SDK_HPP

#include "dt_hand.h"
#include "sdk.hpp"

namespace dt::sdk {

inline dt_joint_gains joint_gains(double kp, double kd, double effort_limit, double velocity_limit,
                                  double damping = 0.0, double armature = 0.0, double frictionloss = 0.0) {
  dt_joint_gains g = init_struct<dt_joint_gains>(DT_JOINT_GAINS_VERSION);
  g.kp = kp;
  g.kd = kd;
  g.effort_limit = effort_limit;
  g.velocity_limit = velocity_limit;
  g.damping = damping;
  g.armature = armature;
  g.frictionloss = frictionloss;
  return g;
}

inline dt_link_point link_point(const char* name, const char* link, double x = 0, double y = 0, double z = 0) {
  dt_link_point p = init_struct<dt_link_point>(DT_LINK_POINT_VERSION);
  p.name = name;
  p.link = link;
  p.offset[0] = x;
  p.offset[1] = y;
  p.offset[2] = z;
  return p;
}

inline dt_mano_correspondence mano_point(int32_t keypoint, const char* link, double x = 0, double y = 0, double z = 0,
                                         double weight = 1.0) {
  dt_mano_correspondence c = init_struct<dt_mano_correspondence>(DT_MANO_CORRESPONDENCE_VERSION);
  c.mano_keypoint = keypoint;
  c.link = link;
  c.offset[0] = x;
  c.offset[1] = y;
  c.offset[2] = z;
  c.weight = weight;
  return c;
}

}  // namespace dt::sdk

#endif  // DEXTRACK_HAND_SDK_HPP
