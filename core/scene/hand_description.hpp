// A hand as the scene sees it: what the hand plugin described, copied into C++ values (the
// plugin's pointers are not kept). A value of the scene; hand.hpp asks the plugin for it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace dt {

struct JointGains {
  double kp = 0, kd = 0, effort_limit = 0, velocity_limit = 0, damping = 0, armature = 0, frictionloss = 0;
};

struct LinkPoint {
  std::string name;
  std::string link;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

struct ManoPoint {
  int keypoint = 0;
  std::string link;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  double weight = 1.0;
};

struct HandDescription {
  std::string plugin_name;
  std::string urdf_xml;
  std::string palm_link;
  std::vector<std::string> finger_joints;
  std::vector<JointGains> finger_gains;
  JointGains wrist_translation, wrist_rotation;
  double wrist_translation_range[2] = {-1, 1};
  double wrist_rotation_range[2] = {-3.14, 3.14};
  LinkPoint palm_center;
  std::vector<LinkPoint> fingertips;
  std::vector<ManoPoint> mano;
  std::vector<std::pair<std::string, std::string>> contact_excludes;
  Eigen::Vector3d palm_normal = Eigen::Vector3d::Zero();  // palm frame; zero if the plugin predates ABI 1.1
  Eigen::Vector3d finger_axis = Eigen::Vector3d::Zero();
  std::vector<int> motor_ids;  // real hardware, finger joints in DoF order; empty = none
  double motor_angle_offset_rad = 0.0;

  std::size_t dof_count() const { return 6 + finger_joints.size(); }
};

}  // namespace dt
