// The reference reader on arbitrary files (written to a temporary, since HDF5 reads files): an
// InputError is the expected refusal.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/common/error.hpp"
#include "core/data/reference.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/dextrack_fuzz_references." + std::to_string(::getpid()) + ".h5";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  dt::ReadOptions options;
  try {
    (void)dt::read_references(path, options);
  } catch (const dt::Error&) {
  }
  return 0;
}
