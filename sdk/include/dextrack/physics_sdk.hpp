// Header-only helpers for physics plugin authors.
#ifndef DEXTRACK_PHYSICS_SDK_HPP
#define DEXTRACK_PHYSICS_SDK_HPP

#include <algorithm>
#include <cstring>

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

}  // namespace dt::sdk

#endif  // DEXTRACK_PHYSICS_SDK_HPP
