// Header-only helpers for physics plugin authors.
#ifndef DEXTRACK_PHYSICS_SDK_HPP
#define DEXTRACK_PHYSICS_SDK_HPP

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>

#include "dt_physics.h"
#include "sdk.hpp"

namespace dt::sdk {

// Stores contact number `index` into the view's caller-owned buffer, honouring the caller's
// stride (it may know an older, shorter dt_contact) and capacity. Count every contact found, even
// past the capacity: contact_count tells the caller how many there were.
inline void write_contact(dt_state_view& view, uint32_t index, dt_contact contact) {
  if (view.contacts == nullptr || index >= view.contact_capacity) return;
  const uint32_t size = std::min<uint32_t>(view.contact_stride, sizeof(dt_contact));
  contact.struct_size = size;
  contact.struct_version = DT_CONTACT_VERSION;
  std::memcpy(reinterpret_cast<char*>(view.contacts) + static_cast<size_t>(index) * view.contact_stride, &contact, size);
}

// The collision rule of DT_COLLISION_* as bits: the host writes it into every geom (version 2).
struct CollisionFilter {
  uint32_t category, mask;
};
inline CollisionFilter default_collision_filter(int32_t group, bool hand_self_collision) {
  const auto bit = [](int32_t g) { return 1u << static_cast<unsigned>(g); };
  switch (group) {
    case DT_COLLISION_HAND:
      return {bit(DT_COLLISION_HAND), bit(DT_COLLISION_OBJECT) | bit(DT_COLLISION_TABLE) | (hand_self_collision ? bit(DT_COLLISION_HAND) : 0u)};
    case DT_COLLISION_OBJECT: return {bit(DT_COLLISION_OBJECT), bit(DT_COLLISION_HAND) | bit(DT_COLLISION_TABLE)};
    case DT_COLLISION_TABLE: return {bit(DT_COLLISION_TABLE), bit(DT_COLLISION_HAND) | bit(DT_COLLISION_OBJECT)};
    default: throw Error(DT_ERROR_INVALID_ARGUMENT, "geom with unknown collision group " + std::to_string(group));
  }
}
// A geom's filter as the host computed it, or (a version-1 geom from an older host) the rule.
inline CollisionFilter collision_filter(const dt_geom& geom, bool hand_self_collision) {
  if (geom.struct_version >= 2 && geom.struct_size >= offsetof(dt_geom, collision_mask) + sizeof(uint32_t))
    return {geom.collision_category, geom.collision_mask};
  return default_collision_filter(geom.collision_group, hand_self_collision);
}

}  // namespace dt::sdk

#endif  // DEXTRACK_PHYSICS_SDK_HPP
