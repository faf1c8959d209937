// The Allegro right hand: our URDF (embedded at build time) plus what the URDF cannot say —
// DoF order, DexTrack's PD gains, fingertips, the palm point and the MANO correspondences.
#include <dextrack/hand_sdk.hpp>

#include "kAllegroUrdf.hpp"  // generated from allegro_right.urdf

namespace {

const char* const kFingerJoints[16] = {"ffj0", "ffj1", "ffj2", "ffj3", "mfj0", "mfj1", "mfj2", "mfj3",
                                       "rfj0", "rfj1", "rfj2", "rfj3", "thj0", "thj1", "thj2", "thj3"};

// DexTrack's finger PD: kp 20 N m/rad, kd 1 N m s/rad, 0.7 N m, 10 rad/s. The armature stands for
// the geared motors' reflected inertia; without it the 1e-6 kg m^2 finger links make an explicit
// stiffness of 20 unstable at the 1/120 s physics step.
constexpr double kFingerKp = 20.0, kFingerKd = 1.0, kFingerEffort = 0.7, kFingerVelocity = 10.0;
constexpr double kFingerArmature = 0.002;
// The wrist rotations are an Euler chain: where two axes align (gimbal lock) the massless dummy
// links leave a mode with almost no inertia, which an explicit stiffness drives unstable. An
// armature gives every rotation joint inertia of its own.
constexpr double kWristRotationArmature = 0.01;
constexpr double kPi = 3.14159265358979323846;

// Distances along each distal link's z axis (facts file: tip sphere centre, tip end).
constexpr double kTipCentre = 0.0267, kThumbTipCentre = 0.0423;
constexpr double kTipEnd = 0.0387, kThumbTipEnd = 0.0543;

struct AllegroDescription {
  dt_joint_gains finger_gains[16];
  dt_link_point fingertips[4];
  dt_mano_correspondence mano_points[9];
  const char* excludes[10] = {"palm", "ff_base", "palm", "mf_base", "palm", "rf_base",
                              "palm", "th_base", "palm", "th_proximal"};
  dt_hand_description d{};

  AllegroDescription() {
    for (auto& g : finger_gains)
      g = dt::sdk::joint_gains(kFingerKp, kFingerKd, kFingerEffort, kFingerVelocity, 0.0, kFingerArmature);
    fingertips[0] = dt::sdk::link_point("thumb", "th_tip", 0, 0, kThumbTipCentre);
    fingertips[1] = dt::sdk::link_point("index", "ff_tip", 0, 0, kTipCentre);
    fingertips[2] = dt::sdk::link_point("middle", "mf_tip", 0, 0, kTipCentre);
    fingertips[3] = dt::sdk::link_point("ring", "rf_tip", 0, 0, kTipCentre);
    // manopth/MediaPipe keypoint order; the pairs of dex-retargeting's Allegro config plus the wrist.
    mano_points[0] = dt::sdk::mano_point(0, "palm", 0, 0, -0.095);
    mano_points[1] = dt::sdk::mano_point(2, "th_medial", 0, 0, 0);
    mano_points[2] = dt::sdk::mano_point(4, "th_tip", 0, 0, kThumbTipEnd);
    mano_points[3] = dt::sdk::mano_point(6, "ff_medial", 0, 0, 0);
    mano_points[4] = dt::sdk::mano_point(8, "ff_tip", 0, 0, kTipEnd);
    mano_points[5] = dt::sdk::mano_point(10, "mf_medial", 0, 0, 0);
    mano_points[6] = dt::sdk::mano_point(12, "mf_tip", 0, 0, kTipEnd);
    mano_points[7] = dt::sdk::mano_point(14, "rf_medial", 0, 0, 0);
    mano_points[8] = dt::sdk::mano_point(16, "rf_tip", 0, 0, kTipEnd);

    d.struct_size = sizeof(d);
    d.struct_version = DT_HAND_DESCRIPTION_VERSION;
    d.urdf_xml = kAllegroUrdf;
    d.palm_link = "palm";
    d.finger_dof_count = 16;
    d.finger_joints = kFingerJoints;
    d.finger_gains = finger_gains;
    // Wrist: DexTrack's effort limits (100 N, 1000 N m) and damping (10, 1); the stiffnesses are
    // ours (the paper does not give them): stiff enough to track 60 Hz references closely.
    d.wrist_translation_gains = dt::sdk::joint_gains(2000.0, 10.0, 100.0, 7.0);
    d.wrist_rotation_gains = dt::sdk::joint_gains(100.0, 1.0, 1000.0, 7.0, 0.0, kWristRotationArmature);
    d.wrist_translation_range[0] = -1.0;
    d.wrist_translation_range[1] = 1.0;
    d.wrist_rotation_range[0] = -2 * kPi;  // two turns: a continuous wrist trajectory never wraps
    d.wrist_rotation_range[1] = 2 * kPi;
    // The centre of the palm's palmar face (palm box centre, +x surface).
    d.palm_center = dt::sdk::link_point("palm", "palm", 0.0113, 0.0, -0.04665);
    d.fingertip_count = 4;
    d.fingertips = fingertips;
    d.mano_count = 9;
    d.mano = mano_points;
    d.contact_exclude_count = 5;
    d.contact_excludes = excludes;
    // Palm frame: +x is the palmar side, the fingers point along +z.
    d.palm_normal[0] = 1.0;
    d.finger_axis[2] = 1.0;
  }
};

void describe(const dt_hand_description** out) {
  static const AllegroDescription description;
  *dt::sdk::require_ptr(out, "out") = &description.d;
}

const dt_hand_vtable kVtable = [] {
  auto v = dt::sdk::init_struct<dt_hand_vtable>(DT_HAND_VTABLE_VERSION);
  v.last_error = dt::sdk::last_error;
  v.describe = dt::sdk::guarded<&describe>;
  return v;
}();

const dt_plugin_descriptor kDescriptor =
    dt::sdk::descriptor(DT_KIND_HAND, "dextrack.hand.allegro", "1.0.0",
                        "Allegro right hand (16 finger DoF + 6 wrist DoF), primitive collision", 0, &kVtable);

}  // namespace

DT_DEFINE_PLUGIN(&kDescriptor)
