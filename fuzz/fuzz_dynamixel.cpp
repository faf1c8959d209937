// The Dynamixel Protocol 2.0 parser on arbitrary bytes, as a serial port can deliver them: it
// must take whole packets, ask for more on a partial one, and refuse (ProtocolError) the rest,
// never reading past `size`.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "plugins/robots/leap_dynamixel/dynamixel_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A copy of exactly `size` bytes, so AddressSanitizer catches a read past the end.
  const std::vector<std::uint8_t> bytes(data, data + size);
  std::size_t at = 0;
  while (at < bytes.size()) {
    dt::dynamixel::Packet packet;
    try {
      const std::size_t used = dt::dynamixel::parse(bytes.data() + at, bytes.size() - at, packet);
      if (used == 0) break;  // a partial packet: the bus would read more
      if (used > bytes.size() - at) __builtin_trap();  // claims bytes it was not given
      at += used;
    } catch (const std::runtime_error&) {
      ++at;  // resynchronise one byte on, as a reader of a noisy line would
    }
  }
  return 0;
}
