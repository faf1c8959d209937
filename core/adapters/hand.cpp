#include "core/adapters/hand.hpp"

#include <dextrack/dt_hand.h>
#include <dextrack/sdk.hpp>

#include "core/common/error.hpp"

namespace dt {
namespace {

JointGains gains(const dt_joint_gains& g) {
  return {g.kp, g.kd, g.effort_limit, g.velocity_limit, g.damping, g.armature, g.frictionloss};
}

std::string text(const char* s, const std::string& plugin, const char* field) {
  if (s == nullptr) throw InputError(plugin + ": hand description field '" + field + "' is null");
  return s;
}

LinkPoint point(const dt_link_point& p, const std::string& plugin) {
  return {p.name ? p.name : "", text(p.link, plugin, "link"), Eigen::Vector3d(p.offset[0], p.offset[1], p.offset[2])};
}

}  // namespace

HandDescription describe_hand(const std::shared_ptr<const Plugin>& plugin) {
  if (plugin == nullptr || plugin->kind != DT_KIND_HAND) throw Error("describe_hand needs a hand plugin");
  const auto vt = sdk::read_struct(static_cast<const dt_hand_vtable*>(plugin->vtable));
  const dt_hand_description* raw = nullptr;
  int32_t status = DT_ERROR_GENERIC;
  try {
    status = vt.describe(&raw);
  } catch (...) {
    throw PluginError(DT_ERROR_GENERIC, plugin->name + ": describe threw an exception across the C ABI");
  }
  check_status(status, *plugin, "describe", vt.last_error);
  if (raw == nullptr) throw PluginError(DT_ERROR_GENERIC, plugin->name + ": describe returned no description");
  const dt_hand_description d = sdk::read_struct(raw);
  const std::string& name = plugin->name;

  HandDescription h;
  h.plugin_name = name;
  h.urdf_xml = text(d.urdf_xml, name, "urdf_xml");
  h.palm_link = text(d.palm_link, name, "palm_link");
  for (uint32_t i = 0; i < d.finger_dof_count; ++i) {
    h.finger_joints.push_back(text(d.finger_joints[i], name, "finger_joints"));
    h.finger_gains.push_back(gains(sdk::element<dt_joint_gains>(d.finger_gains, d.finger_gains[0].struct_size, i)));
  }
  h.wrist_translation = gains(d.wrist_translation_gains);
  h.wrist_rotation = gains(d.wrist_rotation_gains);
  for (int k = 0; k < 2; ++k) {
    h.wrist_translation_range[k] = d.wrist_translation_range[k];
    h.wrist_rotation_range[k] = d.wrist_rotation_range[k];
  }
  h.palm_center = point(d.palm_center, name);
  for (uint32_t i = 0; i < d.fingertip_count; ++i)
    h.fingertips.push_back(point(sdk::element<dt_link_point>(d.fingertips, d.fingertips[0].struct_size, i), name));
  for (uint32_t i = 0; i < d.mano_count; ++i) {
    const auto m = sdk::element<dt_mano_correspondence>(d.mano, d.mano[0].struct_size, i);
    h.mano.push_back({m.mano_keypoint, text(m.link, name, "mano.link"),
                      Eigen::Vector3d(m.offset[0], m.offset[1], m.offset[2]), m.weight});
  }
  for (uint32_t i = 0; i < d.contact_exclude_count; ++i)
    h.contact_excludes.emplace_back(text(d.contact_excludes[2 * i], name, "contact_excludes"),
                                    text(d.contact_excludes[2 * i + 1], name, "contact_excludes"));
  // Version 2 fields (ABI 1.1): zero when an older plugin did not fill them (read_struct).
  h.palm_normal = Eigen::Vector3d(d.palm_normal[0], d.palm_normal[1], d.palm_normal[2]);
  h.finger_axis = Eigen::Vector3d(d.finger_axis[0], d.finger_axis[1], d.finger_axis[2]);
  for (uint32_t i = 0; i < d.motor_count && d.motor_ids != nullptr; ++i) h.motor_ids.push_back(d.motor_ids[i]);
  h.motor_angle_offset_rad = d.motor_angle_offset_rad;
  return h;
}

}  // namespace dt
