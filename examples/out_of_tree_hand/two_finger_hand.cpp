// A complete hand plugin outside the dextrack tree: a two-finger gripper. Everything it needs
// comes from the installed SDK: the C ABI headers and the C++ helper.
#include <dextrack/hand_sdk.hpp>

namespace {

const char* kUrdf = R"(<robot name="two_finger">
  <link name="palm">
    <inertial><mass value="0.3"/><inertia ixx="2e-4" iyy="2e-4" izz="2e-4" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.06 0.02 0.04"/></geometry></collision>
  </link>
  <link name="left">
    <inertial><mass value="0.03"/><inertia ixx="4e-6" iyy="4e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="capsule"><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.008" length="0.04"/></geometry></collision>
  </link>
  <link name="right">
    <inertial><mass value="0.03"/><inertia ixx="4e-6" iyy="4e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="capsule"><origin xyz="0 0 0.03"/><geometry><cylinder radius="0.008" length="0.04"/></geometry></collision>
  </link>
  <joint name="left_slide" type="prismatic"><parent link="palm"/><child link="left"/>
    <origin xyz="-0.03 0 0.02"/><axis xyz="1 0 0"/><limit lower="0" upper="0.025" effort="20" velocity="0.2"/></joint>
  <joint name="right_slide" type="prismatic"><parent link="palm"/><child link="right"/>
    <origin xyz="0.03 0 0.02"/><axis xyz="-1 0 0"/><limit lower="0" upper="0.025" effort="20" velocity="0.2"/></joint>
</robot>)";

dt_status describe(const dt_hand_description** out) {
  return dt::sdk::guard([&] {
    static const char* joints[] = {"left_slide", "right_slide"};
    static const dt_joint_gains finger_gains[] = {dt::sdk::joint_gains(500, 20, 20, 0.2, 0, 0.01),
                                                  dt::sdk::joint_gains(500, 20, 20, 0.2, 0, 0.01)};
    static const dt_link_point tips[] = {dt::sdk::link_point("left", "left", 0, 0, 0.05),
                                         dt::sdk::link_point("right", "right", 0, 0, 0.05)};
    static const dt_hand_description d = [] {
      dt_hand_description h = dt::sdk::init_struct<dt_hand_description>(DT_HAND_DESCRIPTION_VERSION);
      h.urdf_xml = kUrdf;
      h.palm_link = "palm";
      h.finger_dof_count = 2;
      h.finger_joints = joints;
      h.finger_gains = finger_gains;
      h.wrist_translation_gains = dt::sdk::joint_gains(2000, 50, 100, 1);
      h.wrist_rotation_gains = dt::sdk::joint_gains(100, 2, 100, 7, 0, 0.01);
      h.wrist_translation_range[0] = -1;
      h.wrist_translation_range[1] = 1;
      h.wrist_rotation_range[0] = -3.14;
      h.wrist_rotation_range[1] = 3.14;
      h.palm_center = dt::sdk::link_point("palm", "palm");
      h.fingertip_count = 2;
      h.fingertips = tips;
      return h;
    }();
    *dt::sdk::require_ptr(out, "out") = &d;
  });
}

const dt_hand_vtable kVtable = {sizeof(dt_hand_vtable), DT_HAND_VTABLE_VERSION, dt::sdk::last_error, describe};
const dt_plugin_descriptor kDescriptor = dt::sdk::descriptor(
    DT_KIND_HAND, "example.hand.two_finger", "0.1.0", "example: a parallel two-finger gripper", 0, &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)
