#include "core/adapters/hand.hpp"

#include <dextrack/dt_hand.h>
#include <dextrack/sdk.hpp>

#include <cmath>
#include <cstring>

#include "core/adapters/plugin_instance.hpp"
#include "core/common/error.hpp"

namespace dt {
namespace {

// What a hand may describe: a count, stride or string past these is a broken plugin, refused
// before anything is read through it.
constexpr uint32_t kMaxJoints = 64, kMaxPoints = 64, kMaxExcludes = 4096, kMaxStride = 4096;
constexpr std::size_t kMaxName = 256, kMaxUrdf = std::size_t{64} << 20;

[[noreturn]] void broken(const std::string& plugin, const std::string& what) {
  throw PluginError(DT_ERROR_GENERIC, plugin + ": hand description: " + what);
}

std::string text(const char* s, const std::string& plugin, const char* field, std::size_t bound = kMaxName) {
  if (s == nullptr) broken(plugin, std::string("field '") + field + "' is null");
  const std::size_t n = strnlen(s, bound + 1);
  if (n > bound) broken(plugin, std::string("field '") + field + "' is longer than " + std::to_string(bound) + " characters");
  return std::string(s, n);
}

// An array of `count` elements: not null when count > 0, the count within `bound`, and (for
// size-prefixed elements) a stride that is at least the size field and sane.
template <class T>
const T* array(const T* p, uint32_t count, uint32_t bound, const std::string& plugin, const char* field) {
  if (count > bound)
    broken(plugin, std::string(field) + ": " + std::to_string(count) + " elements (at most " + std::to_string(bound) + ")");
  if (count > 0 && p == nullptr) broken(plugin, std::string(field) + " is null with " + std::to_string(count) + " elements");
  return p;
}
template <class T>
uint32_t stride(const T* p, uint32_t count, const std::string& plugin, const char* field) {
  if (count == 0) return 0;
  const uint32_t s = p[0].struct_size;
  if (s < 2 * sizeof(uint32_t) || s > kMaxStride)
    broken(plugin, std::string(field) + ": element size " + std::to_string(s) + " bytes (expected 8 to " +
                       std::to_string(kMaxStride) + ")");
  return s;
}

double finite(double v, const std::string& plugin, const std::string& field) {
  if (!std::isfinite(v)) broken(plugin, field + " is not finite");
  return v;
}

JointGains gains(const dt_joint_gains& g, const std::string& plugin, const std::string& field) {
  for (double v : {g.kp, g.kd, g.effort_limit, g.velocity_limit, g.damping, g.armature, g.frictionloss})
    finite(v, plugin, field);
  return {g.kp, g.kd, g.effort_limit, g.velocity_limit, g.damping, g.armature, g.frictionloss};
}

Eigen::Vector3d vector3(const double* v, const std::string& plugin, const std::string& field) {
  return {finite(v[0], plugin, field), finite(v[1], plugin, field), finite(v[2], plugin, field)};
}

LinkPoint point(const dt_link_point& p, const std::string& plugin, const std::string& field) {
  return {p.name ? text(p.name, plugin, "name") : "", text(p.link, plugin, "link"), vector3(p.offset, plugin, field)};
}

}  // namespace

HandDescription describe_hand(const std::shared_ptr<const Plugin>& plugin) {
  const auto vt = plugin_vtable<dt_hand_vtable>(plugin.get(), DT_KIND_HAND);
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

  // Every count and pointer is checked before anything is read through it.
  array(d.finger_joints, d.finger_dof_count, kMaxJoints, name, "finger_joints");
  array(d.finger_gains, d.finger_dof_count, kMaxJoints, name, "finger_gains");
  array(d.fingertips, d.fingertip_count, kMaxPoints, name, "fingertips");
  array(d.mano, d.mano_count, kMaxPoints, name, "mano");
  array(d.contact_excludes, d.contact_exclude_count, kMaxExcludes, name, "contact_excludes");
  if (d.motor_ids != nullptr) array(d.motor_ids, d.motor_count, kMaxJoints, name, "motor_ids");
  const uint32_t gain_stride = stride(d.finger_gains, d.finger_dof_count, name, "finger_gains");
  const uint32_t tip_stride = stride(d.fingertips, d.fingertip_count, name, "fingertips");
  const uint32_t mano_stride = stride(d.mano, d.mano_count, name, "mano");

  HandDescription h;
  h.plugin_name = name;
  h.urdf_xml = text(d.urdf_xml, name, "urdf_xml", kMaxUrdf);
  h.palm_link = text(d.palm_link, name, "palm_link");
  for (uint32_t i = 0; i < d.finger_dof_count; ++i) {
    h.finger_joints.push_back(text(d.finger_joints[i], name, "finger_joints"));
    h.finger_gains.push_back(gains(sdk::element<dt_joint_gains>(d.finger_gains, gain_stride, i), name,
                                   "finger_gains[" + std::to_string(i) + "]"));
  }
  h.wrist_translation = gains(d.wrist_translation_gains, name, "wrist_translation_gains");
  h.wrist_rotation = gains(d.wrist_rotation_gains, name, "wrist_rotation_gains");
  for (int k = 0; k < 2; ++k) {
    h.wrist_translation_range[k] = finite(d.wrist_translation_range[k], name, "wrist_translation_range");
    h.wrist_rotation_range[k] = finite(d.wrist_rotation_range[k], name, "wrist_rotation_range");
  }
  if (h.wrist_translation_range[0] > h.wrist_translation_range[1] || h.wrist_rotation_range[0] > h.wrist_rotation_range[1])
    broken(name, "a wrist range whose lower bound is above its upper bound");
  h.palm_center = point(d.palm_center, name, "palm_center");
  for (uint32_t i = 0; i < d.fingertip_count; ++i)
    h.fingertips.push_back(point(sdk::element<dt_link_point>(d.fingertips, tip_stride, i), name, "fingertips"));
  for (uint32_t i = 0; i < d.mano_count; ++i) {
    const auto m = sdk::element<dt_mano_correspondence>(d.mano, mano_stride, i);
    if (m.mano_keypoint < 0 || m.mano_keypoint > 20)
      broken(name, "mano[" + std::to_string(i) + "]: keypoint " + std::to_string(m.mano_keypoint) + " (MANO has 0 to 20)");
    h.mano.push_back({m.mano_keypoint, text(m.link, name, "mano.link"), vector3(m.offset, name, "mano.offset"),
                      finite(m.weight, name, "mano.weight")});
  }
  for (uint32_t i = 0; i < d.contact_exclude_count; ++i)
    h.contact_excludes.emplace_back(text(d.contact_excludes[2 * i], name, "contact_excludes"),
                                    text(d.contact_excludes[2 * i + 1], name, "contact_excludes"));
  // Version 2 fields (ABI 1.1): zero when an older plugin did not fill them (read_struct).
  h.palm_normal = vector3(d.palm_normal, name, "palm_normal");
  h.finger_axis = vector3(d.finger_axis, name, "finger_axis");
  for (uint32_t i = 0; i < d.motor_count && d.motor_ids != nullptr; ++i) h.motor_ids.push_back(d.motor_ids[i]);
  h.motor_angle_offset_rad = finite(d.motor_angle_offset_rad, name, "motor_angle_offset_rad");
  return h;
}

}  // namespace dt
