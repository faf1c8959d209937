#include "core/common/blas_kernels.hpp"

#include <dlfcn.h>

#include <initializer_list>

namespace dt {

const char* blas_kernels() {
  using CoreName = char* (*)();
  // Looked up, not linked: the libblas.so.3 alternative may be another BLAS. A plugin's BLAS
  // (loaded with it, RTLD_LOCAL) is not in the global scope, so the libraries are asked by name.
  void* found = dlsym(RTLD_DEFAULT, "openblas_get_corename");
  for (const char* library : {"libopenblas.so.0", "libblas.so.3"}) {
    if (found) break;
    if (void* handle = dlopen(library, RTLD_LAZY | RTLD_NOLOAD)) {  // only if already loaded
      found = dlsym(handle, "openblas_get_corename");
      dlclose(handle);  // drops the reference NOLOAD took
    }
  }
  const char* name = found ? reinterpret_cast<CoreName>(found)() : nullptr;
  return name ? name : "";
}

}  // namespace dt
