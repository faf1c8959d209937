// What this build is: the project version and, built from a git checkout, the commit
// (`git describe --always --dirty`), for --version and every run's provenance.
#pragma once

#include <string>

namespace dt {

const char* build_version();  // "0.1.0"
const char* build_commit();   // "1a2b3c4d5e6f", "1a2b3c4d5e6f-dirty", or "" outside a checkout

}  // namespace dt
