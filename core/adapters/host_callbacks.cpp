#include "core/adapters/host_callbacks.hpp"

#include <string>

#include "core/common/collective.hpp"

namespace dt {
namespace {

bool status_convention(const Plugin& p) { return p.abi_version >= DT_ABI_STATUS_CALLBACKS; }

template <bool Status>
int32_t append_bytes(void* context, const void* data, uint64_t size) {
  try {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), size);
    return Status ? DT_OK : 1;
  } catch (...) {
    return Status ? DT_ERROR_GENERIC : 0;
  }
}

template <bool Status>
int32_t sum_over_group(void* context, double* values, uint64_t count) {
  try {
    static_cast<const Collective*>(context)->sum(values, count);
    return Status ? DT_OK : 1;
  } catch (...) {
    return Status ? DT_ERROR_GENERIC : 0;
  }
}

}  // namespace

dt_write_fn string_writer(const Plugin& p) { return status_convention(p) ? append_bytes<true> : append_bytes<false>; }

CollectiveSumFn collective_sum(const Plugin& p) {
  return status_convention(p) ? sum_over_group<true> : sum_over_group<false>;
}

}  // namespace dt
