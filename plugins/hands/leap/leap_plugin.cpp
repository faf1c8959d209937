// The LEAP right hand: our URDF (embedded at build time) plus DoF order, DexTrack's LEAP gains,
// fingertips, the palm point, the MANO correspondences and the hardware facts a real-robot plugin
// needs (Dynamixel ids, the sim-to-motor angle offset).
#include <dextrack/hand_sdk.hpp>

#include "kLeapUrdf.hpp"  // generated from leap_right.urdf

namespace {

// DoF order = the LEAP API / Dynamixel motor index: per finger 0 abduction, 1 MCP flexion, 2 PIP,
// 3 DIP (index 0-3, middle 4-7, ring 8-11), thumb 12-15.
const char* const kFingerJoints[16] = {"0", "1", "2", "3", "4", "5", "6", "7",
                                       "8", "9", "10", "11", "12", "13", "14", "15"};
const int32_t kMotorIds[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};

// DexTrack's LEAP PD: kp 100, kd 4, 0.95 N m; 8.48 rad/s (dex-urdf). The armature stands for the
// Dynamixels' geared rotors and keeps a stiffness of 100 stable on ~1e-5 kg m^2 links at 1/120 s.
constexpr double kKp = 100.0, kKd = 4.0, kEffort = 0.95, kVelocity = 8.48, kArmature = 0.01;
constexpr double kWristRotationArmature = 0.01;  // see the Allegro plugin: gimbal lock
constexpr double kPi = 3.14159265358979323846;

struct LeapDescription {
  dt_joint_gains finger_gains[16];
  dt_link_point fingertips[4];
  dt_mano_correspondence mano_points[9];
  const char* excludes[8] = {"palm_lower", "mcp_joint", "palm_lower", "mcp_joint_2",
                             "palm_lower", "mcp_joint_3", "palm_lower", "thumb_temp_base"};
  dt_hand_description d{};

  LeapDescription() {
    for (auto& g : finger_gains) g = dt::sdk::joint_gains(kKp, kKd, kEffort, kVelocity, 0.0, kArmature);
    // The tip-head frames at the end of each distal link (dex-urdf), thumb first.
    fingertips[0] = dt::sdk::link_point("thumb", "thumb_tip_head", 0, 0, 0);
    fingertips[1] = dt::sdk::link_point("index", "index_tip_head", 0, 0, 0);
    fingertips[2] = dt::sdk::link_point("middle", "middle_tip_head", 0, 0, 0);
    fingertips[3] = dt::sdk::link_point("ring", "ring_tip_head", 0, 0, 0);
    // dex-retargeting's LEAP pairs (manopth/MediaPipe order) plus the wrist (dex-urdf's base).
    mano_points[0] = dt::sdk::mano_point(0, "palm_lower", -0.098, -0.038, 0.0);
    mano_points[1] = dt::sdk::mano_point(2, "thumb_dip");
    mano_points[2] = dt::sdk::mano_point(4, "thumb_tip_head");
    mano_points[3] = dt::sdk::mano_point(6, "dip");
    mano_points[4] = dt::sdk::mano_point(8, "index_tip_head");
    mano_points[5] = dt::sdk::mano_point(10, "dip_2");
    mano_points[6] = dt::sdk::mano_point(12, "middle_tip_head");
    mano_points[7] = dt::sdk::mano_point(14, "dip_3");
    mano_points[8] = dt::sdk::mano_point(16, "ring_tip_head");

    d.struct_size = sizeof(d);
    d.struct_version = DT_HAND_DESCRIPTION_VERSION;
    d.urdf_xml = kLeapUrdf;
    d.palm_link = "palm_lower";
    d.finger_dof_count = 16;
    d.finger_joints = kFingerJoints;
    d.finger_gains = finger_gains;
    // Wrist: as for Allegro (DexTrack's effort limits and damping, our stiffnesses).
    d.wrist_translation_gains = dt::sdk::joint_gains(2000.0, 10.0, 100.0, 7.0);
    d.wrist_rotation_gains = dt::sdk::joint_gains(100.0, 1.0, 1000.0, 7.0, 0.0, kWristRotationArmature);
    d.wrist_translation_range[0] = -1.0;
    d.wrist_translation_range[1] = 1.0;
    d.wrist_rotation_range[0] = -2 * kPi;  // two turns: a continuous wrist trajectory never wraps
    d.wrist_rotation_range[1] = 2 * kPi;
    // The centre of the palm's inner face (mesh bounding box: x -0.1..0.003, y -0.099..0.026, z -0.035).
    d.palm_center = dt::sdk::link_point("palm", "palm_lower", -0.0485, -0.0365, -0.0347);
    d.fingertip_count = 4;
    d.fingertips = fingertips;
    d.mano_count = 9;
    d.mano = mano_points;
    d.contact_exclude_count = 4;
    d.contact_excludes = excludes;
    // Palm frame: -z is the palmar side; the fingers point along +x.
    d.palm_normal[2] = -1.0;
    d.finger_axis[0] = 1.0;
    d.motor_count = 16;
    d.motor_ids = kMotorIds;
    d.motor_angle_offset_rad = 3.14159;  // LEAP_Hand_API: motor = sim + pi (sim 0 = flat hand)
  }
};

void describe(const dt_hand_description** out) {
  static const LeapDescription description;
  *dt::sdk::require_ptr(out, "out") = &description.d;
}

const dt_hand_vtable kVtable = [] {
  auto v = dt::sdk::init_struct<dt_hand_vtable>(DT_HAND_VTABLE_VERSION);
  v.last_error = dt::sdk::last_error;
  v.describe = dt::sdk::guarded<&describe>;
  return v;
}();

const dt_plugin_descriptor kDescriptor =
    dt::sdk::descriptor(DT_KIND_HAND, "dextrack.hand.leap", "1.0.0",
                        "LEAP right hand (16 finger DoF + 6 wrist DoF), box collision, Dynamixel ids", 0, &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)
