// The checkpoint envelope's reader on arbitrary files: an InputError is the expected refusal.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/common/error.hpp"
#include "core/data/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/dextrack_fuzz_checkpoint." + std::to_string(::getpid()) + ".ckpt";
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  std::string bytes;
  try {
    (void)dt::read_checkpoint(path, &bytes);
  } catch (const dt::Error&) {
  }
  return 0;
}
