// The config loader on arbitrary text: a ConfigError is the expected refusal; any other exception,
// a crash or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/common/error.hpp"
#include "core/config/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)dt::parse_config(text, "fuzz.yaml");
  } catch (const dt::Error&) {
  }
  return 0;
}
