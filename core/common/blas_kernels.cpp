#include "core/common/blas_kernels.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <initializer_list>
#include <string>

namespace dt {

const char* blas_kernels() {
  // A plugin's libtorch binds sgemm_ in the global scope first (the executable and what it links):
  // a BLAS there that is not OpenBLAS serves every learner, whatever OpenBLAS is also loaded.
  static const std::string other = [] {
    Dl_info info{};
    void* sgemm = dlsym(RTLD_DEFAULT, "sgemm_");
    if (!sgemm || !dladdr(sgemm, &info) || !info.dli_fname) return std::string();
    // libblas.so.3 is an alternatives link: the file it names says which BLAS it is.
    char* real = realpath(info.dli_fname, nullptr);
    const std::string file = real ? real : info.dli_fname;
    std::free(real);
    if (file.find("openblas") != std::string::npos) return std::string();
    return "not OpenBLAS: sgemm_ from " + file;
  }();
  if (!other.empty()) return other.c_str();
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
