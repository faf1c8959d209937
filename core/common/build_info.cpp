#include "core/common/build_info.hpp"

#include "dextrack_version.hpp"  // generated (core/common/version.cmake)

namespace dt {

const char* build_version() { return DEXTRACK_VERSION; }
const char* build_commit() { return DEXTRACK_COMMIT; }

}  // namespace dt
