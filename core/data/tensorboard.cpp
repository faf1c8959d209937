#include "core/data/tensorboard.hpp"

#include <array>
#include <cstring>

namespace dt {
namespace {

// Protobuf's wire format, the three field types an Event of scalars needs.
void varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}
void tag(std::string& out, unsigned field, unsigned wire_type) { varint(out, (field << 3) | wire_type); }
template <typename T>
void fixed(std::string& out, T v) {  // little-endian, as on every machine we build for
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}
void bytes_field(std::string& out, unsigned field, const std::string& value) {
  tag(out, field, 2);
  varint(out, value.size());
  out += value;
}

uint32_t masked(uint32_t crc) { return ((crc >> 15) | (crc << 17)) + 0xa282ead8u; }

}  // namespace

uint32_t crc32c(const void* data, std::size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0x82f63b78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t crc = 0xffffffffu;
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return crc ^ 0xffffffffu;
}

EventFile::EventFile(double wall_time_s) {
  std::string event;
  tag(event, 1, 1);  // Event.wall_time (double)
  fixed(event, wall_time_s);
  bytes_field(event, 3, "brain.Event:2");  // Event.file_version
  record(event);
}

void EventFile::scalar(int64_t step, double wall_time_s, const std::string& name, float value) {
  std::string summary_value;
  bytes_field(summary_value, 1, name);  // Summary.Value.tag
  tag(summary_value, 2, 5);             // Summary.Value.simple_value (float)
  fixed(summary_value, value);
  std::string summary;
  bytes_field(summary, 1, summary_value);  // Summary.value
  std::string event;
  tag(event, 1, 1);
  fixed(event, wall_time_s);
  tag(event, 2, 0);  // Event.step
  varint(event, static_cast<uint64_t>(step));
  bytes_field(event, 5, summary);  // Event.summary
  record(event);
}

void EventFile::record(const std::string& event) {
  std::string length;
  fixed(length, static_cast<uint64_t>(event.size()));
  bytes_ += length;
  fixed(bytes_, masked(crc32c(length.data(), length.size())));
  bytes_ += event;
  fixed(bytes_, masked(crc32c(event.data(), event.size())));
}

}  // namespace dt
